# Shared test support: data lookup, temporary folders and the GoogleTest main.
if(VLOC_BUILD_TESTS)
  vloc_add_library(testing
    SOURCES test_data.cc
    PUBLIC_DEPS vloc::util GTest::gtest)
  add_library(vloc_testing_main STATIC testing_main.cc)
  add_library(vloc::testing_main ALIAS vloc_testing_main)
  target_link_libraries(vloc_testing_main PUBLIC vloc::testing GTest::gtest)
endif()
