#include "vloc/dataset/internal/text_parsing.h"

#include <cctype>
#include <cmath>
#include <limits>

namespace vloc::internal {

bool ParseTimestampNs(const std::string& field, int64_t* timestamp_ns) {
  const size_t dot = field.find('.');
  const std::string whole = field.substr(0, dot);
  if (whole.empty()) return false;
  for (const char c : whole) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  long long value = 0;
  if (!ParseInt64(whole, &value)) return false;
  if (dot != std::string::npos) {
    const std::string fraction = field.substr(dot + 1);
    for (const char c : fraction) {
      if (!std::isdigit(static_cast<unsigned char>(c))) return false;
    }
    if (!fraction.empty() && fraction[0] >= '5') {
      if (value == std::numeric_limits<long long>::max()) return false;
      ++value;
    }
  }
  *timestamp_ns = static_cast<int64_t>(value);
  return true;
}

double NanosecondsToSeconds(int64_t timestamp_ns) {
  const int64_t seconds = timestamp_ns / 1000000000;
  const int64_t remainder = timestamp_ns % 1000000000;
  return static_cast<double>(seconds) + static_cast<double>(remainder) * 1e-9;
}

bool ParseFiniteDouble(const std::string& field, double* value) {
  double parsed = 0.0;
  if (!ParseDouble(field, &parsed) || !std::isfinite(parsed)) return false;
  *value = parsed;
  return true;
}

bool ParseFiniteDoubles(const std::vector<std::string>& fields, size_t begin, size_t count,
                        std::vector<double>* values, std::string* bad_field) {
  values->resize(count);
  for (size_t i = 0; i < count; ++i) {
    if (begin + i >= fields.size() || !ParseFiniteDouble(fields[begin + i], &(*values)[i])) {
      *bad_field = begin + i < fields.size() ? fields[begin + i] : std::string();
      return false;
    }
  }
  return true;
}

Status LineError(const std::string& path, int line, const std::string& message) {
  return ParseError(path + ":" + std::to_string(line) + ": " + message);
}

}  // namespace vloc::internal
