#pragma once

// Reading one image file with errors that name the file and the problem.
//
// OpenCV's decoders accept a truncated JPEG (the missing part comes out grey, with only a libjpeg
// warning on stderr) and let libpng print its own line before failing. ReadImageFile checks the
// container first, so that a damaged file is rejected with one message and never decodes into a
// partial image:
//   - PNG: the chunk sequence must be complete (IHDR first, IEND last) and every chunk's CRC must
//     match; a file that stops early is "truncated", a CRC mismatch is "corrupt".
//   - JPEG: the file must end with the end-of-image marker (FF D9), allowing trailing padding.
//   - BMP and the Netpbm family (PGM/PPM, PAM, PFM) go to OpenCV with only their size checked.
// Before any decoding, the size the header claims must be within kMaxImageSide and
// kMaxImagePixels (a corrupt header of a few bytes can claim 10^9 pixels, which the decoder would
// allocate). Other formats (TIFF, WebP, ...) are rejected: their headers are not checked.

#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

#include "vloc/util/status.h"

namespace vloc {

// The largest image vloc reads (an 8K frame, 7680x4320, fits); the EuRoC and 4Seasons readers
// hold the image size of their calibration files to it too.
inline constexpr int64_t kMaxImageSide = 16384;
inline constexpr int64_t kMaxImagePixels = int64_t{1} << 25;

// InvalidArgument "what: image size WxH ..." unless 1 <= width, height <= kMaxImageSide and
// width * height <= kMaxImagePixels.
Status CheckImageSize(int64_t width, int64_t height, const std::string& what);

// Decodes `path` with cv::imdecode `imread_flags` (cv::IMREAD_*). NotFound when the file is
// missing, DataLoss when it is empty, truncated, corrupt, of another format, beyond the size
// limits or does not decode.
Result<cv::Mat> ReadImageFile(const std::string& path, int imread_flags);

// The same checks on bytes already in memory; `name` is used in the messages.
Result<cv::Mat> DecodeImageBytes(const std::string& bytes, int imread_flags, const std::string& name);

}  // namespace vloc
