#include "flag_parsing.h"

#include "vloc/util/file.h"
#include "vloc/util/resources.h"

namespace vloc::apps {

Result<ImageSize> ParseImageSize(const std::string& text, int min_px, int max_px) {
  const size_t x = text.find('x');
  long long w = 0;
  long long h = 0;
  if (x == std::string::npos || !ParseInt64(text.substr(0, x), &w) ||
      !ParseInt64(text.substr(x + 1), &h) || w < min_px || h < min_px || w > max_px || h > max_px) {
    return InvalidArgument("--size must be WxH with " + std::to_string(min_px) +
                           " <= W, H <= " + std::to_string(max_px) + ", got '" + text + "'");
  }
  return ImageSize{static_cast<int>(w), static_cast<int>(h)};
}

Result<std::vector<double>> ParseNumberList(const std::string& text, size_t count,
                                            const std::string& context, const std::string& form) {
  std::vector<double> values;
  for (const std::string& field : SplitFields(text, ",")) {
    double value = 0;
    if (!ParseDouble(field, &value)) return InvalidArgument(context + ": '" + field + "' is not a number");
    values.push_back(value);
  }
  if (values.size() != count) return InvalidArgument(context + ": expected " + form + ", got " + text);
  return values;
}

std::string ModelDirHelp() {
  const std::string built_in = BuiltInModelDir();
  return "Model folder (default: $VLOC_MODEL_DIR, else " +
         (built_in.empty() ? std::string("none: this build found no ../shared/models")
                           : "the build's " + built_in) +
         ")";
}

}  // namespace vloc::apps
