#!/usr/bin/env bash
# Whole-process `ffdkit assemble` of two binaries side by side on the same synthetic boat:
# Exp. 1 (scanned state) and Exp. 2 (--from-flat), wall and CPU seconds and peak memory from
# /usr/bin/time -v, the answer each binary printed, and the ratio old/new.
#
#   scripts/bench_assemble.sh OLD_FFDKIT NEW_FFDKIT [synth boat options…]
#
# The boat is made once with NEW_FFDKIT (`synth boat`, defaults: 26 × 30 k points) in a
# temporary directory, removed at the end. Runs alternate old/new so both see the same load.
set -euo pipefail
if [[ $# -lt 2 ]]; then
    echo "usage: $0 OLD_FFDKIT NEW_FFDKIT [synth boat options...]" >&2
    exit 2
fi
old=$1 new=$2
shift 2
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
for exp in exp1 exp2; do
    flags=()
    [[ $exp == exp2 ]] && flags=(--from-flat)
    a=$(run "$exp-old" "$old" "${flags[@]}")
    b=$(run "$exp-new" "$new" "${flags[@]}")
    read -r wa ca ma <<<"${a%%|*}"
    read -r wb cb mb <<<"${b%%|*}"
    echo "$exp old: ${wa} s wall, ${ca} s CPU, ${ma} MB peak | ${a#*|}"
    echo "$exp new: ${wb} s wall, ${cb} s CPU, ${mb} MB peak | ${b#*|}"
    echo "$exp ratio old/new: wall $(echo "scale=2; $wa / $wb" | bc), CPU $(echo "scale=2; $ca / $cb" | bc)"
done
