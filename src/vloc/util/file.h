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
std::vector<std::string> SplitFields(const std::string& text,
                                     const std::string& delimiters = " \t,");

// Strict number parsing: the whole field must be a number. nullopt-style failure via bool.
bool ParseDouble(const std::string& field, double* value);
bool ParseInt64(const std::string& field, long long* value);

// Writes `contents` to `path` so that readers of `path` see the old file or the complete new one,
// never a part: the bytes go to a hidden temporary of a unique name in the same folder
// (".<name>.XXXXXX.tmp", so concurrent writers of one path never share it), which is fsynced,
// renamed over `path` and followed by an fsync of the folder (best effort). A crash, SIGKILL or
// power cut at any point leaves the old file or the new one; only then may the hidden temporary
// remain, and nothing reads it. Every failure removes the temporary and returns one line naming
// `path`. A new file gets the permissions 0666 less the umask, as a plain open would give it.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

// Whether `path` can be written, checked before long work starts: its folder exists and is
// writable, and the path is not a folder. InvalidArgument naming the path and the problem.
Status CheckWritable(const std::string& path);

bool FileExists(const std::string& path);
bool IsDirectory(const std::string& path);
// `relative` joined to `dir` unless it is absolute.
std::string JoinPath(const std::string& dir, const std::string& relative);

}  // namespace vloc
