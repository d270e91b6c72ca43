# libFuzzer targets of the dataset readers (VLOC_BUILD_FUZZERS, clang; scripts/fuzz.sh builds and
# runs them): one per reader family, all through the readers' public functions. The support
# library writes a fuzz input as the files of a folder (fuzz_files.h) and opens it
# (sequence_folder.h); vloc_dataset_fuzz_seed writes the seed corpora.
vloc_add_library(dataset_fuzz
  SOURCES fuzz_files.cc sequence_folder.cc
  PUBLIC_DEPS vloc::dataset vloc::util)

vloc_add_fuzzer(NAME vloc_sequence_fuzzer SOURCES sequence_fuzzer.cc DEPS vloc::dataset_fuzz)
vloc_add_fuzzer(NAME vloc_tum_fuzzer SOURCES tum_fuzzer.cc DEPS vloc::dataset_fuzz)
vloc_add_fuzzer(NAME vloc_euroc_fuzzer SOURCES euroc_fuzzer.cc DEPS vloc::dataset_fuzz)
vloc_add_fuzzer(NAME vloc_kitti_fuzzer SOURCES kitti_fuzzer.cc
  DEPS vloc::dataset_fuzz opencv_imgcodecs)
vloc_add_fuzzer(NAME vloc_fourseasons_fuzzer SOURCES fourseasons_fuzzer.cc DEPS vloc::dataset_fuzz)
vloc_add_fuzzer(NAME vloc_trajectory_fuzzer SOURCES trajectory_fuzzer.cc DEPS vloc::dataset_fuzz)
vloc_add_fuzzer(NAME vloc_image_fuzzer SOURCES image_fuzzer.cc
  DEPS vloc::dataset opencv_imgcodecs)

add_executable(vloc_dataset_fuzz_seed dataset_fuzz_seed.cc)
target_link_libraries(vloc_dataset_fuzz_seed PRIVATE vloc::dataset_fuzz opencv_core opencv_imgcodecs)
vloc_set_warnings(vloc_dataset_fuzz_seed)
