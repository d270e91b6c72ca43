#include "vloc/features/descriptor_sampling.h"

#include <algorithm>
#include <cmath>

namespace vloc {

void SampleDescriptors(const DescriptorMap& map, const std::vector<cv::Point2f>& points,
                       cv::Mat* descriptors) {
  VLOC_CHECK(map.rows > 0 && map.cols > 0 && map.dim > 0) << "SampleDescriptors: empty map";
  descriptors->create(static_cast<int>(points.size()), map.dim, CV_32F);
  const float inv_stride = 1.0F / static_cast<float>(map.stride);
  const float offset = 0.5F * static_cast<float>(map.stride - 1);
  const float max_u = static_cast<float>(map.cols - 1);
  const float max_v = static_cast<float>(map.rows - 1);
  const int dim = map.dim;
  for (size_t i = 0; i < points.size(); ++i) {
    const float u = std::clamp((points[i].x - offset) * inv_stride, 0.0F, max_u);
    const float v = std::clamp((points[i].y - offset) * inv_stride, 0.0F, max_v);
    const int c0 = std::min(static_cast<int>(u), map.cols - 1);
    const int r0 = std::min(static_cast<int>(v), map.rows - 1);
    const int c1 = std::min(c0 + 1, map.cols - 1);
    const int r1 = std::min(r0 + 1, map.rows - 1);
    const float fu = u - static_cast<float>(c0);
    const float fv = v - static_cast<float>(r0);
    const float w00 = (1.0F - fu) * (1.0F - fv);
    const float w01 = fu * (1.0F - fv);
    const float w10 = (1.0F - fu) * fv;
    const float w11 = fu * fv;
    const float* d00 = map.cell(r0, c0);
    const float* d01 = map.cell(r0, c1);
    const float* d10 = map.cell(r1, c0);
    const float* d11 = map.cell(r1, c1);
    float* out = descriptors->ptr<float>(static_cast<int>(i));
    float norm2 = 0.0F;
    for (int k = 0; k < dim; ++k) {
      const float value = w00 * d00[k] + w01 * d01[k] + w10 * d10[k] + w11 * d11[k];
      out[k] = value;
      norm2 += value * value;
    }
    if (norm2 > 0.0F) {
      const float inv = 1.0F / std::sqrt(norm2);
      for (int k = 0; k < dim; ++k) out[k] *= inv;
    }
  }
}

}  // namespace vloc
