#include "vloc/matching/lighterglue_matcher.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>

#include "vloc/util/resources.h"
#include "vloc/util/timer.h"

namespace vloc {
namespace {

constexpr int kDescriptorDim = 64;  // XFeat

Result<size_t> FindName(const std::vector<std::string>& names, const std::string& wanted,
                        const char* kind) {
  const auto it = std::find(names.begin(), names.end(), wanted);
  if (it == names.end()) {
    std::string have;
    for (const auto& n : names) have += (have.empty() ? "" : ", ") + n;
    return DataLoss(std::string(kLighterGlueFileName) + ": the model has no " + kind + " '" +
                    wanted + "' (it has: " + have + "); is it LighterGlue?");
  }
  return static_cast<size_t>(it - names.begin());
}

// (p - size / 2) / (max(W, H) / 2) for every keypoint, interleaved x, y.
void NormalizeKeypoints(const FeatureSet& f, cv::Size size, std::vector<float>* out) {
  const float half_w = 0.5F * static_cast<float>(size.width);
  const float half_h = 0.5F * static_cast<float>(size.height);
  const float inv_scale = 1.0F / std::max(half_w, half_h);
  out->resize(2 * f.size());
  for (size_t i = 0; i < f.size(); ++i) {
    (*out)[2 * i] = (f.keypoints[i].x - half_w) * inv_scale;
    (*out)[2 * i + 1] = (f.keypoints[i].y - half_h) * inv_scale;
  }
}

Status CheckFeatures(const FeatureSet& f, cv::Size size, const char* which) {
  if (f.descriptor_type != DescriptorType::kFloat || f.descriptors.type() != CV_32FC1 ||
      f.descriptors.cols != kDescriptorDim || f.descriptors.rows != static_cast<int>(f.size())) {
    return InvalidArgument(std::string("lighterglue: features of image ") + which + " (" +
                           f.model + ") are not 64-dimensional float descriptors; LighterGlue "
                           "matches XFeat features only");
  }
  if (size.width <= 0 || size.height <= 0) {
    return InvalidArgument(std::string("lighterglue: image ") + which + " has no size");
  }
  return Status::Ok();
}

}  // namespace

Status LighterGlueOptions::Validate() const {
  if (!(min_score >= 0.0F && min_score <= 1.0F)) {
    return InvalidArgument("lighterglue: min_score must be in [0, 1], got " +
                           std::to_string(min_score));
  }
  return Status::Ok();
}

Result<std::unique_ptr<LighterGlueMatcher>> LighterGlueMatcher::Create(
    const LighterGlueOptions& options, std::unique_ptr<InferenceBackend> backend) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  VLOC_CHECK(backend != nullptr) << "LighterGlueMatcher::Create: null backend";
  // OpenCV DNN does not list its input names; RunNamed reports unknown ones at the first match.
  if (!backend->input_names().empty()) {
    for (const char* name : {"kpts0", "kpts1", "desc0", "desc1"}) {
      VLOC_RETURN_IF_ERROR(FindName(backend->input_names(), name, "input").status());
    }
  }
  VLOC_ASSIGN_OR_RETURN(const size_t matches, FindName(backend->output_names(), "matches", "output"));
  VLOC_ASSIGN_OR_RETURN(const size_t scores, FindName(backend->output_names(), "scores", "output"));
  return std::unique_ptr<LighterGlueMatcher>(
      new LighterGlueMatcher(options, std::move(backend), matches, scores));
}

