#!/usr/bin/env bash
# Checks instruction counts against examples/firmware/budgets.txt.
#
#   examples/firmware/check_budgets.sh COUNT_FILE...
#
# Each COUNT_FILE is what `replay.sh --count FILE` writes (one line: target=… machine=…
# scalar=… net_mean=… max=…). For every budget line whose cpu and scalar match a count file
# (and whose recording tag matches the file name, `*-<tag>.count`), the measured mean and the
# measured maximum instructions per filter update must not exceed the budget: exit 1 otherwise,
# and also when a count file has no budget line.
# Also prints the issue's targets and whether they are met (information, not a failure).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
budgets="$here/budgets.txt"
[ $# -ge 1 ] || { echo "usage: $0 COUNT_FILE..." >&2; exit 2; }

cpu_of() { case "$1" in netduinoplus2) echo m4f ;; lm3s6965evb) echo m3 ;; microbit) echo m0 ;; malta) echo mips ;; *) echo "?" ;; esac; }
field() { tr ' ' '\n' < "$1" | awk -F= -v k="$2" '$1 == k { print $2 }'; }

fail=0; checked=0
for f in "$@"; do
    machine="$(field "$f" machine)"; scalar="$(field "$f" scalar)"
    cpu="$(cpu_of "$machine")"
    mean="$(field "$f" net_mean)"; max="$(field "$f" max)"; overhead="$(field "$f" overhead)"
    tag="$(basename "$f" .count)"; tag="${tag##*-}"
    max_net=$((max - overhead))
    line="$(awk -v c="$cpu" -v s="$scalar" -v t="$tag" '!/^#/ && NF >= 5 && $1 == c && $2 == s && $3 == t' "$budgets")"
    if [ -z "$line" ]; then
        printf '%-4s %-6s %-4s mean %9.1f max %7d  NO BUDGET (add a line to %s)\n' \
            "$cpu" "$scalar" "$tag" "$mean" "$max_net" "$budgets"
        fail=1
        continue
    fi
    read -r _ _ _ bmean bmax target <<<"$line"
    status=ok
    if awk -v m="$mean" -v b="$bmean" 'BEGIN { exit !(m > b) }' || [ "$max_net" -gt "$bmax" ]; then
        status=OVER; fail=1
    fi
    checked=$((checked + 1))
    tnote=""
    if [ -n "${target:-}" ] && [ "$target" != "-" ]; then
        if awk -v m="$mean" -v t="$target" 'BEGIN { exit !(m <= t) }'; then tnote="target $target met"; else tnote="target $target NOT met"; fi
    fi
    printf '%-4s %-6s %-4s mean %9.1f (budget %s)  max %7d (budget %s)  %s  %s\n' \
        "$cpu" "$scalar" "$tag" "$mean" "$bmean" "$max_net" "$bmax" "$status" "$tnote"
done
[ "$checked" -gt 0 ] || { echo "check_budgets: no count file matched a budget" >&2; exit 1; }
if [ "$fail" -ne 0 ]; then
    echo "check_budgets: instruction budget exceeded (see OVER above; if the increase is intended, update $budgets)" >&2
    exit 1
fi
