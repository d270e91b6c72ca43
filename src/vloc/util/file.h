#pragma once

// Small file helpers that report failures as a Status naming the file.

#include <string>
#include <vector>

#include "vloc/util/status.h"

namespace vloc {

// Whole file as bytes. NotFound when it cannot be opened.
Result<std::string> ReadFile(const std::string& path);

// One line of a text file with its 1-based number, for error messages ("file:line: ...").
struct TextLine {
  int number = 0;
  std::string text;
};

// Lines of a text file with trailing '\r' and surrounding blanks removed. Empty lines and lines
// whose first non-blank character is in `comment_chars` are skipped.
Result<std::vector<TextLine>> ReadTextLines(const std::string& path,
                                            const std::string& comment_chars = "#");

// Splits on any of `delimiters`, dropping empty fields.
std::vector<std::string> SplitFields(const std::string& text, const std::string& delimiters = " \t,");

// Strict number parsing: the whole field must be a number. nullopt-style failure via bool.
bool ParseDouble(const std::string& field, double* value);
bool ParseInt64(const std::string& field, long long* value);

// Writes `contents` to `path` through a temporary file renamed at the end, so a crash mid-write
// never leaves a half-written file.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

// Whether `path` can be written, checked before long work starts: its folder exists and is
// writable, and the path is not a folder. InvalidArgument naming the path and the problem.
Status CheckWritable(const std::string& path);

bool FileExists(const std::string& path);
bool IsDirectory(const std::string& path);
// `relative` joined to `dir` unless it is absolute.
std::string JoinPath(const std::string& dir, const std::string& relative);

}  // namespace vloc