Result<std::unique_ptr<LighterGlueMatcher>> LighterGlueMatcher::CreateFromModelDir(
    const LighterGlueOptions& options, BackendType backend, const BackendOptions& backend_options,
    const std::string& model_dir) {
  if (backend == BackendType::kOpenCvDnn) {
    return Status(StatusCode::kUnimplemented,
                  std::string(kLighterGlueFileName) +
                      ": OpenCV DNN (4.6) cannot run LighterGlue; use --backend ort");
  }
  const std::string dir = ResolveModelDir(model_dir);
  if (dir.empty()) {
    return NotFound(std::string("no model folder for ") + kLighterGlueFileName +
                    (model_dir.empty() ? ": pass --model-dir or set VLOC_MODEL_DIR"
                                       : ": '" + model_dir + "' does not exist"));
  }
  const std::string path = (std::filesystem::path(dir) / kLighterGlueFileName).string();
  VLOC_ASSIGN_OR_RETURN(auto engine, CreateInferenceBackend(backend, path, backend_options));
  return Create(options, std::move(engine));
}

LighterGlueMatcher::LighterGlueMatcher(const LighterGlueOptions& options,
                                       std::unique_ptr<InferenceBackend> backend,
                                       size_t matches_output, size_t scores_output)
    : options_(options),
      backend_(std::move(backend)),
      matches_output_(matches_output),
      scores_output_(scores_output) {}

Result<std::vector<Match>> LighterGlueMatcher::MatchPair(const FeatureSet& a, cv::Size size_a,
                                                         const FeatureSet& b, cv::Size size_b) {
  last_inference_ms_ = 0.0;
  std::vector<Match> matches;
  if (a.empty() || b.empty()) return matches;
  VLOC_RETURN_IF_ERROR(CheckFeatures(a, size_a, "a"));
  VLOC_RETURN_IF_ERROR(CheckFeatures(b, size_b, "b"));
  NormalizeKeypoints(a, size_a, &keypoints_a_);
  NormalizeKeypoints(b, size_b, &keypoints_b_);
  const cv::Mat desc_a = a.descriptors.isContinuous() ? a.descriptors : a.descriptors.clone();
  const cv::Mat desc_b = b.descriptors.isContinuous() ? b.descriptors : b.descriptors.clone();
  const int64_t na = static_cast<int64_t>(a.size());
  const int64_t nb = static_cast<int64_t>(b.size());
  const std::vector<InferenceBackend::NamedInput> inputs = {
      {"kpts0", keypoints_a_.data(), {1, na, 2}},
      {"kpts1", keypoints_b_.data(), {1, nb, 2}},
      {"desc0", desc_a.ptr<float>(), {1, na, kDescriptorDim}},
      {"desc1", desc_b.ptr<float>(), {1, nb, kDescriptorDim}},
  };
  const Stopwatch watch;
  VLOC_RETURN_IF_ERROR(backend_->RunNamed(inputs, &outputs_));
  last_inference_ms_ = watch.ElapsedMs();

  const TensorView& pairs = outputs_[matches_output_];
  const TensorView& scores = outputs_[scores_output_];
  const int64_t count = pairs.shape.empty() ? 0 : pairs.num_elements() / 2;
  if (pairs.element != TensorElement::kInt64 || pairs.shape.empty() || pairs.shape.back() != 2 ||
      scores.element != TensorElement::kFloat32 || scores.num_elements() != count) {
    return DataLoss(std::string(kLighterGlueFileName) +
                    ": outputs 'matches' (M x 2 int64) and 'scores' (M float) do not fit");
  }
  matches.reserve(static_cast<size_t>(count));
  for (int64_t i = 0; i < count; ++i) {
    const int64_t ia = pairs.int64_data[2 * i];
    const int64_t ib = pairs.int64_data[2 * i + 1];
    if (ia < 0 || ia >= na || ib < 0 || ib >= nb) {
      return DataLoss(std::string(kLighterGlueFileName) + ": match (" + std::to_string(ia) +
                      ", " + std::to_string(ib) + ") is out of range for " + std::to_string(na) +
                      " and " + std::to_string(nb) + " keypoints");
    }
    const float score = scores.data[i];
    if (score < options_.min_score) continue;
    matches.push_back({static_cast<int>(ia), static_cast<int>(ib), 1.0F - score});
  }
  std::sort(matches.begin(), matches.end(),
            [](const Match& x, const Match& y) { return x.query < y.query; });
  return matches;
}

}  // namespace vloc
