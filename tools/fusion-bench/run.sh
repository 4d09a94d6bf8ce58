#!/usr/bin/env bash
# Ahrs<f32> against x-io Fusion's C core and VQF's C++ side by side in one process, on BROAD
# trial 02 (tests/data/broad): ns per sample and per-round ratios, and with `callgrind` the
# instructions per sample of each variant. Ahrs runs its default configuration without the
# online magnetometer calibration (the peers have none), and in a seventh variant the default
# itself (the calibration learning; trial 02's magnetometer is calibrated, so it is never applied).
#
# Neither peer's source is in this repository: pip downloads the sdists of imufusion 1.3.3
# (x-io Fusion; its Fusion/ folder is the C core) and vqf 2.1.2 (its vqf/cpp), whose sha256
# are checked below, into the work folder; gcc/g++ -O2 build them with fusion_loop.c (Fusion's
# README "advanced" settings: NWU, gain 0.5, gyroscope range 2000 dps, rejections 10 deg,
# timeout 5 s) and vqf_wrap.cpp, and this crate links them (build.rs).
#
# Usage: tools/fusion-bench/run.sh [PASSES]      timed passes per variant (default 60)
#        tools/fusion-bench/run.sh callgrind     instructions per sample (valgrind)
# Work folder: $FUSION_BENCH_DIR (default <repo>/target/fusion-bench). Needs python3 with
# venv, gcc, g++, network access to PyPI on the first run (pip needs numpy, setuptools and
# Cython to read the sdists' metadata: installed into a venv in the work folder).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
work="${FUSION_BENCH_DIR:-$repo/target/fusion-bench}"
mkdir -p "$work"
work="$(cd "$work" && pwd)"

fusion_sha=b2175e5ed1e1cca95ef8673432d1f089037f957cde4325a510738c9e7ad3b87d
vqf_sha=2bf7134ffb181d518ac8c0855a239881c5a3e06e927605c351e72bbce1623233

if [ ! -f "$work/dl/imufusion-1.3.3.tar.gz" ] || [ ! -f "$work/dl/vqf-2.1.2.tar.gz" ]; then
    python3 -m venv "$work/venv"
    "$work/venv/bin/pip" install --quiet "setuptools>=77" wheel numpy "Cython>=0.29.21"
    "$work/venv/bin/pip" download --quiet --no-deps --no-binary :all: --no-build-isolation \
        -d "$work/dl" imufusion==1.3.3 vqf==2.1.2
fi
echo "$fusion_sha  $work/dl/imufusion-1.3.3.tar.gz" | sha256sum --check --quiet
echo "$vqf_sha  $work/dl/vqf-2.1.2.tar.gz" | sha256sum --check --quiet

src="$work/src"
if [ ! -f "$src/.unpacked" ]; then
    rm -rf "$src"; mkdir -p "$src/fusion" "$src/vqf"
    tar -xzf "$work/dl/imufusion-1.3.3.tar.gz" -C "$src" --strip-components=1 imufusion-1.3.3/Fusion
    mv "$src"/Fusion/* "$src/fusion/"; rmdir "$src/Fusion"
    tar -xzf "$work/dl/vqf-2.1.2.tar.gz" -C "$src" --strip-components=1 vqf-2.1.2/vqf/cpp
    mv "$src"/vqf/cpp/* "$src/vqf/"; rmdir "$src/vqf/cpp"
    touch "$src/.unpacked"
fi

obj="$work/obj"
mkdir -p "$obj"
for f in FusionAhrs FusionBias FusionCompass FusionConvention FusionRemap; do
    gcc -O2 -std=c99 -Wall -c "$src/fusion/$f.c" -o "$obj/$f.o"
done
gcc -O2 -std=c99 -Wall -I "$src/fusion" -c "$here/fusion_loop.c" -o "$obj/fusion_loop.o"
rm -f "$obj/libfusion.a"; ar rcs "$obj/libfusion.a" "$obj"/Fusion*.o "$obj/fusion_loop.o"
# VQF in double (its default) and in float (VQF_SINGLE_PRECISION, classes renamed so that both
# link into one binary)
g++ -O2 -c "$src/vqf/vqf.cpp" -o "$obj/vqf64.o"
g++ -O2 -I "$src/vqf" -c "$here/vqf_wrap.cpp" -o "$obj/vqf_wrap64.o"
r="-DVQF_SINGLE_PRECISION -DVQF=VQF_f -DVQFParams=VQFParams_f -DVQFState=VQFState_f -DVQFCoefficients=VQFCoefficients_f"
g++ -O2 $r -c "$src/vqf/vqf.cpp" -o "$obj/vqf32.o"
g++ -O2 $r -I "$src/vqf" -c "$here/vqf_wrap.cpp" -o "$obj/vqf_wrap32.o"
rm -f "$obj/libvqfbench.a"; ar rcs "$obj/libvqfbench.a" "$obj"/vqf64.o "$obj"/vqf_wrap64.o "$obj"/vqf32.o "$obj"/vqf_wrap32.o

data="$work/trial02.csv"
[ -f "$data" ] || zcat "$repo/tests/data/broad/02_undisturbed_slow_rotation_B.csv.gz" > "$data"

export FUSION_BENCH_OBJ="$obj" FUSION_BENCH_DATA="$data"
(cd "$here" && CARGO_TARGET_DIR="$work/target" cargo build --release --quiet)
bin="$work/target/release/fusion-bench"

if [ "${1:-}" = callgrind ]; then
    names=(att_batch att_loop fus_run fus_run vqf64_run vqf32_run att_batch)
    labels=("Ahrs<f32> update_batch" "Ahrs<f32> update loop" "Fusion advanced" "Fusion defaults" "VQF f64" "VQF f32"
        "update_batch, mag cal. on")
    n=$(($(wc -l < "$data") - 1))
    for v in 0 1 2 3 4 5 6; do
        out="$work/callgrind.$v.out"
        valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect="*${names[$v]}*" \
            "$bin" one "$v" > /dev/null 2> "$work/callgrind.$v.log"
        ir=$(grep -oP 'Collected : \K[0-9]+' "$work/callgrind.$v.log")
        printf '%-24s %12d instructions, %7.1f per sample\n' "${labels[$v]}" "$ir" "$(echo "$ir / $n" | bc -l)"
    done
else
    "$bin" "${1:-60}"
fi
