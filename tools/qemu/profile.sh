#!/usr/bin/env bash
# Where the instructions of the counted intervals go, by function.
#
#   tools/qemu/profile.sh ELF PROFILE [N] [--outer]
#
# PROFILE is what the insn_count plugin writes with `profile=FILE` (`0xADDR COUNT` per TB). Each
# TB is attributed to the innermost inlined function at its start address (llvm-symbolizer, from
# the ELF's debug info), or with --outer to the outermost (the real, not inlined, function).
# Prints the N (default 25) largest, as instructions per interval when the count of intervals
# is given in INTERVALS=... (environment), else as totals.
set -euo pipefail
elf="$1"; prof="$2"; n="${3:-25}"; mode="${4:-}"
sym="$(command -v llvm-symbolizer || ls /usr/lib/llvm-*/bin/llvm-symbolizer 2>/dev/null | head -n1)"
[ -n "$sym" ] || { echo "profile.sh: llvm-symbolizer not found (Debian package llvm)" >&2; exit 1; }
div="${INTERVALS:-1}"
while read -r addr count; do
    if [ "$mode" = "--outer" ]; then
        f="$("$sym" --obj="$elf" --functions=short --inlining=false "$addr" | awk 'NR == 1')"
    else
        f="$("$sym" --obj="$elf" --functions=short --inlining=true "$addr" | awk 'NR == 1')"
    fi
    printf '%s\t%s\n' "$count" "$f"
done < "$prof" | awk -F'\t' -v d="$div" '{ s[$2] += $1; t += $1 } END { for (k in s) printf "%10.1f  %5.1f%%  %s\n", s[k] / d, 100 * s[k] / t, k }' \
  | sort -rn | head -n "$n"
