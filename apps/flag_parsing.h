#pragma once

// Parsing of flag values shared by several commands.

#include <string>

#include "vloc/util/status.h"

namespace vloc::apps {

struct ImageSize {
  int width = 0;
  int height = 0;
};

// "640x480" -> {640, 480}. InvalidArgument naming --size and the accepted range unless both sides
// are integers in [min_px, max_px].
Result<ImageSize> ParseImageSize(const std::string& text, int min_px, int max_px);

}  // namespace vloc::apps
