#!/usr/bin/env bash
# `attitude replay DIR --out DIR` (issue 15) over folders of 1, 10 and 30 recordings: copies of
# the three shipped BROAD trials (tests/data/broad, about 53 000 samples each, gzip CSV), so 30
# files are about 1.6 M samples. Prints, per folder, the samples per second and the peak memory
# (GNU time's maximum resident set size, which should not grow with the number of files), and
# with `callgrind` the share of the replay's instructions spent in the estimator on one trial
# (what the throughput is limited by).
#
# Usage: tools/replay-throughput/run.sh [SCALAR]          SCALAR as `attitude replay --scalar`
#        tools/replay-throughput/run.sh callgrind [SCALAR]  (default f32)
# Work folder: $REPLAY_BENCH_DIR (default <repo>/target/replay-throughput). Needs GNU time
# (/usr/bin/time) and, for `callgrind`, valgrind.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
work="${REPLAY_BENCH_DIR:-$repo/target/replay-throughput}"
mode=time
if [ "${1:-}" = callgrind ]; then
    mode=callgrind
    shift
fi
scalar="${1:-f32}"
mkdir -p "$work"
cargo build --quiet --release -p attitude-cli --manifest-path "$repo/Cargo.toml"
bin="$repo/target/release/attitude"
trials=(02_undisturbed_slow_rotation_B 16_undisturbed_fast_translation_B
    29_disturbed_stationary_magnet_B)

if [ "$mode" = callgrind ]; then
    trial="$repo/tests/data/broad/${trials[0]}.csv.gz"
    out="$work/callgrind.out"
    valgrind --tool=callgrind --callgrind-out-file="$out" \
        "$bin" replay --scalar "$scalar" "$trial" >/dev/null 2>&1
    callgrind_annotate --inclusive=yes --threshold=100 "$out" 2>/dev/null | awk -v bin="$bin" '
        /PROGRAM TOTALS/ { gsub(",", "", $1); total = $1 }
        /attitude::ahrs::batch::<impl attitude::estimator::Estimator<T> for attitude::ahrs::Ahrs<T>>::update / {
            gsub(",", "", $1); if ($1 > estimator) estimator = $1 }
        END {
            printf "replay of %s: %d instructions in all, %d (%.1f %%) in Ahrs::update (inclusive)\n",
                "trial 02", total, estimator, 100 * estimator / total
        }'
    exit 0
fi

printf '%6s %10s %10s %14s %14s\n' files samples seconds samples/s "peak RSS MB"
for n in 1 10 30; do
    in="$work/in$n"
    rm -rf "$in" "$work/out$n"
    mkdir -p "$in"
    samples=0
    for ((i = 0; i < n; i++)); do
        t="${trials[$((i % 3))]}"
        cp "$repo/tests/data/broad/$t.csv.gz" "$in/$(printf %02d "$i")_$t.csv.gz"
        samples=$((samples + $(gzip -dc "$in/$(printf %02d "$i")_$t.csv.gz" | wc -l) - 1))
    done
    /usr/bin/time -o "$work/time$n.txt" -f "%e %M" \
        "$bin" replay --scalar "$scalar" "$in" --out "$work/out$n" >/dev/null 2>"$work/stderr$n.txt"
    read -r seconds rss_kb <"$work/time$n.txt"
    awk -v n="$n" -v s="$samples" -v t="$seconds" -v r="$rss_kb" \
        'BEGIN { printf "%6d %10d %10.2f %14.0f %14.1f\n", n, s, t, s / t, r / 1024 }'
done
