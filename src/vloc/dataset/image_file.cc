#include "vloc/dataset/image_file.h"

#include <zlib.h>

#include <cstdint>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "vloc/dataset/internal/image_header.h"
#include "vloc/util/file.h"

namespace vloc {
namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

bool StartsWith(const std::string& bytes, const unsigned char* prefix, size_t size) {
  if (bytes.size() < size) return false;
  for (size_t i = 0; i < size; ++i) {
    if (static_cast<unsigned char>(bytes[i]) != prefix[i]) return false;
  }
  return true;
}

uint32_t ReadBigEndian32(const std::string& bytes, size_t at) {
  uint32_t value = 0;
  for (size_t i = 0; i < 4; ++i) value = (value << 8) | static_cast<unsigned char>(bytes[at + i]);
  return value;
}

// Walks the PNG chunks: length (4), type (4), data (length), CRC over type and data (4).
Status CheckPngChunks(const std::string& bytes, const std::string& name) {
  size_t at = sizeof(kPngSignature);
  bool first = true;
  while (true) {
    if (at + 12 > bytes.size()) {
      return DataLoss(name + ": truncated PNG (file ends at byte " + std::to_string(bytes.size()) +
                      " before the IEND chunk)");
    }
    const uint32_t length = ReadBigEndian32(bytes, at);
    const std::string type = bytes.substr(at + 4, 4);
    if (first && type != "IHDR") return DataLoss(name + ": corrupt PNG (first chunk is not IHDR)");
    first = false;
    if (length > bytes.size() - at - 12) {
      return DataLoss(name + ": truncated PNG (chunk " + type + " at byte " + std::to_string(at) +
                      " runs past the end of the file)");
    }
    const auto* data = reinterpret_cast<const Bytef*>(bytes.data() + at + 4);
    const uint32_t crc = static_cast<uint32_t>(crc32(crc32(0L, Z_NULL, 0), data, length + 4));
    if (crc != ReadBigEndian32(bytes, at + 8 + length)) {
      return DataLoss(name + ": corrupt PNG (chunk " + type + " at byte " + std::to_string(at) +
                      " fails its CRC)");
    }
    at += 12 + length;
    if (type == "IEND") return Status::Ok();
  }
}

// A JPEG ends with FF D9; some writers pad after it, so the last few bytes are searched.
Status CheckJpegEnd(const std::string& bytes, const std::string& name) {
  constexpr size_t kMaxPadding = 64;
  const size_t stop = bytes.size() > kMaxPadding + 2 ? bytes.size() - kMaxPadding - 2 : 0;
  for (size_t i = bytes.size() - 1; i > stop; --i) {
    if (static_cast<unsigned char>(bytes[i - 1]) == 0xFF &&
        static_cast<unsigned char>(bytes[i]) == 0xD9) {
      return Status::Ok();
    }
  }
  return DataLoss(name + ": truncated JPEG (no end-of-image marker)");
}

}  // namespace

Status CheckImageSize(int64_t width, int64_t height, const std::string& what) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide ||
      width * height > kMaxImagePixels) {
    return InvalidArgument(what + ": image size " + std::to_string(width) + "x" +
                           std::to_string(height) + " is empty or beyond vloc's limit (" +
                           std::to_string(kMaxImageSide) + " a side, " +
                           std::to_string(kMaxImagePixels) + " pixels)");
  }
  return Status::Ok();
}

Result<cv::Mat> DecodeImageBytes(const std::string& bytes, int imread_flags, const std::string& name) {
  if (bytes.empty()) return DataLoss(name + ": empty file, not an image");
  constexpr unsigned char kJpegStart[2] = {0xFF, 0xD8};
  if (StartsWith(bytes, kPngSignature, sizeof(kPngSignature))) {
    VLOC_RETURN_IF_ERROR(CheckPngChunks(bytes, name));
  } else if (StartsWith(bytes, kJpegStart, sizeof(kJpegStart))) {
    VLOC_RETURN_IF_ERROR(CheckJpegEnd(bytes, name));
  }
  VLOC_ASSIGN_OR_RETURN(const internal::ImageHeaderSize size,
                        internal::ReadImageHeaderSize(bytes, name));
  const Status size_ok = CheckImageSize(size.width, size.height, name);
  if (!size_ok.ok()) return DataLoss(size_ok.message());
  cv::Mat image;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                         const_cast<char*>(bytes.data()));
    image = cv::imdecode(buffer, imread_flags);
  } catch (const cv::Exception& error) {
    return DataLoss(name + ": cannot decode the image (" + error.err + ")");
  }
  if (image.empty()) return DataLoss(name + ": cannot decode the image (unknown or damaged format)");
  return image;
}

Result<cv::Mat> ReadImageFile(const std::string& path, int imread_flags) {
  if (!FileExists(path)) return NotFound(path + ": image not found");
  VLOC_ASSIGN_OR_RETURN(const std::string bytes, ReadFile(path));
  return DecodeImageBytes(bytes, imread_flags, path);
}

}  // namespace vloc
