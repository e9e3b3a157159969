#!/usr/bin/env bash
# Installs what is missing, builds storey and runs every test (ctest). Extra arguments go to
# cmake's configure step, e.g. tools/test.sh -DSTOREY_SANITIZE=ON with BUILD_DIR=build-asan.
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache (when installed) then hits across clones of the repository in other folders.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
bash tools/install-deps.sh  # a no-op when everything is there; the validator test needs npm's package
build=${BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTOREY_BUILD_BENCH=ON "$@" >/dev/null
cmake --build "$build" -j "$(nproc)"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)"
