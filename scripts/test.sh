#!/usr/bin/env bash
# Sets up and builds vloc (scripts/setup.sh), then runs the whole test suite with ctest and fuzzes
# the map loader briefly (scripts/fuzz_map.sh).
# Tests that need ../shared/data or ../shared/models skip with a message when those are absent;
# point VLOC_DATA_DIR and VLOC_MODEL_DIR elsewhere to use other copies.
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
"$repo/scripts/setup.sh"
build_dir=${VLOC_BUILD_DIR:-$repo/build}
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" --timeout 600
# Fuzz the prior-map loader for 30 s in a small clang build of its own (build-fuzz/); a crash
# fails the run. VLOC_FUZZ_SECONDS changes the time, VLOC_SKIP_FUZZ=1 skips it.
if [[ ${VLOC_SKIP_FUZZ:-0} != 1 ]]; then
  "$repo/scripts/fuzz_map.sh"
fi
