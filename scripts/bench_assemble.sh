#!/usr/bin/env bash
# Whole-process `ffdkit assemble` of two binaries side by side on the same synthetic boat:
# Exp. 1 (scanned state) and Exp. 2 (--from-flat), wall and CPU seconds and peak memory from
# /usr/bin/time -v, the answer each binary printed, and the ratio old/new.
#
#   [RUNS=N] scripts/bench_assemble.sh OLD_FFDKIT NEW_FFDKIT [synth boat options…]
#
# The boat is made once with NEW_FFDKIT (`synth boat`, defaults: 26 × 30 k points) in a
# temporary directory, removed at the end. Each experiment runs RUNS times (default 3) per
# binary, alternating old/new so both see the same load; the best (least) wall and CPU seconds
# of each binary are reported, each line with the load average before the first run.
set -euo pipefail
if [[ $# -lt 2 ]]; then
    echo "usage: $0 OLD_FFDKIT NEW_FFDKIT [synth boat options...]" >&2
    exit 2
fi
old=$1 new=$2
shift 2
runs=${RUNS:-3}
[[ $runs =~ ^[1-9][0-9]*$ ]] || { echo "error: RUNS=$runs is not a positive count" >&2; exit 2; }
for bin in "$old" "$new"; do
    [[ -x $bin ]] || { echo "error: $bin is not an executable" >&2; exit 2; }
done
[[ -x /usr/bin/time ]] || { echo "error: /usr/bin/time (GNU time) is needed" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$new" synth boat --out "$work/boat" "$@" 2>/dev/null

# run LABEL BIN ARGS…: prints "wall cpu peak_MB | the summary line".
run() {
    local label=$1 bin=$2
    shift 2
    local out="$work/run-$label"
    /usr/bin/time -v "$bin" assemble "$work/boat/project.toml" --out "$out" "$@" \
        >"$work/$label.out" 2>"$work/$label.err"
    local wall user sys peak
    wall=$(grep 'Elapsed (wall clock)' "$work/$label.err" | awk '{print $NF}' |
        awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = s * 60 + $i; print s }')
    user=$(grep 'User time' "$work/$label.err" | awk '{print $NF}')
    sys=$(grep 'System time' "$work/$label.err" | awk '{print $NF}')
    peak=$(grep 'Maximum resident' "$work/$label.err" | awk '{print $NF}')
    printf '%s %s %s|%s\n' "$wall" "$(echo "$user + $sys" | bc)" "$((peak / 1024))" \
        "$(grep -E 'eps_reg' "$work/$label.err" | sed 's/^ffdkit: //')"
    rm -rf "$out"
}

echo "boat: $(ls "$work/boat"/components/*.ply 2>/dev/null | wc -l) clouds; load $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores"
# best A B: the lesser of two numbers.
best() { if (($(echo "$1 < $2" | bc))); then echo "$1"; else echo "$2"; fi; }

for exp in exp1 exp2; do
    flags=()
    [[ $exp == exp2 ]] && flags=(--from-flat)
    load=$(cut -d' ' -f1 /proc/loadavg)
    wa=inf ca=inf wb=inf cb=inf
    for ((i = 1; i <= runs; i++)); do
        a=$(run "$exp-old" "$old" "${flags[@]}")
        b=$(run "$exp-new" "$new" "${flags[@]}")
        read -r w c ma <<<"${a%%|*}"
        [[ $wa == inf ]] && { wa=$w ca=$c; } || { wa=$(best "$wa" "$w"); ca=$(best "$ca" "$c"); }
        read -r w c mb <<<"${b%%|*}"
        [[ $wb == inf ]] && { wb=$w cb=$c; } || { wb=$(best "$wb" "$w"); cb=$(best "$cb" "$c"); }
    done
    echo "$exp old: ${wa} s wall, ${ca} s CPU (best of $runs, load $load), ${ma} MB peak | ${a#*|}"
    echo "$exp new: ${wb} s wall, ${cb} s CPU (best of $runs, load $load), ${mb} MB peak | ${b#*|}"
    echo "$exp ratio old/new: wall $(echo "scale=2; $wa / $wb" | bc), CPU $(echo "scale=2; $ca / $cb" | bc)"
done
