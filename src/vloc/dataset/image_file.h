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
//   - Other formats OpenCV reads (PPM/PGM, TIFF, BMP, ...) go to OpenCV unchecked.

#include <string>

#include <opencv2/core/mat.hpp>

#include "vloc/util/status.h"

namespace vloc {

// Decodes `path` with cv::imdecode `imread_flags` (cv::IMREAD_*). NotFound when the file is
// missing, DataLoss when it is empty, truncated, corrupt or does not decode.
Result<cv::Mat> ReadImageFile(const std::string& path, int imread_flags);

// The same checks on bytes already in memory; `name` is used in the messages.
Result<cv::Mat> DecodeImageBytes(const std::string& bytes, int imread_flags, const std::string& name);

}  // namespace vloc
