#!/usr/bin/env bash
# The HTML pages in a real headless browser: builds a view-dependent model, a small assembly and a
# sweep with the release binary, writes their reports, and checks each (browser_check.sh, cli_sweep).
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
bash scripts/browser_check.sh "$d/run/report.html"

# The sweep's index page: every alternative present, every thumbnail decoded.
"$ffdkit" sweep "$d/boat/project.toml" --out "$d/sweep" --no-reports --twist on,off \
  --total-elasticity 0.005 >/dev/null
chromium --headless --no-sandbox --disable-gpu --no-first-run --virtual-time-budget=10000 \
  --user-data-dir="$d/profile-sweep" --dump-dom "file://$d/sweep/index.html" \
  >"$d/sweep-dom.html" 2>/dev/null
FFDKIT_SWEEP="$d/sweep" FFDKIT_DOM="$d/sweep-dom.html" \
  cargo test -q -p ffdkit --release --test cli_sweep -- --ignored --exact browser_sweep_page_shows_every_alternative
echo "report_browser_test: sweep page passed"
