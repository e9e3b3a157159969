#!/usr/bin/env bash
# The main job: installs what is missing, builds storey, and compiles every example building
# (examples/NAME/NAME.scene) into out/NAME.glb.
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache (when installed) then hits across clones of the repository in other folders.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTOREY_BUILD_BENCH=OFF >/dev/null
cmake --build build -j "$(nproc)" --target storey
mkdir -p out
for dir in examples/*/; do
  name=$(basename "$dir")
  [ -f "$dir/$name.scene" ] || continue
  ./build/cli/storey compile "$dir/$name.scene" -o "out/$name.glb"
  echo "out/$name.glb ($(stat -c %s "out/$name.glb") bytes)"
done
