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

// A file written as a long run goes and published whole at its end, as WriteFileAtomically
// does: Append() buffers the text and writes it to the hidden temporary, Commit() fsyncs and
// renames it over `path`. Until then `path` is untouched; a file destroyed (or moved from)
// without Commit removes its temporary. For outputs that would otherwise grow in memory.
class StreamedFile {
 public:
  static Result<StreamedFile> Open(const std::string& path);
  StreamedFile(StreamedFile&& other) noexcept;
  StreamedFile& operator=(StreamedFile&& other) noexcept;
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;
  ~StreamedFile();

  // The first write error is kept and returned by every later Append and by Commit.
  Status Append(const std::string& text);
  Status Commit();
  const std::string& path() const { return path_; }

 private:
  StreamedFile(std::string path, std::string temporary, int fd);
  Status Flush();                         // the buffer
  Status Write(const std::string& text);  // past the buffer
  void Discard();

  std::string path_;
  std::string temporary_;
  int fd_ = -1;
  std::string buffer_;
  Status error_;
};

// Whether `path` can be written, checked before long work starts: its folder exists and is
// writable, and the path is not a folder. InvalidArgument naming the path and the problem.
Status CheckWritable(const std::string& path);

bool FileExists(const std::string& path);
bool IsDirectory(const std::string& path);
// `relative` joined to `dir` unless it is absolute.
std::string JoinPath(const std::string& dir, const std::string& relative);

}  // namespace vloc
