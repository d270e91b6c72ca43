# The prior map: data, the versioned binary file format and the queries of the localizer.
find_package(ZLIB REQUIRED)

vloc_add_library(map
  SOURCES global_descriptor.cc prior_map.cc map_io.cc map_index.cc synthetic_map.cc
  PUBLIC_DEPS vloc::features vloc::camera vloc::geometry vloc::util opencv_core Eigen3::Eigen
  PRIVATE_DEPS ZLIB::ZLIB)

vloc_add_test(NAME vloc_map_test
  SOURCES global_descriptor_test.cc map_io_test.cc map_index_test.cc
  DEPS vloc::map vloc::testing ZLIB::ZLIB)

vloc_add_benchmark(NAME vloc_map_benchmark
  SOURCES map_benchmark.cc
  DEPS vloc::map)

# libFuzzer target for DeserializeMap (clang only) and the tool writing its seed corpus. For
# coverage-guided fuzzing of the loader itself, configure the whole build with
# CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined (scripts/test.sh does, in its own
# small build folder).
option(VLOC_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
if(VLOC_BUILD_FUZZERS)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(vloc_map_io_fuzzer map_io_fuzzer.cc)
    target_link_libraries(vloc_map_io_fuzzer PRIVATE vloc::map)
    target_compile_options(vloc_map_io_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(vloc_map_io_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    add_executable(vloc_map_fuzz_seed map_fuzz_seed.cc)
    target_link_libraries(vloc_map_fuzz_seed PRIVATE vloc::map)
    vloc_set_warnings(vloc_map_fuzz_seed)
  else()
    message(WARNING "VLOC_BUILD_FUZZERS needs clang; the fuzzers are not built")
  endif()
endif()
