#!/usr/bin/env bash
# Renders the report and screenshots its page in headless Chromium, to look at it as a reader
# would. Needs Debian's chromium (apt-get install chromium); writes report/shot-*.png.
#   scripts/screenshot-report.sh [DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-report}
cargo run --release --quiet -- report --out "$dir"
page="file://$(cd "$dir" && pwd)/index.html"
for width in 1280 800; do
  chromium --headless --no-sandbox --disable-gpu --disable-background-networking \
    --disable-component-update --disable-sync --no-first-run --hide-scrollbars \
    --user-data-dir="$(mktemp -d)" --window-size="$width,16000" \
    --screenshot="$dir/shot-$width.png" "$page" 2>/dev/null
  echo "wrote $dir/shot-$width.png"
done
