#pragma once

// Keypoints and descriptors shared by the handcrafted (ORB) and learned extractors.
// Pixel coordinates are in the original image, x right, y down, the centre of the top-left pixel at
// (0, 0).

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace vloc {

struct Keypoint {
  float x = 0.0F;
  float y = 0.0F;
  float score = 0.0F;    // detector response; larger is stronger
  int octave = 0;        // pyramid level (ORB); 0 for learned keypoints
  float scale = 1.0F;    // scale factor of the octave (ORB: 1.2^octave); 1 for learned keypoints
  float angle_deg = -1;  // orientation (ORB); -1 when the detector has none
};

enum class DescriptorType {
  kFloat,   // CV_32F, one L2-normalised row per keypoint (learned features)
  kBinary,  // CV_8U, 32 bytes per keypoint (ORB), compared by Hamming distance
};

// Keypoints with one descriptor row each (descriptors.rows == keypoints.size()).
struct FeatureSet {
  std::vector<Keypoint> keypoints;
  cv::Mat descriptors;
  DescriptorType descriptor_type = DescriptorType::kFloat;
  std::string model;  // "orb", "xfeat", ...

  size_t size() const { return keypoints.size(); }
  bool empty() const { return keypoints.empty(); }
};

}  // namespace vloc
