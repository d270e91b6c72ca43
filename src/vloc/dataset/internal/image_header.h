#pragma once

// The image size an encoded file's header claims, read before decoding (module-private), so that
// a few corrupt bytes cannot make a decoder allocate gigabytes: a PNG, JPEG or PGM header can
// claim 10^9 pixels. Formats: PNG (IHDR), JPEG (the first SOFn frame header), BMP (the info
// header), and the Netpbm family (P1-P6, PAM "P7", PFM "Pf"/"PF").

#include <cstdint>
#include <string>

#include "vloc/util/status.h"

namespace vloc::internal {

struct ImageHeaderSize {
  int64_t width = 0;
  int64_t height = 0;
};

// The size in the header of `bytes`; DataLoss naming `name` when the header is cut short or
// malformed or the format is none of the above.
Result<ImageHeaderSize> ReadImageHeaderSize(const std::string& bytes, const std::string& name);

}  // namespace vloc::internal
