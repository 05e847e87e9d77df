#!/usr/bin/env bash
# The HTML reports in a real headless browser (issue 6): builds a view-dependent model and a small
# assembly with the release binary, writes their reports, and checks each with browser_check.sh,
# and that the assembly report's viewer draws its pair layer (the correspondences as segments).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cargo build --release -q -p ffdkit
ffdkit=$root/target/release/ffdkit
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT

"$ffdkit" vdm --base builtin:sphere --view1 +z --target builtin:cube --view2 +x --out "$d/sphube.obj" >/dev/null
"$ffdkit" report "$d/sphube.json"
bash scripts/browser_check.sh "$d/sphube.report.html"

"$ffdkit" synth boat --out "$d/boat" --planks 6 --points-per-plank 2000 >/dev/null
"$ffdkit" assemble "$d/boat/project.toml" --out "$d/run" --quiet >/dev/null
"$ffdkit" report "$d/run"
bash scripts/browser_check.sh "$d/run/report.html" "$d/check"
# The pair layer: present (its legend) and non-empty (pair segments drawn in the state shown).
grep -q 'id="ffdkit-viewer-legend"' "$d/check/dom.html" || { echo "report_browser_test: no pair legend" >&2; exit 1; }
grep -Eq 'data-pairs="[1-9][0-9]*"' "$d/check/dom.html" || { echo "report_browser_test: no pair segments drawn" >&2; exit 1; }
echo "report_browser_test: pair layer drawn ($(grep -Eo 'data-pairs="[0-9]+"' "$d/check/dom.html"))"
