#!/usr/bin/env bash
# Builds vloc's libFuzzer targets with clang in their own small build folder (build-fuzz/: only
# the libraries the fuzzers need, instrumented with -fsanitize=fuzzer-no-link,address,undefined,
# no ONNX Runtime, no tests), seeds each corpus (the seed tools, configs/*.yaml) and runs each
# target for $VLOC_FUZZ_SECONDS seconds (default 30), one after the other:
#
#   scripts/fuzz.sh                  every target
#   scripts/fuzz.sh tum image        the named ones (names as in the table below)
#
# Prints executions, exec/s and corpus size per target. A crash, leak, sanitizer report (UB
# aborts), out-of-memory or timeout of any target makes it exit non-zero; the reproducer is left
# in build-fuzz/fuzz/artifacts/<target>/ and the log in build-fuzz/fuzz/logs/<target>.log.
# Reproduce with `build-fuzz/<path of the fuzzer> REPRODUCER`. The corpora grow across runs in
# build-fuzz/fuzz/corpus/<target>/. VLOC_FUZZ_BUILD_DIR moves the build folder;
# VLOC_FUZZ_NO_BUILD=1 skips building (to run two targets at a time once built).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${VLOC_FUZZ_BUILD_DIR:-$repo/build-fuzz}
seconds=${VLOC_FUZZ_SECONDS:-30}

# name, fuzzer (relative to the build folder), -max_len. The sequence readers' files are text of
# a few lines; images stay small so that no input decodes for long.
targets=(
  "map_io      src/vloc/map/vloc_map_io_fuzzer                 65536"
  "sequence    src/vloc/dataset/fuzz/vloc_sequence_fuzzer      8192"
  "tum         src/vloc/dataset/fuzz/vloc_tum_fuzzer           8192"
  "euroc       src/vloc/dataset/fuzz/vloc_euroc_fuzzer         8192"
  "kitti       src/vloc/dataset/fuzz/vloc_kitti_fuzzer         8192"
  "fourseasons src/vloc/dataset/fuzz/vloc_fourseasons_fuzzer   8192"
  "trajectory  src/vloc/dataset/fuzz/vloc_trajectory_fuzzer    8192"
  "image       src/vloc/dataset/fuzz/vloc_image_fuzzer         4096"
  "config      src/vloc/util/vloc_config_fuzzer                16384"
  "colmap_text   src/vloc/mapping/vloc_colmap_text_fuzzer      8192"
  "colmap_binary src/vloc/mapping/vloc_colmap_binary_fuzzer    8192"
)
seed_tools=(src/vloc/dataset/fuzz/vloc_dataset_fuzz_seed src/vloc/mapping/vloc_colmap_fuzz_seed)

selected=("$@")
if [[ ${#selected[@]} -eq 0 ]]; then
  for entry in "${targets[@]}"; do selected+=("${entry%% *}"); done
fi
run=()
for name in "${selected[@]}"; do
  found=""
  for entry in "${targets[@]}"; do
    if [[ ${entry%% *} == "$name" ]]; then found=$entry; fi
  done
  if [[ -z $found ]]; then
    echo "fuzz: unknown target '$name'" >&2
    exit 2
  fi
  run+=("$found")
done

if [[ ${VLOC_FUZZ_NO_BUILD:-0} != 1 ]]; then
  if ! command -v clang++ >/dev/null; then
    echo "fuzz: clang++ not found (scripts/setup.sh installs clang)" >&2
    exit 1
  fi
  generator=()
  if command -v ninja >/dev/null; then generator=(-G Ninja); fi
  if [[ ! -f "$build_dir/CMakeCache.txt" ]]; then
    cmake -S "$repo" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined" \
      -DVLOC_BUILD_FUZZERS=ON -DVLOC_BUILD_TESTS=OFF -DVLOC_BUILD_BENCHMARKS=OFF \
      -DVLOC_WITH_ONNXRUNTIME=OFF >/dev/null
  fi
  build_targets=(vloc_map_fuzz_seed)
  for tool in "${seed_tools[@]}"; do build_targets+=("$(basename "$tool")"); done
  for entry in "${run[@]}"; do
    read -r _ path _ <<<"$entry"
    build_targets+=("$(basename "$path")")
  done
  cmake --build "$build_dir" --target "${build_targets[@]}" -j "$(nproc)"
fi

fuzz_dir="$build_dir/fuzz"
mkdir -p "$fuzz_dir/seeds" "$fuzz_dir/logs"
mkdir -p "$fuzz_dir/seeds/vloc_map_io_fuzzer"
"$build_dir/src/vloc/map/vloc_map_fuzz_seed" "$fuzz_dir/seeds/vloc_map_io_fuzzer" >/dev/null
for tool in "${seed_tools[@]}"; do
  if [[ -x "$build_dir/$tool" ]]; then "$build_dir/$tool" "$fuzz_dir/seeds" >/dev/null; fi
done
mkdir -p "$fuzz_dir/seeds/vloc_config_fuzzer"
cp "$repo"/configs/*.yaml "$fuzz_dir/seeds/vloc_config_fuzzer/"

# UB is reported as a crash (the fuzzer stops and keeps the input), as are leaks.
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
failed=()
printf "fuzz: %-14s %8s %12s %8s %8s\n" target seconds executions exec/s corpus
for entry in "${run[@]}"; do
  read -r name path max_len <<<"$entry"
  fuzzer="$build_dir/$path"
  binary=$(basename "$path")
  corpus="$fuzz_dir/corpus/$name"
  artifacts="$fuzz_dir/artifacts/$name"
  log="$fuzz_dir/logs/$name.log"
  mkdir -p "$corpus" "$artifacts"
  status=0
  (cd "$fuzz_dir" && "$fuzzer" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -max_len="$max_len" -print_final_stats=1 -artifact_prefix="$artifacts/" \
    "$corpus" "$fuzz_dir/seeds/$binary") >"$log" 2>&1 || status=$?
  executions=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
  size=$(find "$corpus" -type f | wc -l)
  printf "fuzz: %-14s %8s %12s %8s %8s\n" "$name" "$seconds" "${executions:-?}" "${speed:-?}" \
    "$size"
  if [[ $status -ne 0 ]] || grep -q "runtime error:" "$log"; then
    grep -E "ERROR|SUMMARY|runtime error" "$log" | head -n 5 >&2 || true
    echo "fuzz: $name FAILED (exit $status); log $log, reproducer in $artifacts/:" >&2
    ls "$artifacts" >&2 || true
    failed+=("$name")
  fi
done
if [[ ${#failed[@]} -ne 0 ]]; then
  echo "fuzz: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: passed"
