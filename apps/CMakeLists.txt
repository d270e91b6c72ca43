# Every command of the binary, as a library: the binary is its main(), and the command-line
# test walks every command of it in process.
add_library(vloc_cli STATIC
  command_line.cc
  command_table.cc
  config_command.cc
  extractor_by_name.cc
  flag_parsing.cc
  frame_loop.cc
  stop_signal.cc
  dataset_command.cc
  eval_command.cc
  features_command.cc
  features_bench_command.cc
  features_eval_command.cc
  features_match_command.cc
  synth_command.cc
  odometry_command.cc
  odometry_readout_command.cc
  map_command.cc
  map_retrieval_command.cc
  localize_image_command.cc
  localize_command.cc)
target_link_libraries(vloc_cli
  PUBLIC CLI11::CLI11 vloc::util
  PRIVATE vloc::geometry vloc::camera vloc::dataset vloc::eval vloc::viz vloc::features vloc::matching vloc::synth vloc::pipeline vloc::map vloc::mapping vloc::localization
  spdlog::spdlog nlohmann_json::nlohmann_json glog::glog)
vloc_set_warnings(vloc_cli)

add_executable(vloc vloc.cc)
target_link_libraries(vloc PRIVATE vloc_cli spdlog::spdlog glog::glog)
vloc_set_warnings(vloc)
set_target_properties(vloc PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
if(VLOC_ONNXRUNTIME_LIB_DIR)
  # The vloc binary finds libonnxruntime.so where the build found it.
  set_target_properties(vloc PROPERTIES BUILD_RPATH "${VLOC_ONNXRUNTIME_LIB_DIR}")
endif()

# Every command's usage and bad-value paths, parsed in process.
vloc_add_test(NAME vloc_command_line_test
  SOURCES command_line_test.cc
  DEPS vloc_cli)
