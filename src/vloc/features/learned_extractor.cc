#include "vloc/features/learned_extractor.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <utility>

#include "vloc/features/descriptor_sampling.h"
#include "vloc/util/timer.h"

namespace vloc {
namespace {

int RoundUpTo(int value, int multiple) { return (value + multiple - 1) / multiple * multiple; }
int RoundTo(int value, int multiple) {
  return std::max(multiple, (value + multiple / 2) / multiple * multiple);
}

}  // namespace

Status LearnedExtractorOptions::Validate() const {
  return selection.Validate();
}

Result<std::unique_ptr<LearnedExtractor>> LearnedExtractor::Create(
    const LearnedExtractorOptions& options, std::unique_ptr<InferenceBackend> backend) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  VLOC_CHECK(backend != nullptr) << "LearnedExtractor::Create: null backend";
  const ModelSpec& spec = GetModelSpec(options.model);
  const std::vector<std::string>& names = backend->output_names();
  std::vector<size_t> order;
  for (const std::string& wanted : spec.output_names) {
    const auto it = std::find(names.begin(), names.end(), wanted);
    if (it == names.end()) {
      std::string have;
      for (const auto& n : names) have += (have.empty() ? "" : ", ") + n;
      return DataLoss(spec.file_name + ": the model has no output '" + wanted +
                      "' (it has: " + have + "); is it a " + LearnedModelName(options.model) +
                      " model?");
    }
    order.push_back(static_cast<size_t>(it - names.begin()));
  }
  return std::unique_ptr<LearnedExtractor>(
      new LearnedExtractor(options, std::move(backend), std::move(order)));
}

LearnedExtractor::LearnedExtractor(const LearnedExtractorOptions& options,
                                   std::unique_ptr<InferenceBackend> backend,
                                   std::vector<size_t> output_order)
    : options_(options),
      spec_(GetModelSpec(options.model)),
      backend_(std::move(backend)),
      output_order_(std::move(output_order)),
      selection_(options.selection) {
  if (options_.use_model_min_score) selection_.min_score = spec_.default_min_score;
}

Status LearnedExtractor::Preprocess(const cv::Mat& image) {
  const bool want_rgb = spec_.color == ColorInput::kRgb;
  const cv::Mat* source = &image;
  if (image.channels() == 3 && !want_rgb) {
    cv::cvtColor(image, converted_, cv::COLOR_BGR2GRAY);
    source = &converted_;
  } else if (image.channels() == 3 && want_rgb) {
    cv::cvtColor(image, converted_, cv::COLOR_BGR2RGB);
    source = &converted_;
  } else if (image.channels() == 1 && want_rgb) {
    cv::cvtColor(image, converted_, cv::COLOR_GRAY2RGB);
    source = &converted_;
  }
  const int m = spec_.size_multiple;
  if (options_.fit == InputFit::kPad) {
    network_size_ = cv::Size(RoundUpTo(image.cols, m), RoundUpTo(image.rows, m));
    cv::copyMakeBorder(*source, fitted_, 0, network_size_.height - image.rows, 0,
                       network_size_.width - image.cols, cv::BORDER_REPLICATE);
  } else {
    network_size_ = cv::Size(RoundTo(image.cols, m), RoundTo(image.rows, m));
    if (network_size_ == image.size()) {
      source->copyTo(fitted_);
    } else {
      cv::resize(*source, fitted_, network_size_, 0, 0, cv::INTER_AREA);
    }
  }
  const int channels = want_rgb ? 3 : 1;
  const size_t plane = static_cast<size_t>(network_size_.area());
  input_.resize(plane * channels);
  planes_.resize(channels);
  if (channels == 1) {
    cv::Mat out(network_size_, CV_32F, input_.data());
    fitted_.convertTo(out, CV_32F, 1.0 / 255.0);
  } else {
    cv::split(fitted_, planes_);
    for (int c = 0; c < channels; ++c) {
      cv::Mat out(network_size_, CV_32F, input_.data() + c * plane);
      planes_[c].convertTo(out, CV_32F, 1.0 / 255.0);
    }
  }
  return Status::Ok();
}

