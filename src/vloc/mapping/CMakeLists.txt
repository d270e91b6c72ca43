# Map building: keyframes, depth, association, triangulation and refinement into a PriorMap;
# COLMAP sparse-model reading for import; the COLMAP triangulation back-end.
find_package(SQLite3 REQUIRED)  # the COLMAP database (colmap_database.h)

vloc_add_library(mapping
  SOURCES builtin_triangulator.cc colmap_database.cc colmap_model.cc colmap_runner.cc
          colmap_triangulator.cc keyframe_depth.cc keyframe_pairs.cc map_build_config.cc
          map_builder.cc patch_stereo.cc sequence_mapper.cc subpixel_refine.cc
  PUBLIC_DEPS vloc::map vloc::dataset vloc::features vloc::camera vloc::geometry vloc::util opencv_core Eigen3::Eigen
  PRIVATE_DEPS vloc::matching vloc::optim opencv_imgproc SQLite::SQLite3)

vloc_add_test(NAME vloc_mapping_test
  SOURCES mapping_test.cc colmap_model_test.cc colmap_triangulator_test.cc map_build_config_test.cc
          patch_stereo_test.cc subpixel_refine_test.cc
  DEPS vloc::mapping vloc::map vloc::testing opencv_imgproc SQLite::SQLite3)

# Accuracy of a map built on the synthetic world against its exact geometry (a measurement tool).
add_executable(vloc_mapping_synth_accuracy synth_map_accuracy.cc)
target_link_libraries(vloc_mapping_synth_accuracy PRIVATE vloc::map vloc::synth)
vloc_set_warnings(vloc_mapping_synth_accuracy)

# Where map building on the synthetic world loses keypoints and what predicts its errors (a
# measurement tool: funnel, error by per-point attribute, for several configs).
add_executable(vloc_mapping_diagnose map_diagnose.cc)
target_link_libraries(vloc_mapping_diagnose PRIVATE vloc::mapping vloc::map vloc::synth vloc::features
                      vloc::dataset vloc::optim vloc::util)
vloc_set_warnings(vloc_mapping_diagnose)

# libFuzzer targets for the COLMAP text and binary model readers and the tool writing their seeds
# (scripts/fuzz.sh). They link colmap_model.cc alone rather than vloc::mapping: it needs only
# camera, geometry and util, so the instrumented fuzz build stays without Ceres and the rest of
# mapping.
if(VLOC_FUZZERS_SUPPORTED)
  vloc_add_library(colmap_model_fuzz
    SOURCES colmap_model.cc
    PUBLIC_DEPS vloc::camera vloc::geometry vloc::util)
  vloc_add_fuzzer(NAME vloc_colmap_text_fuzzer SOURCES colmap_model_fuzzer.cc
    DEPS vloc::colmap_model_fuzz vloc::dataset_fuzz)
  vloc_add_fuzzer(NAME vloc_colmap_binary_fuzzer SOURCES colmap_model_fuzzer.cc
    DEPS vloc::colmap_model_fuzz vloc::dataset_fuzz)
  target_compile_definitions(vloc_colmap_binary_fuzzer PRIVATE VLOC_FUZZ_COLMAP_BINARY)
  add_executable(vloc_colmap_fuzz_seed colmap_fuzz_seed.cc)
  target_link_libraries(vloc_colmap_fuzz_seed PRIVATE vloc::colmap_model_fuzz vloc::dataset_fuzz)
  vloc_set_warnings(vloc_colmap_fuzz_seed)
endif()
