#!/usr/bin/env bash
# Builds vloc with a sanitizer in a folder of its own and runs tests there; any report fails.
#
#   scripts/sanitize.sh address   AddressSanitizer + UndefinedBehaviorSanitizer (UB is fatal),
#                                 the whole ctest suite, in build-asan/
#   scripts/sanitize.sh thread    ThreadSanitizer, the tests that run the tracking, local-mapping
#                                 and aligner threads together (the odometry and localizer
#                                 pipeline tests, a held and a failing aligner among them, and
#                                 the threaded determinism runs), in build-tsan/
#
# Optimised (-O1) with line tables, no benchmarks, compiled with clang (which scripts/setup.sh
# installs for the fuzzers). UBSan runs every check but five, which nearly double the compile
# time of vloc's Eigen-heavy code (one test file, clang: ASan + all of UBSan 37 s, ASan alone
# 21 s, and without these five UBSan adds next to nothing): null and object-size (ASan stops the
# same bad accesses), alignment (x86-64 does not fault on it; Eigen checks its own),
# pointer-overflow and vptr. VLOC_UBSAN_ALL=1 keeps all of them (in a build folder of its own:
# the flags are set when a folder is first configured). $VLOC_SANITIZE_CXX picks another
# compiler (g++ works too, about 1.5 times slower), $VLOC_SANITIZE_BUILD_DIR another folder.
# Needs what scripts/setup.sh installs (run it first).
set -euo pipefail
if [[ $# -ne 1 || ( $1 != address && $1 != thread ) ]]; then
  echo "usage: $0 address|thread" >&2
  exit 2
fi
kind=$1
repo=$(cd "$(dirname "$0")/.." && pwd)
suffix=$([[ $kind == address ]] && echo asan || echo tsan)
build_dir=${VLOC_SANITIZE_BUILD_DIR:-$repo/build-$suffix}
with_ort=OFF
[[ -f "$repo/third_party/onnxruntime/lib/libonnxruntime.so" ]] && with_ort=ON
generator=()
if command -v ninja >/dev/null; then generator=(-G Ninja); fi
cxx=${VLOC_SANITIZE_CXX:-clang++}
if ! command -v "$cxx" >/dev/null; then
  echo "sanitize: $cxx not found (scripts/setup.sh installs clang; or set VLOC_SANITIZE_CXX=g++)" >&2
  exit 2
fi
ubsan_skip=alignment,null,object-size,pointer-overflow,vptr
[[ ${VLOC_UBSAN_ALL:-0} == 1 ]] && ubsan_skip=""
if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
  cmake -S "$repo" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_COMPILER="$cxx" -DVLOC_UBSAN_SKIP="$ubsan_skip" \
    -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g1 -DNDEBUG" -DVLOC_SANITIZE="$kind" \
    -DVLOC_BUILD_BENCHMARKS=OFF -DVLOC_WITH_ONNXRUNTIME=$with_ort >/dev/null
fi
suppressions="$repo/scripts/sanitizer_suppressions"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0"
export LSAN_OPTIONS="suppressions=$suppressions/lsan.txt:print_suppressions=0"
export TSAN_OPTIONS="suppressions=$suppressions/tsan.txt:halt_on_error=1:second_deadlock_stack=1"
start=$SECONDS
if [[ $kind == address ]]; then
  cmake --build "$build_dir" -j "$(nproc)"
  echo "sanitize: address build took $((SECONDS - start)) s"
  ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" --timeout 1500
else
  cmake --build "$build_dir" -j "$(nproc)" --target vloc_pipeline_test vloc_pipeline_determinism_test
  echo "sanitize: thread build took $((SECONDS - start)) s"
  ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" --timeout 1500 \
    -R '^(OdometryPipelineTest|LocalizerPipelineTest|DeterminismTest)\.'
fi
echo "sanitize: $kind passed in $((SECONDS - start)) s"
