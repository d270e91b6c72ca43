#pragma once

// The global descriptor of a map keyframe, used for retrieval (MapIndex::Retrieve, cosine
// similarity). Choice: the L2-normalised mean of the keyframe's local descriptors. It needs no
// codebook (nothing to train or ship with a map), is deterministic and costs one pass over the
// descriptors; learned descriptors are L2-normalised, so the mean is the direction the image's
// features share, which is stable across nearby viewpoints. A VLAD over a codebook would
// discriminate better between similar places; the format accepts any length, so it can replace
// this without a format change.
//
// Learned (CV_32F) rows: mean of the rows, L2-normalised. Binary (CV_8U, ORB) rows: every bit as
// +1 / -1, averaged per bit (8 * bytes values), L2-normalised. Empty when there are no rows or the
// mean is zero.

#include <opencv2/core.hpp>
#include <vector>

#include "vloc/features/types.h"

namespace vloc {

std::vector<float> ComputeGlobalDescriptor(const cv::Mat& descriptors, DescriptorType type);

}  // namespace vloc
