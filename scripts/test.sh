#!/usr/bin/env bash
# Sets up and builds vloc (scripts/setup.sh), then runs the whole test suite with ctest, each
# fuzzer briefly (scripts/fuzz.sh), and the suite again under the sanitizers (scripts/sanitize.sh).
# Tests that need ../shared/data or ../shared/models skip with a message when those are absent;
# point VLOC_DATA_DIR and VLOC_MODEL_DIR elsewhere to use other copies.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
# Each stage says how long it took.
stage_start=$SECONDS
stage_done() {
  echo "test: $1 took $((SECONDS - stage_start)) s ($((SECONDS / 60)) min since the start)"
  stage_start=$SECONDS
}
"$repo/scripts/setup.sh"
stage_done "set-up and build"
build_dir=${VLOC_BUILD_DIR:-$repo/build}
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" --timeout 600
stage_done "the test suite"
# Fuzz every parser (the map loader, the sequence, trajectory, image, config and COLMAP readers)
# for 30 s each in a small clang build of its own (build-fuzz/, about 6 minutes); a crash fails
# the run. VLOC_FUZZ_SECONDS changes the time per target, VLOC_SKIP_FUZZ=1 skips it.
if [[ ${VLOC_SKIP_FUZZ:-0} != 1 ]]; then
  "$repo/scripts/fuzz.sh"
  stage_done "fuzzing"
fi
# The whole suite under AddressSanitizer + UBSan (build-asan/), then the threaded pipeline tests
# under ThreadSanitizer (build-tsan/); any report fails the run. VLOC_SKIP_SANITIZE=1 skips them.
if [[ ${VLOC_SKIP_SANITIZE:-0} != 1 ]]; then
  "$repo/scripts/sanitize.sh" address
  stage_done "AddressSanitizer + UBSan"
  "$repo/scripts/sanitize.sh" thread
  stage_done "ThreadSanitizer"
fi
echo "test: all passed in $((SECONDS / 60)) min"
