#!/usr/bin/env bash
# Builds the libFuzzer target of the prior-map loader (vloc_map_io_fuzzer) with clang in its own
# small build folder (only the map library and its dependencies, instrumented with
# -fsanitize=fuzzer-no-link,address,undefined), seeds a corpus with small valid maps and fuzzes
# DeserializeMap for $VLOC_FUZZ_SECONDS seconds (default 30). A crash, leak, sanitizer report or
# timeout makes it exit non-zero; the reproducer is left in the build folder (crash-*, leak-*).
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${VLOC_FUZZ_BUILD_DIR:-$repo/build-fuzz}
seconds=${VLOC_FUZZ_SECONDS:-30}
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
cmake --build "$build_dir" --target vloc_map_io_fuzzer vloc_map_fuzz_seed -j "$(nproc)"
corpus="$build_dir/map_fuzz_corpus"
mkdir -p "$corpus"
"$build_dir/src/vloc/map/vloc_map_fuzz_seed" "$corpus"
cd "$build_dir"
echo "fuzz: vloc_map_io_fuzzer for ${seconds} s"
status=0
"$build_dir/src/vloc/map/vloc_map_io_fuzzer" -max_total_time="$seconds" -rss_limit_mb=2048 \
  -timeout=10 -max_len=65536 -print_final_stats=1 "$corpus" >"$build_dir/map_fuzz.log" 2>&1 || status=$?
grep -E "^(Done|stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb)|ERROR|SUMMARY" \
  "$build_dir/map_fuzz.log" || true
if [[ $status -ne 0 ]]; then
  tail -n 40 "$build_dir/map_fuzz.log" >&2
  echo "fuzz: FAILED (exit $status); log and reproducer in $build_dir" >&2
  exit "$status"
fi
echo "fuzz: passed"
