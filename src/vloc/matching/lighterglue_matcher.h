#pragma once

// LighterGlue: the learned matcher trained for XFeat (Potje et al., CVPR 2024, "XFeat", Sec. 4;
// a 3-layer LightGlue, Lindenberger et al., ICCV 2023), an optional alternative to mutual nearest
// neighbours (descriptor_matcher.h) for XFeat features.
//
// Model contract (lighterglue_xfeat_L3.onnx, see the model folder's README): inputs `kpts0`,
// `kpts1` 1 x N x 2 float keypoints normalised as (p - size / 2) / (max(W, H) / 2), with p in
// pixels and size = (W, H) of that image; `desc0`, `desc1` 1 x N x 64 L2-normalised descriptors.
// Outputs `matches` M x 2 int64 (index in image 0, index in image 1) and `scores` M float. This
// export returns mutual matches down to a score of 0; LightGlue's filter threshold is applied here
// (LighterGlueOptions::min_score).
//
// The network runs through features' InferenceBackend (RunNamed). ONNX Runtime runs it; OpenCV
// 4.6 DNN cannot load it (Create says so).

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "vloc/features/inference_backend.h"
#include "vloc/features/types.h"
#include "vloc/matching/descriptor_matcher.h"
#include "vloc/util/status.h"

namespace vloc {

// The model's file name in the model folder.
inline constexpr const char* kLighterGlueFileName = "lighterglue_xfeat_L3.onnx";

struct LighterGlueOptions {
  // Keep matches whose network score is >= min_score. 0.1 is the `filter_threshold` default of
  // LightGlue and of XFeat's LighterGlue; 0 keeps all the network returns (on HPatches
  // v_churchill 1-5 that halves MMA@3 gains: 0.50 at 0 against 0.78 at 0.1).
  float min_score = 0.1F;

  Status Validate() const;
};

class LighterGlueMatcher {
 public:
  // Takes a backend that has loaded the LighterGlue model. Failure: kInvalidArgument for bad
  // options; kDataLoss naming the file when its inputs or outputs are not the contract's.
  static Result<std::unique_ptr<LighterGlueMatcher>> Create(
      const LighterGlueOptions& options, std::unique_ptr<InferenceBackend> backend);

  // Resolves kLighterGlueFileName in `model_dir` (util/resources.h ResolveModelDir: explicit,
  // else $VLOC_MODEL_DIR, else the default), loads it on `backend` and wraps it. Failure:
  // kNotFound for a missing folder or file; kUnimplemented for OpenCV DNN, which cannot run it;
  // as Create otherwise.
  static Result<std::unique_ptr<LighterGlueMatcher>> CreateFromModelDir(
      const LighterGlueOptions& options, BackendType backend, const BackendOptions& backend_options,
      const std::string& model_dir = "");

  // Matches `a` (image of `size_a` pixels) to `b`. Match::query indexes a, ::train indexes b and
  // ::distance is 1 - score. Results sorted by query index. Either set empty: no matches.
  // Failure: kInvalidArgument unless both sets are float with 64-dimensional descriptors
  // (XFeat's); kDataLoss when the network returns indices out of range; the backend's status.
  Result<std::vector<Match>> MatchPair(const FeatureSet& a, cv::Size size_a, const FeatureSet& b,
                                       cv::Size size_b);

  // Milliseconds of the last network run.
  double last_inference_ms() const { return last_inference_ms_; }

 private:
  LighterGlueMatcher(const LighterGlueOptions& options, std::unique_ptr<InferenceBackend> backend,
                     size_t matches_output, size_t scores_output);

  LighterGlueOptions options_;
  std::unique_ptr<InferenceBackend> backend_;
  size_t matches_output_;
  size_t scores_output_;
  std::vector<float> keypoints_a_;
  std::vector<float> keypoints_b_;
  std::vector<TensorView> outputs_;
  double last_inference_ms_ = 0.0;
};

}  // namespace vloc
