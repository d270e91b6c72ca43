#include "vloc/dataset/internal/image_header.h"

#include <cctype>
#include <string>
#include <utility>

namespace vloc::internal {
namespace {

uint32_t BigEndian(const std::string& bytes, size_t at, size_t count) {
  uint32_t value = 0;
  for (size_t i = 0; i < count; ++i)
    value = (value << 8) | static_cast<unsigned char>(bytes[at + i]);
  return value;
}

uint32_t LittleEndian(const std::string& bytes, size_t at, size_t count) {
  uint32_t value = 0;
  for (size_t i = count; i-- > 0;) value = (value << 8) | static_cast<unsigned char>(bytes[at + i]);
  return value;
}

bool Starts(const std::string& bytes, const char* prefix) { return bytes.rfind(prefix, 0) == 0; }

// IHDR is the first chunk: length (4), "IHDR", width (4), height (4), all big-endian.
Result<ImageHeaderSize> PngSize(const std::string& bytes, const std::string& name) {
  if (bytes.size() < 24 || bytes.compare(12, 4, "IHDR") != 0) {
    return DataLoss(name + ": corrupt PNG (no IHDR header)");
  }
  return ImageHeaderSize{BigEndian(bytes, 16, 4), BigEndian(bytes, 20, 4)};
}

// Markers after SOI (FF D8): each FF xx with a 2-byte length, except the stand-alone ones, up to
// the first frame header SOFn (C0-CF but C4 DHT, C8 JPG, CC DAC): precision, height, width.
Result<ImageHeaderSize> JpegSize(const std::string& bytes, const std::string& name) {
  size_t at = 2;
  while (at + 4 <= bytes.size()) {
    if (static_cast<unsigned char>(bytes[at]) != 0xFF) break;
    const unsigned marker = static_cast<unsigned char>(bytes[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {
      at += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA) break;  // end of image or scan before any frame header
    const size_t length = BigEndian(bytes, at + 2, 2);
    if (length < 2) break;
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      if (length < 7 || at + 9 > bytes.size()) break;
      return ImageHeaderSize{BigEndian(bytes, at + 7, 2), BigEndian(bytes, at + 5, 2)};
    }
    at += 2 + length;
  }
  return DataLoss(name + ": corrupt JPEG (no frame header with the image size)");
}

// BITMAPCOREHEADER (12 bytes: 16-bit sizes) or a later info header (32-bit signed sizes; a
// negative height is a top-down image).
Result<ImageHeaderSize> BmpSize(const std::string& bytes, const std::string& name) {
  if (bytes.size() < 26) return DataLoss(name + ": corrupt BMP (header cut short)");
  const uint32_t header = LittleEndian(bytes, 14, 4);
  if (header == 12) return ImageHeaderSize{LittleEndian(bytes, 18, 2), LittleEndian(bytes, 20, 2)};
  const auto width = static_cast<int32_t>(LittleEndian(bytes, 18, 4));
  const auto height = static_cast<int32_t>(LittleEndian(bytes, 22, 4));
  return ImageHeaderSize{width, height < 0 ? -static_cast<int64_t>(height) : height};
}

// The next decimal number after blanks and '#' comments, or -1.
int64_t NextNetpbmNumber(const std::string& bytes, size_t* at) {
  while (*at < bytes.size()) {
    const char c = bytes[*at];
    if (c == '#') {
      while (*at < bytes.size() && bytes[*at] != '\n') ++*at;
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      ++*at;
    } else {
      break;
    }
  }
  int64_t value = 0;
  size_t digits = 0;
  while (*at < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[*at])) &&
         digits < 12) {
    value = 10 * value + (bytes[*at] - '0');
    ++*at;
    ++digits;
  }
  return digits == 0 ? -1 : value;
}

// P1-P6 and PFM: magic, width, height. PAM (P7): "WIDTH w" and "HEIGHT h" lines before ENDHDR.
Result<ImageHeaderSize> NetpbmSize(const std::string& bytes, const std::string& name) {
  size_t at = 2;
  if (bytes[1] == '7') {
    ImageHeaderSize size{-1, -1};
    const size_t end = bytes.find("ENDHDR");
    for (const auto& [key, value] : {std::pair{"WIDTH", &size.width}, {"HEIGHT", &size.height}}) {
      size_t pos = bytes.find(key);
      if (pos == std::string::npos || pos > end) continue;
      pos += std::char_traits<char>::length(key);
      *value = NextNetpbmNumber(bytes, &pos);
    }
    if (end == std::string::npos || size.width < 0 || size.height < 0) {
      return DataLoss(name + ": corrupt PAM (no WIDTH and HEIGHT before ENDHDR)");
    }
    return size;
  }
  const int64_t width = NextNetpbmNumber(bytes, &at);
  const int64_t height = NextNetpbmNumber(bytes, &at);
  if (width < 0 || height < 0) return DataLoss(name + ": corrupt PNM (no width and height)");
  return ImageHeaderSize{width, height};
}

}  // namespace

Result<ImageHeaderSize> ReadImageHeaderSize(const std::string& bytes, const std::string& name) {
  if (Starts(bytes, "\x89PNG\r\n\x1a\n")) return PngSize(bytes, name);
  if (Starts(bytes, "\xFF\xD8")) return JpegSize(bytes, name);
  if (Starts(bytes, "BM")) return BmpSize(bytes, name);
  if (bytes.size() >= 2 && bytes[0] == 'P' &&
      ((bytes[1] >= '1' && bytes[1] <= '7') || bytes[1] == 'f' || bytes[1] == 'F')) {
    return NetpbmSize(bytes, name);
  }
  return DataLoss(name + ": cannot decode the image (not a PNG, JPEG, BMP or Netpbm file)");
}

}  // namespace vloc::internal
