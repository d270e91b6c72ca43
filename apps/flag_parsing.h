#pragma once

// Parsing of flag values shared by several commands.

#include <string>
#include <vector>

#include "vloc/util/status.h"

namespace vloc::apps {

struct ImageSize {
  int width = 0;
  int height = 0;
};

// "640x480" -> {640, 480}. InvalidArgument naming --size and the accepted range unless both sides
// are integers in [min_px, max_px].
Result<ImageSize> ParseImageSize(const std::string& text, int min_px, int max_px);

// "a,b,c" -> {a, b, c}: exactly `count` comma-separated numbers. InvalidArgument starting with
// `context` (the flag and its value, for the message): "'x' is not a number", or "expected FORM,
// got TEXT" for another count.
Result<std::vector<double>> ParseNumberList(const std::string& text, size_t count,
                                            const std::string& context, const std::string& form);

// The help of a --model-dir flag: the order of the lookup and the folder this build falls back to.
std::string ModelDirHelp();

}  // namespace vloc::apps
