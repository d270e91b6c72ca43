#include "vloc/util/file.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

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

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) return NotFound(path + ": cannot write (" + std::strerror(errno) + ")");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      return DataLoss(path + ": write failed (" + std::strerror(errno) + ")");
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::remove(temporary.c_str());
    return Internal(path + ": cannot rename temporary file (" + error.message() + ")");
  }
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
    return InvalidArgument(path + ": cannot be written, folder " + folder.string() + " is not writable");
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
