# The prior map: data, the versioned binary file format and the queries of the localizer.
find_package(ZLIB REQUIRED)

vloc_add_library(map
  SOURCES global_descriptor.cc prior_map.cc map_io.cc map_index.cc synthetic_map.cc
  PUBLIC_DEPS vloc::features vloc::camera vloc::geometry vloc::util opencv_core Eigen3::Eigen
  PRIVATE_DEPS ZLIB::ZLIB)

vloc_add_test(NAME vloc_map_test
  SOURCES global_descriptor_test.cc map_io_test.cc map_index_test.cc prior_map_test.cc
  DEPS vloc::map vloc::testing ZLIB::ZLIB)

# Forks a map writer and SIGKILLs it mid-save (issue 16); its own binary, as it forks.
vloc_add_test(NAME vloc_map_write_kill_test
  SOURCES map_write_kill_test.cc
  DEPS vloc::map vloc::testing)

vloc_add_benchmark(NAME vloc_map_benchmark
  SOURCES map_benchmark.cc
  DEPS vloc::map)

# libFuzzer target for DeserializeMap and the tool writing its seed corpus (scripts/fuzz.sh).
vloc_add_fuzzer(NAME vloc_map_io_fuzzer SOURCES map_io_fuzzer.cc DEPS vloc::map)
if(VLOC_FUZZERS_SUPPORTED)
  add_executable(vloc_map_fuzz_seed map_fuzz_seed.cc)
  target_link_libraries(vloc_map_fuzz_seed PRIVATE vloc::map)
  vloc_set_warnings(vloc_map_fuzz_seed)
endif()
