#!/usr/bin/env bash
# Fuzzes one reader with libFuzzer under ASan + UBSan, in a clang build of its own (build-fuzz/):
#   scripts/fuzz.sh TARGET SECONDS [libFuzzer options...]   fuzz for SECONDS (0: until stopped)
#   scripts/fuzz.sh TARGET merge                            add what the runs found to the stored corpus
#   scripts/fuzz.sh list                                    the targets
# TARGET is a tests/fuzz/fuzz_TARGET.cpp. Each run starts from the stored corpus (tests/fuzz/corpus/TARGET), the
# stored regressions and, when ../shared/data is there, seeds cut from its real files; what it finds new goes to
# build-fuzz/corpus/TARGET and each crash, leak or timeout to build-fuzz/findings/TARGET/. A finding, once fixed,
# belongs in tests/fuzz/regressions/TARGET/, which the test suite replays.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
targets=$(cd "$root/tests/fuzz" && ls fuzz_*.cpp | grep -v fuzz_support | sed 's/^fuzz_//; s/\.cpp$//')
target="${1:?usage: scripts/fuzz.sh TARGET SECONDS|merge, or scripts/fuzz.sh list}"
if [[ "$target" == list ]]; then echo "$targets"; exit 0; fi
if ! grep -qx "$target" <<<"$targets"; then
  echo "scripts/fuzz.sh: no fuzz target '$target'; the targets are:" $targets >&2
  exit 2
fi
what="${2:?usage: scripts/fuzz.sh TARGET SECONDS|merge}"
shift 2
if ! command -v clang++ >/dev/null; then
  echo "scripts/fuzz.sh: clang++ not found; scripts/install-deps.sh installs clang and libFuzzer" >&2
  exit 2
fi

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DLVIO_FUZZ=ON -DLVIO_SANITIZE=address,undefined -DLVIO_BUILD_TESTS=OFF -DLVIO_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" --target "fuzz_$target"

stored="$root/tests/fuzz/corpus/$target"
work="$build/corpus/$target"
findings="$build/findings/$target"
seeds="$build/seeds/$target"
mkdir -p "$work" "$findings" "$seeds"
if [[ "$what" == merge ]]; then
  # Only inputs that add coverage, and none cut from the real data, which is not to be committed.
  own="$build/own/$target"
  rm -rf "$own" && mkdir -p "$own" && cp -r "$stored"/. "$own"/
  "$build/bin/fuzz_$target" -merge=1 "$stored" "$work" "$@"
  python3 "$root/scripts/fuzz_seeds.py" --drop-real "$target" "$stored" "$own"
  exit 0
fi
python3 "$root/scripts/fuzz_seeds.py" "$target" "$seeds"
inputs=("$work" "$stored" "$seeds")
[[ -d "$root/tests/fuzz/regressions/$target" ]] && inputs+=("$root/tests/fuzz/regressions/$target")
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
exec "$build/bin/fuzz_$target" -max_total_time="$what" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -artifact_prefix="$findings/" -print_final_stats=1 "$@" "${inputs[@]}"
