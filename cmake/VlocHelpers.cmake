# Build helpers shared by every module.

# Warnings and sanitizers for one target.
function(vloc_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(VLOC_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(VLOC_MARCH_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()

# Sanitizers (scripts/sanitize.sh builds and tests with each): UB is an error, not a warning, so
# that a test hitting it fails. VLOC_UBSAN_SKIP lists UBSan checks left out (comma-separated,
# as -fno-sanitize takes them); scripts/sanitize.sh sets it (see there).
if(VLOC_ENABLE_ASAN AND NOT VLOC_SANITIZE)
  set(VLOC_SANITIZE address)
endif()
if(VLOC_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  if(VLOC_UBSAN_SKIP)
    add_compile_options(-fno-sanitize=${VLOC_UBSAN_SKIP})
  endif()
  add_link_options(-fsanitize=address,undefined)
elseif(VLOC_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(VLOC_SANITIZE)
  message(FATAL_ERROR "VLOC_SANITIZE must be address, thread or empty, not '${VLOC_SANITIZE}'")
endif()

# vloc_add_library(NAME module SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Declares the target vloc_<module> with the alias vloc::<module>. Includes use full paths from src/.
function(vloc_add_library module)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target vloc_${module})
  add_library(${target} STATIC ${ARG_SOURCES})
  add_library(vloc::${module} ALIAS ${target})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  vloc_set_warnings(${target})
endfunction()

# vloc_add_test(NAME name SOURCES ... DEPS ...)
# One GoogleTest executable per module; tests are discovered at build time so ctest lists each case.
function(vloc_add_test)
  if(NOT VLOC_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} vloc::testing_main GTest::gmock)
  vloc_set_warnings(${ARG_NAME})
  gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "VLOC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# vloc_add_benchmark(NAME name SOURCES ... DEPS ...)
function(vloc_add_benchmark)
  if(NOT VLOC_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark_main)
  vloc_set_warnings(${ARG_NAME})
endfunction()
