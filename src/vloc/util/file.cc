#include "vloc/util/file.h"

#include <fcntl.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <thread>
#include <utility>

namespace vloc {

Result<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (IsDirectory(path)) return InvalidArgument(path + ": is a directory, expected a file");
    return NotFound(path + ": cannot open (" + std::strerror(errno) + ")");
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return DataLoss(path + ": read error");
  return buffer.str();
}

namespace {
std::string Trim(const std::string& s) {
  const char* blanks = " \t\r\n";
  const size_t begin = s.find_first_not_of(blanks);
  if (begin == std::string::npos) return {};
  const size_t end = s.find_last_not_of(blanks);
  return s.substr(begin, end - begin + 1);
}
}  // namespace

Result<std::vector<TextLine>> ReadTextLines(const std::string& path,
                                            const std::string& comment_chars) {
  VLOC_ASSIGN_OR_RETURN(const std::string contents, ReadFile(path));
  if (contents.find('\0') != std::string::npos) {
    return ParseError(path + ": binary data in a text file");
  }
  std::vector<TextLine> lines;
  std::istringstream in(contents);
  std::string raw;
  int number = 0;
  while (std::getline(in, raw)) {
    ++number;
    std::string text = Trim(raw);
    if (text.empty()) continue;
    if (!comment_chars.empty() && comment_chars.find(text[0]) != std::string::npos) continue;
    lines.push_back({number, std::move(text)});
  }
  return lines;
}

std::vector<std::string> SplitFields(const std::string& text, const std::string& delimiters) {
  std::vector<std::string> fields;
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t start = text.find_first_not_of(delimiters, pos);
    if (start == std::string::npos) break;
    size_t end = text.find_first_of(delimiters, start);
    if (end == std::string::npos) end = text.size();
    fields.push_back(text.substr(start, end - start));
    pos = end;
  }
  return fields;
}

bool ParseDouble(const std::string& field, double* value) {
  if (field.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double parsed = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size() || errno == ERANGE) return false;
  *value = parsed;
  return true;
}

bool ParseInt64(const std::string& field, long long* value) {
  if (field.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long parsed = std::strtoll(field.c_str(), &end, 10);
  if (end != field.c_str() + field.size() || errno == ERANGE) return false;
  *value = parsed;
  return true;
}

namespace {

// Creates "<folder>/.<name>.XXXXXX.tmp" for `target` with O_EXCL, so no two writers (threads or
// processes) ever share a temporary; XXXXXX is drawn again when the name is taken. Mode 0666 less
// the umask, as a plain open gives. Returns the descriptor, or -1 with errno set.
int CreateTemporary(const std::filesystem::path& target, std::string* temporary) {
  static constexpr char kAlphabet[] =
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  // Uniqueness comes from O_EXCL; the seed only makes a clash, and so a retry, unlikely.
  std::seed_seq seed{
      static_cast<unsigned>(getpid()),
      static_cast<unsigned>(std::hash<std::thread::id>()(std::this_thread::get_id())),
      static_cast<unsigned>(std::chrono::steady_clock::now().time_since_epoch().count())};
  std::mt19937 random(seed);
  std::uniform_int_distribution<size_t> pick(0, sizeof(kAlphabet) - 2);
  const std::string prefix = "." + target.filename().string() + ".";
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string name = prefix;
    for (int i = 0; i < 6; ++i) name += kAlphabet[pick(random)];
    *temporary = (target.parent_path() / (name + ".tmp")).string();
    const int fd = open(temporary->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0 || errno != EEXIST) return fd;
  }
  errno = EEXIST;
  return -1;
}

// Writes all of `contents` to `fd`. Empty on success, else why it failed.
std::string WriteAll(int fd, const std::string& contents) {
  const char* data = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    const ssize_t written = write(fd, data, left);
    if (written < 0 && errno != EINTR) {
      return std::string("write failed (") + std::strerror(errno) + ")";
    }
    if (written > 0) {
      data += written;
      left -= static_cast<size_t>(written);
    }
  }
  return "";
}

// Flushes `fd` to the device and closes it (on every path). Empty on success, else the step
// that failed and why.
std::string SyncClose(int fd) {
  std::string failure;
  // EINVAL: a file system that cannot sync this file; there is nothing more to wait for.
  if (fsync(fd) != 0 && errno != EINVAL) {
    failure = std::string("cannot flush to disk (") + std::strerror(errno) + ")";
  }
  if (close(fd) != 0 && failure.empty()) {
    failure = std::string("write failed on close (") + std::strerror(errno) + ")";
  }
  return failure;
}

