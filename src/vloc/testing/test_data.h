#pragma once

// Test access to ../shared/data and ../shared/models (see util/resources.h for how they are
// found). Tests that need them skip with a visible message when they are absent.

#include <gtest/gtest.h>

#include <string>

namespace vloc::testing {

// Absolute path of `relative` inside the data folder, or empty when the folder or entry is absent.
std::string DataPath(const std::string& relative);
// The same inside the model folder.
std::string ModelPath(const std::string& relative);

// A fresh empty folder under the system's temporary folder, removed at exit of the test process.
std::string MakeTempDir(const std::string& name);

// Writes `contents` to `dir/name` and returns the path.
std::string WriteTextFile(const std::string& dir, const std::string& name,
                          const std::string& contents);

}  // namespace vloc::testing

// Declares `var` as the path of a shared data entry, or skips the test with a clear message.
#define VLOC_DATA_OR_SKIP(var, relative)                                                   \
  const std::string var = ::vloc::testing::DataPath(relative);                            \
  if (var.empty())                                                                         \
  GTEST_SKIP() << "shared data '" << (relative)                                            \
               << "' not found: set VLOC_DATA_DIR to the folder of ../shared/data"

#define VLOC_MODEL_OR_SKIP(var, relative)                                                  \
  const std::string var = ::vloc::testing::ModelPath(relative);                           \
  if (var.empty())                                                                         \
  GTEST_SKIP() << "model '" << (relative)                                                  \
               << "' not found: set VLOC_MODEL_DIR to the folder of ../shared/models"
