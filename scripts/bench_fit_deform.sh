#!/usr/bin/env bash
# Whole-process seconds of `ffdkit fit` and `ffdkit deform` on a 1.4 M-point plank, for a
# baseline binary and the one built here, side by side, with the ratio.
#
#   scripts/bench_fit_deform.sh BASELINE_BINARY [POINTS]
#
# The plank (12 m x 0.5 m x 0.06 m, bent to an arc of sagitta 0.6 m, both faces, seeded) is
# made by a one-line awk generator and converted to binary PLY by the new binary; the deform
# target moves two control points and twists. Needs awk and jq. Figures are wall and user
# seconds from /usr/bin/time, each the best of RUNS (default 3) runs; STEPS (default
# "fit deform") picks the commands (the baseline fit takes ~40 s or more).
set -euo pipefail

if [[ $# -lt 1 || ! -x $1 ]]; then
  echo "usage: $0 BASELINE_BINARY [POINTS]" >&2
  exit 2
fi
base=$(realpath "$1")
n=${2:-1400000}
runs=${RUNS:-3}
steps=${STEPS:-fit deform}
root=$(cd "$(dirname "$0")/.." && pwd)
(cd "$root" && cargo build --release -q -p ffdkit)
new=$root/target/release/ffdkit

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
awk -v n="$n" 'BEGIN{srand(1); L=12; s=0.6; R=(L*L/4+s*s)/(2*s); printf "ply\nformat ascii 1.0\nelement vertex %d\nproperty double x\nproperty double y\nproperty double z\nend_header\n", n; for(i=0;i<n;i++){u=rand()*L-L/2; y=(rand()-0.5)*0.5; z=(rand()<0.5?0.03:-0.03)+(rand()-0.5)*0.004; a=u/R; r=R+z; printf "%.6f %.6f %.6f\n", r*sin(a), y, r*cos(a)-R}}' >"$work/plank.txt.ply"
"$new" convert "$work/plank.txt.ply" "$work/plank.ply" >/dev/null
"$new" fit "$work/plank.ply" --out "$work/ruled.json" 2>/dev/null
jq '.control_points |= [.[0], (.[1] | .[2] += 0.2), (.[2] | .[1] += 0.05), .[3]] | .twist = [0, 0.05, -0.05, 0.1]' \
  "$work/ruled.json" >"$work/target.json"

# best wall and user seconds of $runs runs of "$@"
best() {
  local w u bw=1e9 bu=1e9
  for ((k = 0; k < runs; k++)); do
    /usr/bin/time -f "%e %U" -o "$work/time" "$@" >/dev/null 2>&1
    read -r w u <"$work/time"
    bw=$(awk -v a="$bw" -v b="$w" 'BEGIN{print (b<a)?b:a}')
    bu=$(awk -v a="$bu" -v b="$u" 'BEGIN{print (b<a)?b:a}')
  done
  echo "$bw $bu"
}

echo "points: $n ($(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg))"
printf '%-8s %22s %22s %10s\n' step "baseline wall/user s" "new wall/user s" "ratio wall"
for step in $steps; do
  if [[ $step == fit ]]; then
    args=(fit "$work/plank.ply" --out "$work/out.json")
  else
    args=(deform "$work/plank.ply" --ruled "$work/ruled.json" --target "$work/target.json" --out "$work/out.ply")
  fi
  read -r bw bu < <(best "$base" "${args[@]}")
  read -r nw nu < <(best "$new" "${args[@]}")
  printf '%-8s %22s %22s %10s\n' "$step" "$bw / $bu" "$nw / $nu" "$(awk -v a="$bw" -v b="$nw" 'BEGIN{printf "%.1f", a/b}')"
done
