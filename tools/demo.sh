#!/usr/bin/env bash
# The main job: installs what is missing, builds storey, compiles every example building
# (examples/NAME/NAME.scene) into out/NAME.glb, renders its start view into out/NAME/ (colour,
# depth and labels, off-screen through EGL) and its paths into out/NAME-PATH.mp4, and drives
# the simulated robot through the test site's 13-minute survey into the dataset out/survey/,
# maps it by SLAM into out/survey-maps/, extracts the building's walls, doors, floors, stairs and
# obstacles into out/survey-building.scene (compiled into out/survey-building.glb) and measures
# them against the world the survey was simulated in.
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache (when installed) then hits across clones of the repository in other folders.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
bash tools/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j "$(nproc)" --target storey
mkdir -p out
for dir in examples/*/; do
  name=$(basename "$dir")
  [ -f "$dir/$name.scene" ] || continue
  ./build/cli/storey compile "$dir/$name.scene" -o "out/$name.glb"
  echo "out/$name.glb ($(stat -c %s "out/$name.glb") bytes)"
  ./build/cli/storey render "out/$name.glb" --size 1280x720 --depth --labels -o "out/$name"
  for path in $(sed -n 's/^navigate path \([A-Za-z_][A-Za-z0-9_]*\).*/\1/p' "$dir"/*.scene); do
    ./build/cli/storey render "out/$name.glb" --path "$path" --size 640x360 --no-color \
      --video "out/$name-$path.mp4"
    echo "out/$name-$path.mp4 ($(stat -c %s "out/$name-$path.mp4") bytes)"
  done
done
./build/cli/storey simulate examples/test-site/test-site.scene --path survey -o out/survey
echo "out/survey/ ($(du -sh out/survey | cut -f1)): the dataset a robot would record (docs/dataset-format.md)"
./build/cli/storey map out/survey -o out/survey-maps
./build/cli/storey extract out/survey-maps --run out/survey -o out/survey-building.scene \
  --debug-dir out/survey-extract
./build/cli/storey compile out/survey-building.scene -o out/survey-building.glb
./build/cli/storey eval semantics --truth out/survey --maps out/survey-maps \
  --scene out/survey-building.scene --debug-dir out/survey-extract
echo "out/survey-building.scene: the building as the pipeline writes it (docs/semantics.md)"
