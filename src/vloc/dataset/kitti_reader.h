#pragma once

// Reader for the KITTI odometry benchmark layout dataset/sequences/NN:
//   NN/calib.txt   "P0: 12 numbers" ... the row-major 3x4 projection matrices of the rectified
//                  cameras (P0 left gray, P1 right gray); other lines (P2, P3, Tr) are ignored.
//   NN/times.txt   one timestamp in seconds per frame.
//   NN/image_0/000000.png ..., NN/image_1/...   rectified 8-bit gray images (image_1 optional:
//                  without it the sequence is mono).
//   Ground truth (optional): NN/poses.txt, or dataset/poses/NN.txt two levels up, KITTI format
//                  (world_from_cam0, world = the first camera), one pose per frame.
// Calibration: the camera is the pinhole of P0 (fx = P0(0,0), fy = P0(1,1), cx = P0(0,2),
// cy = P0(1,2)); P1 = K [I | (-fx * baseline, 0, 0)], so baseline_m = -P1(0,3) / P1(0,0). The image
// size is read from the first image's header.
//
// Failures: missing files (NotFound), malformed calib/times/poses lines ("file:line: problem"),
// a pose count other than the frame count, an undecodable first image (DataLoss naming it).

#include <string>

#include "vloc/dataset/sequence.h"

namespace vloc {

bool LooksLikeKitti(const std::string& dir);  // has calib.txt, times.txt and image_0

Result<Sequence> ReadKittiSequence(const std::string& dir);

}  // namespace vloc