// Makes a rename inside `folder` durable. Best effort: some file systems refuse to sync a folder,
// and the file itself is complete either way.
void SyncFolder(const std::filesystem::path& folder) {
  const std::string name = folder.empty() ? "." : folder.string();
  const int fd = open(name.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)fsync(fd);
  close(fd);
}

}  // namespace

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  VLOC_ASSIGN_OR_RETURN(StreamedFile file, StreamedFile::Open(path));
  VLOC_RETURN_IF_ERROR(file.Append(contents));
  return file.Commit();
}

Result<StreamedFile> StreamedFile::Open(const std::string& path) {
  std::string temporary;
  const int fd = CreateTemporary(std::filesystem::path(path), &temporary);
  if (fd < 0) return NotFound(path + ": cannot write (" + std::strerror(errno) + ")");
  return StreamedFile(path, std::move(temporary), fd);
}

StreamedFile::StreamedFile(std::string path, std::string temporary, int fd)
    : path_(std::move(path)), temporary_(std::move(temporary)), fd_(fd) {}

StreamedFile::StreamedFile(StreamedFile&& other) noexcept
    : path_(std::move(other.path_)),
      temporary_(std::move(other.temporary_)),
      fd_(std::exchange(other.fd_, -1)),
      buffer_(std::move(other.buffer_)),
      error_(std::move(other.error_)) {}

StreamedFile& StreamedFile::operator=(StreamedFile&& other) noexcept {
  if (this != &other) {
    Discard();
    path_ = std::move(other.path_);
    temporary_ = std::move(other.temporary_);
    fd_ = std::exchange(other.fd_, -1);
    buffer_ = std::move(other.buffer_);
    error_ = std::move(other.error_);
  }
  return *this;
}

StreamedFile::~StreamedFile() { Discard(); }

void StreamedFile::Discard() {
  if (fd_ < 0) return;
  close(fd_);
  unlink(temporary_.c_str());
  fd_ = -1;
}

Status StreamedFile::Append(const std::string& text) {
  if (!error_.ok()) return error_;
  if (fd_ < 0) return Internal(path_ + ": written after it was committed");
  constexpr size_t kFlushBytes = 1 << 16;
  if (buffer_.size() + text.size() < kFlushBytes) {
    buffer_ += text;
    return Status::Ok();
  }
  // A large text (a whole file from WriteFileAtomically) goes out as it is, not copied first.
  VLOC_RETURN_IF_ERROR(Flush());
  return Write(text);
}

Status StreamedFile::Flush() {
  const Status written = Write(buffer_);
  buffer_.clear();
  return written;
}

Status StreamedFile::Write(const std::string& text) {
  const std::string failure = WriteAll(fd_, text);
  if (!failure.empty()) error_ = DataLoss(path_ + ": " + failure);
  return error_;
}

Status StreamedFile::Commit() {
  if (fd_ < 0) return Internal(path_ + ": committed twice");
  if (error_.ok()) error_ = Flush();
  if (!error_.ok()) {
    Discard();
    return error_;
  }
  const std::string failure = SyncClose(std::exchange(fd_, -1));
  if (!failure.empty()) {
    unlink(temporary_.c_str());
    return DataLoss(path_ + ": " + failure);
  }
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    unlink(temporary_.c_str());
    return Internal(path_ + ": cannot replace it with the written file (" + std::strerror(error) +
                    ")");
  }
  SyncFolder(std::filesystem::path(path_).parent_path());
  return Status::Ok();
}

bool FileExists(const std::string& path) {
  std::error_code error;
  return std::filesystem::is_regular_file(path, error);
}

Status CheckWritable(const std::string& path) {
  if (IsDirectory(path)) return InvalidArgument(path + ": is a folder, expected a file to write");
  std::filesystem::path folder = std::filesystem::path(path).parent_path();
  if (folder.empty()) folder = ".";
  if (!IsDirectory(folder.string())) {
    std::error_code error;
    const bool exists = std::filesystem::exists(folder, error);
    return InvalidArgument(path + ": cannot be written, " + folder.string() +
                           (exists ? " is a file, not a folder" : ": the folder does not exist"));
  }
  if (access(folder.c_str(), W_OK) != 0) {
    return InvalidArgument(path + ": cannot be written, folder " + folder.string() +
                           " is not writable");
  }
  return Status::Ok();
}

bool IsDirectory(const std::string& path) {
  std::error_code error;
  return std::filesystem::is_directory(path, error);
}

std::string JoinPath(const std::string& dir, const std::string& relative) {
  if (relative.empty() || relative[0] == '/' || dir.empty()) return relative;
  return (std::filesystem::path(dir) / relative).lexically_normal().string();
}

}  // namespace vloc
