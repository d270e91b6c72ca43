#pragma once

// Descriptors at sub-cell positions: bilinear interpolation on a DescriptorMap (cell centres at
// stride * i + (stride - 1) / 2, the convention of model_adapter.h; positions beyond the outer
// centres clamp to the border cells), then L2 normalisation of each row.

#include <opencv2/core.hpp>

#include <vector>

#include "vloc/features/model_adapter.h"

namespace vloc {

// `points` in network-input pixels. `descriptors` becomes points.size() x map.dim CV_32F (its
// buffer is reused when the size matches). A zero vector stays zero.
void SampleDescriptors(const DescriptorMap& map, const std::vector<cv::Point2f>& points,
                       cv::Mat* descriptors);

}  // namespace vloc
