#include "vloc/mapping/global_descriptor.h"

#include <cmath>

#include "vloc/util/check.h"

namespace vloc {

std::vector<float> ComputeGlobalDescriptor(const cv::Mat& descriptors, DescriptorType type) {
  if (descriptors.empty()) return {};
  std::vector<double> sum;
  if (type == DescriptorType::kFloat) {
    VLOC_CHECK(descriptors.type() == CV_32FC1);
    sum.assign(descriptors.cols, 0.0);
    for (int r = 0; r < descriptors.rows; ++r) {
      const float* row = descriptors.ptr<float>(r);
      for (int c = 0; c < descriptors.cols; ++c) sum[c] += row[c];
    }
  } else {
    VLOC_CHECK(descriptors.type() == CV_8UC1);
    sum.assign(static_cast<size_t>(descriptors.cols) * 8, 0.0);
    for (int r = 0; r < descriptors.rows; ++r) {
      const uchar* row = descriptors.ptr<uchar>(r);
      for (int c = 0; c < descriptors.cols; ++c) {
        for (int b = 0; b < 8; ++b) sum[c * 8 + b] += ((row[c] >> b) & 1) ? 1.0 : -1.0;
      }
    }
  }
  double norm = 0.0;
  for (double v : sum) norm += v * v;
  norm = std::sqrt(norm);
  if (!(norm > 0.0)) return {};
  std::vector<float> out(sum.size());
  for (size_t i = 0; i < sum.size(); ++i) out[i] = static_cast<float>(sum[i] / norm);
  return out;
}

}  // namespace vloc
