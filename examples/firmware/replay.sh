#!/usr/bin/env bash
# Replays a recording on an emulated microcontroller and writes the filter's output.
#
#   examples/firmware/replay.sh RECORDING OUT [--scalar f32|i8f24] [--cpu m4f|m3|m0] [--count FILE]
#                                 [--features F]
#
# RECORDING: CSV (or .csv.gz) in the host replay's input layout (columns t, gyr_*, acc_*, mag_*).
# OUT: receives `t,qw,qx,qy,qz`, byte for byte what the host replay writes for the same scalar.
# --scalar: f32 (default) or i8f24.
# --cpu: m4f (default for f32; QEMU netduinoplus2, STM32F405, the F411RE's memory map), m3
#        (lm3s6965evb), m0 (microbit; default for i8f24), mips (malta with a 4KEc CPU, the
#        PIC32's MIPS32 M4K class; needs the nightly toolchain with rust-src: -Zbuild-std=core).
# --count FILE: also count instructions per filter update with tools/qemu's TCG plugin and write
#        its summary line to FILE.
# --features F: cargo features of the firmware crate (mag-online-calibration: the estimator with
#        the online magnetometer calibration on, whose output matches `attitude replay` without
#        --mag-cal off).
# Builds the firmware (cargo, release) and installs QEMU locally (tools/qemu/install.sh) if needed.
# Exit status: 0 on success, non-zero if the build, the emulator or the replay failed.
set -euo pipefail

usage() { sed -n '2,19p' "$0" >&2; exit 2; }
[ $# -ge 2 ] || usage
recording="$1"; out="$2"; shift 2
scalar=f32; cpu=""; count=""; features=()
while [ $# -gt 0 ]; do
    case "$1" in
        --scalar) scalar="$2"; shift 2 ;;
        --cpu) cpu="$2"; shift 2 ;;
        --count) count="$2"; shift 2 ;;
        --features) features=(--features "$2"); shift 2 ;;
        *) usage ;;
    esac
done
case "$scalar" in f32|i8f24) ;; *) echo "replay.sh: unknown scalar '$scalar'" >&2; exit 2 ;; esac
[ -n "$cpu" ] || { [ "$scalar" = f32 ] && cpu=m4f || cpu=m0; }
case "$cpu" in
    m4f) target=thumbv7em-none-eabihf; machine=netduinoplus2 ;;
    m3)  target=thumbv7m-none-eabi;    machine=lm3s6965evb ;;
    m0)  target=thumbv6m-none-eabi;    machine=microbit ;;
    mips) target=mipsel-unknown-none;  machine=malta ;;
    *) echo "replay.sh: unknown cpu '$cpu'" >&2; exit 2 ;;
esac
[ -f "$recording" ] || { echo "replay.sh: no such file: $recording" >&2; exit 2; }

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
qemu_dir="${ATTITUDE_QEMU_DIR:-$repo/target/qemu}"

# Build (cargo does nothing when up to date) and install QEMU (idempotent).
if [ "$cpu" = mips ]; then
    # Tier 3 target: no prebuilt core; nightly builds it from rust-src.
    (cd "$here" && cargo +nightly build --quiet --release --target "$target" \
        -Zbuild-std=core -Zbuild-std-features=compiler-builtins-mem --bin "replay-$scalar" "${features[@]}")
    qemu="$qemu_dir/bin/qemu-system-mipsel"
    # Malta's PCI VGA and NIC want option ROMs that are not unpacked: leave them out.
    machine_args=(-M malta -cpu 4KEc -vga none -nic none)
else
    rustup target list --installed 2>/dev/null | grep -qx "$target" || rustup target add "$target" >&2
    (cd "$here" && cargo build --quiet --release --target "$target" --bin "replay-$scalar" "${features[@]}")
    qemu="$qemu_dir/bin/qemu-system-arm"
    machine_args=(-M "$machine")
fi
elf="$here/target/$target/release/replay-$scalar"
if [ ! -x "$qemu" ] || { [ -n "$count" ] && [ ! -f "$qemu_dir/lib/libinsn_count.so" ]; }; then
    "$repo/tools/qemu/install.sh" "$qemu_dir" >&2
fi

# The firmware opens input.csv and writes output.csv in QEMU's working directory.
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
case "$recording" in
    *.gz) gzip -dc "$recording" > "$work/input.csv" ;;
    *) cp "$recording" "$work/input.csv" ;;
esac

plugin=()
if [ -n "$count" ]; then
    sym() { nm "$elf" | awk -v s="$1" '$3 == s { print "0x" $1 }'; }
    start="$(sym attitude_bench_start)"; stop="$(sym attitude_bench_stop)"
    [ -n "$start" ] && [ -n "$stop" ] || { echo "replay.sh: markers not found in $elf" >&2; exit 1; }
    plugin=(-plugin "$qemu_dir/lib/libinsn_count.so,start=$start,stop=$stop,out=$work/count.txt")
fi

status=0
(cd "$work" && timeout 1800 "$qemu" "${machine_args[@]}" -nographic \
    -monitor none -serial none -semihosting-config enable=on,target=native \
    "${plugin[@]}" -kernel "$elf") || status=$?
if [ "$status" -ne 0 ]; then
    echo "replay.sh: the firmware replay failed (QEMU exit status $status)" >&2
    exit "$status"
fi
mv "$work/output.csv" "$out"
if [ -n "$count" ]; then
    printf 'target=%s machine=%s scalar=%s %s\n' "$target" "$machine" "$scalar" "$(cat "$work/count.txt")" > "$count"
fi
