#include "vloc/dataset/open_sequence.h"

#include "vloc/dataset/euroc_reader.h"
#include "vloc/dataset/fourseasons_reader.h"
#include "vloc/dataset/kitti_reader.h"
#include "vloc/dataset/tum_reader.h"
#include "vloc/dataset/vloc_format.h"
#include "vloc/util/file.h"

namespace vloc {

Result<SequenceFormat> DetectSequenceFormat(const std::string& dir) {
  if (!IsDirectory(dir)) return NotFound(dir + ": no such folder");
  if (LooksLikeVlocSequence(dir)) return SequenceFormat::kVloc;
  if (LooksLikeEuroc(dir)) return SequenceFormat::kEuroc;
  if (LooksLikeTumRgbd(dir)) return SequenceFormat::kTum;
  if (LooksLikeKitti(dir)) return SequenceFormat::kKitti;
  if (LooksLikeFourSeasons(dir)) return SequenceFormat::kFourSeasons;
  return NotFound(dir + ": not a vloc, EuRoC, TUM RGB-D, KITTI or 4Seasons sequence folder");
}

Result<Sequence> OpenSequence(const std::string& dir, SequenceFormat format) {
  if (format == SequenceFormat::kAuto) {
    VLOC_ASSIGN_OR_RETURN(format, DetectSequenceFormat(dir));
  }
  switch (format) {
    case SequenceFormat::kEuroc:
      return ReadEurocSequence(dir);
    case SequenceFormat::kKitti:
      return ReadKittiSequence(dir);
    case SequenceFormat::kTum:
      return ReadTumRgbdSequence(dir);
    case SequenceFormat::kFourSeasons:
      return ReadFourSeasonsSequence(dir);
    case SequenceFormat::kVloc:
      return ReadVlocSequence(dir);
    case SequenceFormat::kAuto:
      break;
  }
  return Internal("unreachable sequence format");
}

}  // namespace vloc
