// OpenCV DNN backend. cv::dnn::Net reuses its internal blobs across runs of one input size; the
// output Mats are kept in this object and refilled in place. OpenCV 4.6 has no accessor for a
// network's input names, so input_names() is empty and RunNamed passes the given names to
// setInput, which rejects unknown ones. Outputs are float32 only (OpenCV 4.6 DNN cannot load the
// models with int64 outputs, such as LighterGlue).

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

#include <string>
#include <utility>
#include <vector>

#include "vloc/features/internal/backends.h"

namespace vloc::internal {
namespace {

class OpenCvBackend final : public InferenceBackend {
 public:
  OpenCvBackend(std::string model_path, cv::dnn::Net net, int num_threads)
      : model_path_(std::move(model_path)), net_(std::move(net)), num_threads_(num_threads) {
    net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    for (const auto& name : net_.getUnconnectedOutLayersNames()) output_names_.push_back(name);
  }

  BackendType type() const override { return BackendType::kOpenCvDnn; }
  const std::vector<std::string>& input_names() const override { return input_names_; }
  const std::vector<std::string>& output_names() const override { return output_names_; }

  Status Run(const float* input, const std::vector<int64_t>& shape,
             std::vector<TensorView>* outputs) override {
    return RunNamed({{"", input, shape}}, outputs);
  }

  Status RunNamed(const std::vector<NamedInput>& inputs,
                  std::vector<TensorView>* outputs) override {
    try {
      if (cv::getNumThreads() != num_threads_) cv::setNumThreads(num_threads_);
      for (const NamedInput& input : inputs) {
        std::vector<int> sizes(input.shape.begin(), input.shape.end());
        // setInput copies the blob; the const_cast only wraps the caller's memory.
        const cv::Mat blob(static_cast<int>(sizes.size()), sizes.data(), CV_32F,
                           const_cast<float*>(input.data));
        net_.setInput(blob, input.name);
      }
      net_.forward(results_, output_names_);
    } catch (const cv::Exception& e) {
      return InvalidArgument(model_path_ + ": OpenCV DNN run failed: " + OneLine(e.what()));
    }
    outputs->resize(results_.size());
    for (size_t i = 0; i < results_.size(); ++i) {
      const cv::Mat& m = results_[i];
      if (m.type() != CV_32F || !m.isContinuous()) {
        return Internal(model_path_ + ": OpenCV DNN output '" + output_names_[i] +
                        "' is not a continuous float32 tensor");
      }
      (*outputs)[i] = TensorView();
      (*outputs)[i].data = m.ptr<float>();
      (*outputs)[i].shape.assign(m.size.p, m.size.p + m.dims);
    }
    return Status::Ok();
  }

 private:
  std::string model_path_;
  cv::dnn::Net net_;
  int num_threads_;
  std::vector<std::string> input_names_;  // unknown in OpenCV 4.6
  std::vector<std::string> output_names_;
  std::vector<cv::Mat> results_;
};

}  // namespace

Result<std::unique_ptr<InferenceBackend>> CreateOpenCvBackend(const std::string& model_path,
                                                              const BackendOptions& options) {
  cv::dnn::Net net;
  try {
    net = cv::dnn::readNetFromONNX(model_path);
  } catch (const cv::Exception& e) {
    return DataLoss(model_path + ": OpenCV DNN cannot load the model: " + OneLine(e.what()));
  }
  if (net.empty()) return DataLoss(model_path + ": OpenCV DNN loaded an empty network");
  return std::unique_ptr<InferenceBackend>(
      std::make_unique<OpenCvBackend>(model_path, std::move(net), options.num_threads));
}

}  // namespace vloc::internal
