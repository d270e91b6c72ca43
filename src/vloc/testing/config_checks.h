#pragma once

// A check the tests of every --config format share: a shipped config file is its defaults written
// out, every key (util/config.h's field writer lists them).

#include <gtest/gtest.h>

#include <string>

#include "vloc/util/config.h"

namespace vloc::testing {

// `file` is the shipped config, `read` its options read over `defaults`: every key of the
// defaults is listed in the file, each at its default, and the file lists no other key.
inline void ExpectEveryKeyAtItsDefault(const ConfigFile& file, const ConfigFieldWriter& defaults,
                                       const ConfigFieldWriter& read, const std::string& name) {
  const auto& expected = defaults.entries();
  ASSERT_EQ(read.entries().size(), expected.size()) << name;
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(read.entries()[i].second, expected[i].second) << name << ": " << expected[i].first;
    EXPECT_TRUE(file.Has(expected[i].first)) << name << " does not list " << expected[i].first;
  }
  EXPECT_EQ(file.Keys().size(), expected.size()) << name;
}

}  // namespace vloc::testing
