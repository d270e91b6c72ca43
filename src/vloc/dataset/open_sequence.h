#pragma once

// One entry point for every supported layout: OpenSequence(dir) detects the format from the
// files present (vloc: sequence.yaml; EuRoC: mav0/cam0/data.csv or cam0/data.csv; TUM RGB-D:
// rgb.txt + depth.txt; KITTI: calib.txt + times.txt + image_0/; 4Seasons: times.txt plus
// GNSSPoses.txt or undistorted_images/, possibly inside a single recording_* subfolder), checked in
// that order. An explicit format skips detection.

#include <string>

#include "vloc/dataset/sequence.h"

namespace vloc {

// The detected format, or NotFound naming the folder when no layout matches.
Result<SequenceFormat> DetectSequenceFormat(const std::string& dir);

Result<Sequence> OpenSequence(const std::string& dir,
                              SequenceFormat format = SequenceFormat::kAuto);

}  // namespace vloc
