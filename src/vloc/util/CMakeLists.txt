set(vloc_default_data_dir "")
set(vloc_default_model_dir "")
if(VLOC_DATA_DIR)
  set(vloc_default_data_dir "${VLOC_DATA_DIR}")
elseif(EXISTS "${PROJECT_SOURCE_DIR}/../shared/data")
  get_filename_component(vloc_default_data_dir "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
endif()
if(VLOC_MODEL_DIR)
  set(vloc_default_model_dir "${VLOC_MODEL_DIR}")
elseif(EXISTS "${PROJECT_SOURCE_DIR}/../shared/models")
  get_filename_component(vloc_default_model_dir "${PROJECT_SOURCE_DIR}/../shared/models" ABSOLUTE)
endif()

vloc_add_library(util
  SOURCES check.cc status.cc file.cc resources.cc timer.cc progress.cc config.cc memory.cc
  PUBLIC_DEPS spdlog::spdlog
  PRIVATE_DEPS yaml-cpp)
target_compile_definitions(vloc_util PRIVATE
  VLOC_DEFAULT_DATA_DIR="${vloc_default_data_dir}"
  VLOC_DEFAULT_MODEL_DIR="${vloc_default_model_dir}")

vloc_add_test(NAME vloc_util_test
  SOURCES status_test.cc file_test.cc timer_test.cc config_test.cc memory_test.cc
  DEPS vloc::util)

# libFuzzer target for the --config YAML reader (scripts/fuzz.sh seeds it with configs/*.yaml).
vloc_add_fuzzer(NAME vloc_config_fuzzer SOURCES config_fuzzer.cc DEPS vloc::util)
