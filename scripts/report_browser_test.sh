#!/usr/bin/env bash
# The HTML pages in a real headless browser: builds a view-dependent model, a small assembly and a
# sweep with the release binary, writes their pages, and checks each: browser_check.sh for the
# reports, the assembly report's pair layer (the correspondences drawn as segments), and the
# sweep's index page (cli_sweep's browser test).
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

# The sweep's index page: every alternative present, every thumbnail decoded.
"$ffdkit" sweep "$d/boat/project.toml" --out "$d/sweep" --no-reports --twist on,off \
  --total-elasticity 0.005 >/dev/null
chromium --headless --no-sandbox --disable-gpu --no-first-run --virtual-time-budget=10000 \
  --user-data-dir="$d/profile-sweep" --dump-dom "file://$d/sweep/index.html" \
  >"$d/sweep-dom.html" 2>/dev/null
FFDKIT_SWEEP="$d/sweep" FFDKIT_DOM="$d/sweep-dom.html" \
  cargo test -q -p ffdkit --release --test cli_sweep -- --ignored --exact browser_sweep_page_shows_every_alternative
echo "report_browser_test: sweep page passed"
