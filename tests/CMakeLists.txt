# Cross-module integration tests and tests of the vloc binary.

# `vloc eval` end to end: runs the built binary, so it depends on it.
vloc_add_test(NAME vloc_eval_cli_test
  SOURCES eval_cli_test.cc
  DEPS vloc::testing vloc::util vloc::map nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs)
if(TARGET vloc_eval_cli_test)
  target_compile_definitions(vloc_eval_cli_test PRIVATE VLOC_BINARY="$<TARGET_FILE:vloc>")
  add_dependencies(vloc_eval_cli_test vloc)
endif()

# `vloc localize-image` end to end: its input errors and JSON output.
vloc_add_test(NAME vloc_localize_image_cli_test
  SOURCES localize_image_cli_test.cc
  DEPS vloc::testing vloc::map opencv_core opencv_imgcodecs)
if(TARGET vloc_localize_image_cli_test)
  target_compile_definitions(vloc_localize_image_cli_test PRIVATE VLOC_BINARY="$<TARGET_FILE:vloc>")
  add_dependencies(vloc_localize_image_cli_test vloc)
endif()

# `vloc localize` end to end: its input errors, the odometry baseline's outputs, and a night
# localized in a day map (hierarchical and learned) within measured ATE bounds.
vloc_add_test(NAME vloc_localize_cli_test
  SOURCES localize_cli_test.cc
  DEPS vloc::testing vloc::dataset vloc::map nlohmann_json::nlohmann_json opencv_core)
if(TARGET vloc_localize_cli_test)
  target_compile_definitions(vloc_localize_cli_test PRIVATE VLOC_BINARY="$<TARGET_FILE:vloc>")
  add_dependencies(vloc_localize_cli_test vloc)
endif()

# Regression bounds on real data (TUM fr1_rpy and EuRoC odometry) through the binary.
vloc_add_test(NAME vloc_data_regression_test
  SOURCES data_regression_test.cc
  DEPS vloc::testing nlohmann_json::nlohmann_json)
if(TARGET vloc_data_regression_test)
  target_compile_definitions(vloc_data_regression_test PRIVATE VLOC_BINARY="$<TARGET_FILE:vloc>")
  add_dependencies(vloc_data_regression_test vloc)
endif()

# `vloc odometry` on bad frames, injected faults, early ends and unwritable outputs.
vloc_add_test(NAME vloc_odometry_cli_test
  SOURCES odometry_cli_test.cc
  DEPS vloc::testing nlohmann_json::nlohmann_json)
if(TARGET vloc_odometry_cli_test)
  target_compile_definitions(vloc_odometry_cli_test PRIVATE VLOC_BINARY="$<TARGET_FILE:vloc>")
  add_dependencies(vloc_odometry_cli_test vloc)
endif()
