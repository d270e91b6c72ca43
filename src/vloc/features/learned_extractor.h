#pragma once

// The unified learned feature extractor (paper Sec. III-B): one contract for XFeat, SuperPoint,
// ALIKE-T, DISK and D2-Net. An image of any size goes in; the extractor pads it on the right and
// bottom (replicated border; or resizes it) to the model's size multiple, converts it to the gray
// or RGB [0, 1] input the model wants, runs the backend, decodes the outputs into the unified score
// map (H x W) and descriptor map (H/8 x W/8 x D), selects keypoints (keypoint_selection.h) and
// samples L2-normalised descriptors at them (descriptor_sampling.h). Keypoints are returned in
// original-image pixels (types.h convention).
//
// The network is loaded once; buffers are reused across calls. Not thread-safe: one per thread.

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "vloc/features/inference_backend.h"
#include "vloc/features/keypoint_selection.h"
#include "vloc/features/model_adapter.h"
#include "vloc/features/types.h"
#include "vloc/util/status.h"

namespace vloc {

enum class InputFit {
  kPad,     // pad right/bottom to the multiple: network pixels = image pixels
  kResize,  // resize to the nearest multiple: x_image = (x_net + 0.5) * W / W_net - 0.5
};

struct LearnedExtractorOptions {
  LearnedModel model = LearnedModel::kXFeat;
  InputFit fit = InputFit::kPad;
  DescriptorGrid descriptor_grid = DescriptorGrid::kCell8;
  // Distances and borders in network-input pixels. min_score is replaced by the model's default
  // (ModelSpec::default_min_score) when use_model_min_score is set.
  KeypointSelectionOptions selection;
  bool use_model_min_score = true;

  Status Validate() const;
};

// Milliseconds spent in each stage of the last Extract call.
struct ExtractionTimings {
  double preprocess_ms = 0.0;
  double inference_ms = 0.0;
  double decode_ms = 0.0;       // raw outputs -> unified score and descriptor maps
  double selection_ms = 0.0;    // local maxima + spacing
  double description_ms = 0.0;  // bilinear sampling + normalisation
  double total_ms = 0.0;
};

class LearnedExtractor {
 public:
  // Takes ownership of `backend`, which must have loaded this model. Failure: kInvalidArgument
  // for bad options, kDataLoss when the backend lacks an output the model's adapter reads.
  static Result<std::unique_ptr<LearnedExtractor>> Create(
      const LearnedExtractorOptions& options, std::unique_ptr<InferenceBackend> backend);

  // `image`: CV_8UC1 gray or CV_8UC3 BGR (cv::imread order), at least 16 x 16. `mask`: empty or
  // CV_8U of the image size, non-zero where keypoints may lie. Failure: kInvalidArgument for a
  // bad image or mask, the backend's status for a failed run.
  Status Extract(const cv::Mat& image, const cv::Mat& mask, FeatureSet* features);
  Result<FeatureSet> Extract(const cv::Mat& image, const cv::Mat& mask = cv::Mat());

  // Unified maps of the last call, in network-input pixels (with kPad the top-left image-size
  // region is the image; the rest is padding).
  const cv::Mat& score_map() const { return unified_.score_map; }
  const DescriptorMap& descriptor_map() const { return unified_.descriptors; }
  cv::Size network_size() const { return network_size_; }
  const ExtractionTimings& last_timings() const { return timings_; }
  const LearnedExtractorOptions& options() const { return options_; }
  const InferenceBackend& backend() const { return *backend_; }

 private:
  LearnedExtractor(const LearnedExtractorOptions& options,
                   std::unique_ptr<InferenceBackend> backend, std::vector<size_t> output_order);
  Status Preprocess(const cv::Mat& image);

  LearnedExtractorOptions options_;
  const ModelSpec& spec_;
  std::unique_ptr<InferenceBackend> backend_;
  std::vector<size_t> output_order_;  // spec output i = backend output output_order_[i]
  KeypointSelectionOptions selection_;

  // Reused buffers.
  cv::Mat converted_;
  cv::Mat fitted_;
  std::vector<cv::Mat> planes_;
  std::vector<float> input_;
  std::vector<TensorView> raw_outputs_;
  std::vector<TensorView> ordered_outputs_;
  UnifiedOutput unified_;
  cv::Mat net_mask_;
  KeypointSelector selector_;
  std::vector<cv::Point2f> net_points_;
  cv::Size network_size_;
  cv::Size image_size_;
  ExtractionTimings timings_;
};

}  // namespace vloc
