#!/usr/bin/env bash
# storey's renderer beside three.js (GLTFLoader in headless Chromium, WebGL on SwiftShader) on
# the same scenes, cameras and image size, in one run on one machine. Prints both tables and
# a side-by-side summary. Not part of CI (it takes minutes).
#   bash bench/render_bench.sh            1280x720, 60 frames (5 for three.js on 100k)
#   SIZE=640x480 FRAMES=30 bash bench/render_bench.sh
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
size=${SIZE:-1280x720}
frames=${FRAMES:-60}
large_frames=${LARGE_FRAMES:-5}

if [ ! -x "$build/bench/render_bench" ] || [ ! -x "$build/cli/storey" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" --target render_bench storey -j "$(nproc)"
fi
if [ ! -x /usr/bin/chromium ]; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium
fi
if [ ! -d tools/preview/node_modules/three ]; then
  (cd tools/preview && npm ci --no-audit --no-fund --loglevel=error)
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/bench/render_bench" --size "$size" --frames "$frames" | tee "$tmp/ours.txt"
"$build/bench/render_bench" --write-generated "$tmp/generated.scene"

echo
echo "three.js $(node -p "require('./tools/preview/node_modules/three/package.json').version") in headless Chromium, lit, no antialiasing, each frame read back:"
node tools/preview/reference.mjs bench examples/test-site/test-site.scene --view lab_entrance \
  --size "$size" --frames "$frames" --storey "$build/cli/storey" | tee "$tmp/three_building.json"
node tools/preview/reference.mjs bench "$tmp/generated.scene" --size "$size" \
  --frames "$large_frames" --storey "$build/cli/storey" | tee "$tmp/three_generated.json"

fps() { node -p "JSON.parse(require('fs').readFileSync('$1','utf8')).fps.toFixed(2)"; }
ours_building=$(awk -F'\t' '$1=="summary" {print $3; exit}' "$tmp/ours.txt")
ours_generated=$(awk -F'\t' '$1=="summary" {v=$3} END {print v}' "$tmp/ours.txt")
three_building=$(fps "$tmp/three_building.json")
three_generated=$(fps "$tmp/three_generated.json")
echo
echo "side by side at $size (frames/s; storey: read back through 3 buffers, no MSAA):"
printf '%-22s %10s %10s %8s\n' scene storey three.js ratio
row() { awk -v n="$1" -v a="$2" -v b="$3" 'BEGIN { printf "%-22s %10.2f %10.2f %7.1fx\n", n, a, b, a / b }'; }
row "example building" "$ours_building" "$three_building"
row "generated 100k" "$ours_generated" "$three_generated"
