#pragma once

// Parsing helpers shared by the dataset readers (module-private). Each returns false on bad
// input so the caller can build its own "file:line: problem" message.

#include <cstdint>
#include <string>
#include <vector>

#include "vloc/util/file.h"
#include "vloc/util/status.h"

namespace vloc::internal {

// An integer nanosecond timestamp such as "1403715273262142976", optionally followed by a
// fraction ("1403715274312143104.0000000000"), which is rounded to the nearest nanosecond.
// Negative values and values that overflow int64 are rejected.
bool ParseTimestampNs(const std::string& field, int64_t* timestamp_ns);

// Seconds from nanoseconds, splitting whole seconds first so the only rounding is the final one.
double NanosecondsToSeconds(int64_t timestamp_ns);

// A finite double (ParseDouble also accepts "nan" and "inf"; readers must not).
bool ParseFiniteDouble(const std::string& field, double* value);

// Parses fields[begin, begin + count) as finite doubles into `values`; on failure sets
// `bad_field` to the offending field.
bool ParseFiniteDoubles(const std::vector<std::string>& fields, size_t begin, size_t count,
                        std::vector<double>* values, std::string* bad_field);

// "path:line: message" as a kParseError.
Status LineError(const std::string& path, int line, const std::string& message);

}  // namespace vloc::internal
