#!/usr/bin/env bash
# Loads an ffdkit report page in headless Chromium, from disk with the network unused, and fails
# unless: the page logged no console error, every embedded image decoded in the browser and is
# non-blank, and the WebGL viewer's canvas shows more than a uniform colour in a screenshot.
#
#   scripts/browser_check.sh REPORT.html [OUT_DIR]
#
# OUT_DIR (default: a temporary directory, removed) keeps screenshot.png, dom.html and
# console.log for a look. Installs Debian's chromium when it is missing (needs root). The pixel
# checks are the Rust test `browser_output_shows_images_and_viewer` in
# crates/cli/tests/cli_report.rs (ignored in plain `cargo test`), run here on the browser's output.
set -euo pipefail

if [[ $# -lt 1 || ! -f $1 ]]; then
  echo "usage: $0 REPORT.html [OUT_DIR]" >&2
  exit 2
fi
report=$(realpath "$1")
root=$(cd "$(dirname "$0")/.." && pwd)

if ! command -v chromium >/dev/null; then
  echo "browser_check: installing chromium" >&2
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out=${2:-$work}
mkdir -p "$out"

# WebGL without a GPU: ANGLE on SwiftShader (CPU).
flags=(--headless --no-sandbox --disable-gpu --disable-quic --no-first-run
  --disable-background-networking --disable-component-update --disable-sync
  --use-gl=angle --use-angle=swiftshader --enable-unsafe-swiftshader
  --hide-scrollbars --virtual-time-budget=10000 --enable-logging=stderr --v=0)
url="file://$report"

chromium "${flags[@]}" --window-size=1280,2000 --user-data-dir="$work/profile-dom" --dump-dom "$url" \
  >"$out/dom.html" 2>"$out/console.log"
# Make the screenshot tall enough to hold the viewer's canvas (data-rect="x,y,w,h").
height=2000
if rect=$(grep -o 'data-rect="[0-9,]*"' "$out/dom.html" | head -n 1 | grep -o '[0-9,]*,[0-9]*'); then
  IFS=, read -r _ y _ h <<<"$rect"
  height=$((y + h + 40 > height ? y + h + 40 : height))
fi
chromium "${flags[@]}" --window-size=1280,$height --user-data-dir="$work/profile-shot" \
  --screenshot="$out/screenshot.png" "$url" >/dev/null 2>>"$out/console.log"

# Console messages are logged as `...:INFO:CONSOLE:LINE] "text", source: URL (LINE)` whatever
# their level (console.error included), uncaught exceptions as `"Uncaught ..."`. The page logs
# nothing when it works, so any console message fails the check, except SwiftShader's
# "GL Driver Message" performance notes about ReadPixels.
console=$(grep -E ':CONSOLE[:(]' "$out/console.log" | grep -v 'GL Driver Message' || true)
if [[ -n $console ]]; then
  echo "browser_check: the page logged to the console:" >&2
  echo "$console" >&2
  exit 1
fi
[[ -s $out/screenshot.png ]] || { echo "browser_check: no screenshot" >&2; exit 1; }

cd "$root"
FFDKIT_REPORT="$report" FFDKIT_DOM="$out/dom.html" FFDKIT_SCREENSHOT="$out/screenshot.png" \
  cargo test -q -p ffdkit --release --test cli_report -- --ignored --exact browser_output_shows_images_and_viewer
echo "browser_check: $report passed${2:+ (screenshot: $out/screenshot.png)}"