Status LearnedExtractor::Extract(const cv::Mat& image, const cv::Mat& mask,
                                 FeatureSet* features) {
  if (image.empty() || image.depth() != CV_8U ||
      (image.channels() != 1 && image.channels() != 3)) {
    return InvalidArgument("learned extractor: image must be non-empty CV_8UC1 or CV_8UC3");
  }
  if (image.cols < 16 || image.rows < 16) {
    return InvalidArgument("learned extractor: image " + std::to_string(image.cols) + "x" +
                           std::to_string(image.rows) + " is smaller than 16x16");
  }
  if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != image.size())) {
    return InvalidArgument("learned extractor: mask must be CV_8UC1 of the image size");
  }
  timings_ = ExtractionTimings();
  const Stopwatch total;
  Stopwatch stage;
  image_size_ = image.size();
  VLOC_RETURN_IF_ERROR(Preprocess(image));
  timings_.preprocess_ms = stage.ElapsedMs();

  stage.Restart();
  const std::vector<int64_t> shape = {1, spec_.color == ColorInput::kRgb ? 3 : 1,
                                      network_size_.height, network_size_.width};
  VLOC_RETURN_IF_ERROR(backend_->Run(input_.data(), shape, &raw_outputs_));
  timings_.inference_ms = stage.ElapsedMs();

  stage.Restart();
  if (raw_outputs_.size() != backend_->output_names().size()) {
    return Internal(spec_.file_name + ": backend returned " +
                    std::to_string(raw_outputs_.size()) + " outputs");
  }
  ordered_outputs_.resize(output_order_.size());
  for (size_t i = 0; i < output_order_.size(); ++i) {
    ordered_outputs_[i] = raw_outputs_[output_order_[i]];
  }
  VLOC_RETURN_IF_ERROR(DecodeOutputs(spec_, ordered_outputs_, network_size_.height,
                                     network_size_.width, options_.descriptor_grid, &unified_));
  timings_.decode_ms = stage.ElapsedMs();

  stage.Restart();
  const bool padded = options_.fit == InputFit::kPad;
  const cv::Size valid = padded ? image_size_ : network_size_;
  const cv::Mat* net_mask = &mask;
  if (!mask.empty() && !padded) {
    cv::resize(mask, net_mask_, network_size_, 0, 0, cv::INTER_NEAREST);
    net_mask = &net_mask_;
  }
  const std::vector<ScoredPixel>& picked =
      selector_.Select(unified_.score_map, valid, *net_mask, selection_);
  timings_.selection_ms = stage.ElapsedMs();

  stage.Restart();
  net_points_.resize(picked.size());
  for (size_t i = 0; i < picked.size(); ++i) {
    net_points_[i] = cv::Point2f(static_cast<float>(picked[i].x), static_cast<float>(picked[i].y));
  }
  SampleDescriptors(unified_.descriptors, net_points_, &features->descriptors);
  const float sx = padded ? 1.0F : static_cast<float>(image_size_.width) / network_size_.width;
  const float sy = padded ? 1.0F : static_cast<float>(image_size_.height) / network_size_.height;
  features->keypoints.resize(picked.size());
  for (size_t i = 0; i < picked.size(); ++i) {
    Keypoint& k = features->keypoints[i];
    k = Keypoint();
    k.x = padded ? net_points_[i].x : (net_points_[i].x + 0.5F) * sx - 0.5F;
    k.y = padded ? net_points_[i].y : (net_points_[i].y + 0.5F) * sy - 0.5F;
    k.score = picked[i].score;
  }
  features->descriptor_type = DescriptorType::kFloat;
  features->model = LearnedModelName(options_.model);
  timings_.description_ms = stage.ElapsedMs();
  timings_.total_ms = total.ElapsedMs();
  return Status::Ok();
}

Result<FeatureSet> LearnedExtractor::Extract(const cv::Mat& image, const cv::Mat& mask) {
  FeatureSet features;
  VLOC_RETURN_IF_ERROR(Extract(image, mask, &features));
  return features;
}

}  // namespace vloc
