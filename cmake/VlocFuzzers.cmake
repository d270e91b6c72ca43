# libFuzzer targets (scripts/fuzz.sh builds and runs them). Each module declares its fuzzers with
# vloc_add_fuzzer beside the code they fuzz. For coverage of that code, scripts/fuzz.sh configures
# the whole build (a folder of its own) with
# CMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined.
option(VLOC_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
set(VLOC_FUZZERS_SUPPORTED OFF)
if(VLOC_BUILD_FUZZERS)
  if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    set(VLOC_FUZZERS_SUPPORTED ON)
  else()
    message(WARNING "VLOC_BUILD_FUZZERS needs clang; the fuzzers are not built")
  endif()
endif()

# vloc_add_fuzzer(NAME name SOURCES ... DEPS ...)
# Undefined behaviour aborts (as a crash), so that the fuzzer stops at it and keeps the input.
function(vloc_add_fuzzer)
  if(NOT VLOC_FUZZERS_SUPPORTED)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS})
  target_compile_options(${ARG_NAME} PRIVATE -fsanitize=fuzzer,address,undefined
                         -fno-sanitize-recover=undefined)
  target_link_options(${ARG_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
  vloc_set_warnings(${ARG_NAME})
endfunction()
