#pragma once

// Reader for the TUM RGB-D benchmark layout:
//   DIR/rgb.txt, DIR/depth.txt ("timestamp path" lines, '#' comments), DIR/groundtruth.txt
//   (optional, TUM trajectory of the colour optical centre in the motion-capture frame).
//
// Association: each colour image is paired with a depth image as TUM's associate.py does with
// its defaults (max difference 0.02 s, offset 0): all pairs with |t_rgb - t_depth| < 0.02 are
// sorted by difference (ties by the rgb then the depth timestamp) and taken greedily, each image
// used at most once; the frames are the matched pairs in rgb time order, stamped with the rgb
// time. Colour images without a depth partner are dropped.
//
// Calibration (from the benchmark's "file formats" page), chosen by the folder name containing
// "freiburg1"/"fr1" etc.:
//   - fr1: 517.3 516.5 318.6 255.3; OpenCV k1 k2 p1 p2 k3: 0.2624 -0.9531 -0.0054 0.0026 1.1633
//   - fr2: 520.9 521.0 325.1 249.7; 0.2312 -0.7849 -0.0033 -0.0001 0.9172
//   - fr3: 535.4 539.2 320.1 247.6; no distortion
//   - otherwise the ROS default 525 525 319.5 239.5, no distortion, and a warning in
//     info().warnings.
// The Camera API's radtan has no k3, and without k3 the fr1/fr2 polynomials fold inside the image,
// so the reader UNDISTORTS instead: LoadFrame returns colour images remapped bilinearly and depth
// remapped nearest-neighbour to a pinhole camera with the same fx fy cx cy (the TUM depth is
// registered to the colour image, so both share the distortion). The raw coefficients are kept in
// calibration().raw_opencv_distortion. Depth scale 5000 units per metre. Images are 640x480.

#include <string>

#include "vloc/dataset/sequence.h"

namespace vloc {

bool LooksLikeTumRgbd(const std::string& dir);  // has rgb.txt and depth.txt

Result<Sequence> ReadTumRgbdSequence(const std::string& dir);

// The associate.py matching on its own (exposed for tests and tools): pairs (index into
// `first`, index into `second`) sorted by the first index. Both inputs in any order.
std::vector<std::pair<size_t, size_t>> AssociateTimestamps(const std::vector<double>& first,
                                                           const std::vector<double>& second,
                                                           double max_difference_s);

}  // namespace vloc
