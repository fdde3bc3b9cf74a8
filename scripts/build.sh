#!/usr/bin/env bash
# Configures and builds Lvio-Fusion. BUILD_DIR (default build) and BUILD_TYPE (default Release) select the tree;
# extra arguments go to cmake's configure step, e.g. -DLVIO_SANITIZE=address,undefined. BUILD_TARGETS (default:
# everything) names the targets to build.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" -DLVIO_WERROR=ON "$@"
targets=()
for t in ${BUILD_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build "$build_dir" -j "$(nproc)" "${targets[@]}"
