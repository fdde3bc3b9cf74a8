#!/usr/bin/env bash
# Builds (if needed) and runs the whole test suite. Tests that need ../shared/data (or $LVIO_DATA_DIR) skip with
# a message when it is absent. Pass --sanitize address,undefined or --sanitize thread for a sanitizer build.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
sanitize=""
if [[ "${1:-}" == "--sanitize" ]]; then
  sanitize="${2:?--sanitize needs address,undefined or thread}"
  shift 2
fi
if [[ -n "$sanitize" ]]; then
  export BUILD_DIR="${BUILD_DIR:-$root/build-${sanitize//,/-}}"
  export BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}"
  "$root/scripts/build.sh" -DLVIO_SANITIZE="$sanitize"
else
  "$root/scripts/build.sh"
fi
if [[ "$sanitize" == *thread* ]]; then
  export TSAN_OPTIONS="suppressions=$root/tests/tsan.supp ${TSAN_OPTIONS:-}"  # third-party reports only
fi
cd "${BUILD_DIR:-$root/build}"
ctest --output-on-failure -j "$(nproc)" "$@"
