# vloc_features: keypoint/descriptor types, ORB extraction, the unified learned
# extractor and its inference backends. ONNX Runtime is linked PRIVATE here and nowhere else; no
# public header names an ONNX Runtime type.

set(vloc_features_sources
  inference_backend.cc
  opencv_backend.cc
  model_adapter.cc
  keypoint_selection.cc
  descriptor_sampling.cc
  learned_extractor.cc
  model_registry.cc
  orb_extractor.cc)
# mock_backend.cc is a test double: it is compiled into the tests, not the library.
set(vloc_features_tests
  mock_backend.cc
  model_adapter_test.cc
  keypoint_selection_test.cc
  descriptor_sampling_test.cc
  learned_extractor_test.cc
  backend_test.cc
  onnx_test_model.cc
  orb_extractor_test.cc)

# ONNX Runtime: an imported target from VLOC_ONNXRUNTIME_ROOT; without it only OpenCV DNN is built.
set(vloc_have_ort 0)
if(VLOC_WITH_ONNXRUNTIME)
  find_path(VLOC_ORT_INCLUDE_DIR onnxruntime_cxx_api.h
    PATHS "${VLOC_ONNXRUNTIME_ROOT}/include/onnxruntime" "${VLOC_ONNXRUNTIME_ROOT}/include"
    NO_DEFAULT_PATH)
  find_library(VLOC_ORT_LIBRARY onnxruntime
    PATHS "${VLOC_ONNXRUNTIME_ROOT}/lib" NO_DEFAULT_PATH)
  if(VLOC_ORT_INCLUDE_DIR AND VLOC_ORT_LIBRARY)
    if(NOT TARGET vloc_onnxruntime)
      add_library(vloc_onnxruntime SHARED IMPORTED GLOBAL)
      set_target_properties(vloc_onnxruntime PROPERTIES
        IMPORTED_LOCATION "${VLOC_ORT_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${VLOC_ORT_INCLUDE_DIR}")
    endif()
    set(vloc_have_ort 1)
    list(APPEND vloc_features_sources ort_backend.cc)
    get_filename_component(vloc_ort_lib_dir "${VLOC_ORT_LIBRARY}" DIRECTORY)
    # Executables linking vloc_features set BUILD_RPATH to this folder (see apps/CMakeLists.txt).
    set(VLOC_ONNXRUNTIME_LIB_DIR "${vloc_ort_lib_dir}" CACHE INTERNAL "Folder of libonnxruntime.so")
    message(STATUS "vloc: ONNX Runtime backend from ${VLOC_ORT_LIBRARY}")
  else()
    set(VLOC_ONNXRUNTIME_LIB_DIR "" CACHE INTERNAL "Folder of libonnxruntime.so")
    message(WARNING "vloc: ONNX Runtime not found under VLOC_ONNXRUNTIME_ROOT="
      "'${VLOC_ONNXRUNTIME_ROOT}' (need include/onnxruntime/onnxruntime_cxx_api.h and "
      "lib/libonnxruntime.so); building with the OpenCV DNN backend only")
  endif()
endif()

vloc_add_library(features
  SOURCES ${vloc_features_sources}
  PUBLIC_DEPS vloc::util opencv_core opencv_features2d
  PRIVATE_DEPS opencv_imgproc opencv_dnn)
target_compile_definitions(vloc_features PRIVATE VLOC_HAVE_ONNXRUNTIME=${vloc_have_ort})
if(vloc_have_ort)
  target_link_libraries(vloc_features PRIVATE vloc_onnxruntime)
endif()

vloc_add_test(NAME vloc_features_test
  SOURCES ${vloc_features_tests}
  DEPS vloc::features vloc::testing opencv_imgcodecs opencv_imgproc opencv_features2d)
if(TARGET vloc_features_test AND vloc_have_ort)
  set_target_properties(vloc_features_test PROPERTIES BUILD_RPATH "${VLOC_ONNXRUNTIME_LIB_DIR}")
endif()

vloc_add_benchmark(NAME vloc_features_benchmark
  SOURCES features_benchmark.cc
  DEPS vloc::features)
if(TARGET vloc_features_benchmark AND vloc_have_ort)
  set_target_properties(vloc_features_benchmark PROPERTIES
    BUILD_RPATH "${VLOC_ONNXRUNTIME_LIB_DIR}")
endif()
