// ONNX Runtime backend. Outputs are bound (IoBinding) to buffers this object owns, sized after the
// first run with a given input shape, so repeated runs at one size allocate nothing. RunNamed
// (multi-input models with data-dependent output shapes) lets the engine allocate its outputs and
// keeps them until the next call.

#include <onnxruntime_cxx_api.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "vloc/features/internal/backends.h"

namespace vloc::internal {
namespace {

class OrtBackend final : public InferenceBackend {
 public:
  OrtBackend(std::string model_path, const BackendOptions& options)
      : model_path_(std::move(model_path)),
        env_(ORT_LOGGING_LEVEL_ERROR, "vloc"),
        memory_info_(Ort::MemoryInfo::CreateCpu(OrtArenaAllocator, OrtMemTypeDefault)) {
    Ort::SessionOptions session_options;
    session_options.SetIntraOpNumThreads(options.num_threads);
    session_options.SetInterOpNumThreads(1);
    session_options.SetExecutionMode(ExecutionMode::ORT_SEQUENTIAL);
    session_options.SetGraphOptimizationLevel(GraphOptimizationLevel::ORT_ENABLE_ALL);
    session_ = Ort::Session(env_, model_path_.c_str(), session_options);
    binding_ = Ort::IoBinding(session_);
    Ort::AllocatorWithDefaultOptions allocator;
    for (size_t i = 0; i < session_.GetInputCount(); ++i) {
      input_names_.emplace_back(session_.GetInputNameAllocated(i, allocator).get());
    }
    for (size_t i = 0; i < session_.GetOutputCount(); ++i) {
      output_names_.emplace_back(session_.GetOutputNameAllocated(i, allocator).get());
    }
  }

  BackendType type() const override { return BackendType::kOnnxRuntime; }
  const std::vector<std::string>& input_names() const override { return input_names_; }
  const std::vector<std::string>& output_names() const override { return output_names_; }

  Status Run(const float* input, const std::vector<int64_t>& shape,
             std::vector<TensorView>* outputs) override {
    if (input_names_.size() != 1) {
      return InvalidArgument(model_path_ + ": the model has " +
                             std::to_string(input_names_.size()) +
                             " inputs; it needs named inputs (RunNamed)");
    }
    try {
      int64_t count = 1;
      for (const int64_t d : shape) count *= d;
      // ORT does not write to inputs; the API takes a non-const pointer.
      Ort::Value input_value = Ort::Value::CreateTensor<float>(
          memory_info_, const_cast<float*>(input), static_cast<size_t>(count), shape.data(),
          shape.size());
      if (shape != bound_shape_) VLOC_RETURN_IF_ERROR(RebindOutputs(input_value, shape));
      binding_.BindInput(input_names_[0].c_str(), input_value);
      session_.Run(Ort::RunOptions{nullptr}, binding_);
    } catch (const Ort::Exception& e) {
      bound_shape_.clear();
      return InvalidArgument(model_path_ + ": ONNX Runtime run failed: " + OneLine(e.what()));
    }
    outputs->resize(output_names_.size());
    for (size_t i = 0; i < output_names_.size(); ++i) {
      (*outputs)[i] = TensorView();
      (*outputs)[i].data = buffers_[i].data();
      (*outputs)[i].shape = output_shapes_[i];
    }
    return Status::Ok();
  }

  Status RunNamed(const std::vector<NamedInput>& inputs,
                  std::vector<TensorView>* outputs) override {
    std::vector<const NamedInput*> ordered(input_names_.size(), nullptr);
    for (const NamedInput& input : inputs) {
      const auto it = std::find(input_names_.begin(), input_names_.end(), input.name);
      if (it == input_names_.end()) {
        return InvalidArgument(model_path_ + ": the model has no input '" + input.name + "'");
      }
      ordered[static_cast<size_t>(it - input_names_.begin())] = &input;
    }
    for (size_t i = 0; i < ordered.size(); ++i) {
      if (ordered[i] == nullptr) {
        return InvalidArgument(model_path_ + ": input '" + input_names_[i] + "' not given");
      }
    }
    try {
      std::vector<Ort::Value> values;
      std::vector<const char*> in_names;
      for (size_t i = 0; i < ordered.size(); ++i) {
        int64_t count = 1;
        for (const int64_t d : ordered[i]->shape) count *= d;
        values.push_back(Ort::Value::CreateTensor<float>(
            memory_info_, const_cast<float*>(ordered[i]->data), static_cast<size_t>(count),
            ordered[i]->shape.data(), ordered[i]->shape.size()));
        in_names.push_back(input_names_[i].c_str());
      }
      std::vector<const char*> out_names;
      for (const auto& name : output_names_) out_names.push_back(name.c_str());
      named_results_ = session_.Run(Ort::RunOptions{nullptr}, in_names.data(), values.data(),
                                    values.size(), out_names.data(), out_names.size());
      outputs->assign(named_results_.size(), TensorView());
      for (size_t i = 0; i < named_results_.size(); ++i) {
        const auto info = named_results_[i].GetTensorTypeAndShapeInfo();
        TensorView& view = (*outputs)[i];
        view.shape = info.GetShape();
        switch (info.GetElementType()) {
          case ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT:
            view.element = TensorElement::kFloat32;
            view.data = named_results_[i].GetTensorData<float>();
            break;
          case ONNX_TENSOR_ELEMENT_DATA_TYPE_INT64:
            view.element = TensorElement::kInt64;
            view.int64_data = named_results_[i].GetTensorData<int64_t>();
            break;
          default:
            return DataLoss(model_path_ + ": output '" + output_names_[i] +
                            "' is neither float32 nor int64");
        }
      }
    } catch (const Ort::Exception& e) {
      named_results_.clear();
      return InvalidArgument(model_path_ + ": ONNX Runtime run failed: " + OneLine(e.what()));
    }
    return Status::Ok();
  }

 private:
  // Runs once with engine-allocated outputs to learn their shapes, then binds owned buffers.
  Status RebindOutputs(Ort::Value& input_value, const std::vector<int64_t>& shape) {
    std::vector<const char*> in_names = {input_names_[0].c_str()};
    std::vector<const char*> out_names;
    for (const auto& name : output_names_) out_names.push_back(name.c_str());
    std::vector<Ort::Value> probe = session_.Run(Ort::RunOptions{nullptr}, in_names.data(),
                                                 &input_value, 1, out_names.data(),
                                                 out_names.size());
    binding_.ClearBoundOutputs();
    buffers_.assign(output_names_.size(), {});
    output_shapes_.assign(output_names_.size(), {});
    bound_values_.clear();
    for (size_t i = 0; i < probe.size(); ++i) {
      const auto info = probe[i].GetTensorTypeAndShapeInfo();
      if (info.GetElementType() != ONNX_TENSOR_ELEMENT_DATA_TYPE_FLOAT) {
        return DataLoss(model_path_ + ": output '" + output_names_[i] + "' is not float32");
      }
      output_shapes_[i] = info.GetShape();
      buffers_[i].resize(info.GetElementCount());
      bound_values_.push_back(Ort::Value::CreateTensor<float>(
          memory_info_, buffers_[i].data(), buffers_[i].size(), output_shapes_[i].data(),
          output_shapes_[i].size()));
      binding_.BindOutput(output_names_[i].c_str(), bound_values_.back());
    }
    bound_shape_ = shape;
    return Status::Ok();
  }

  std::string model_path_;
  Ort::Env env_;
  Ort::MemoryInfo memory_info_;
  Ort::Session session_{nullptr};
  Ort::IoBinding binding_{nullptr};
  std::vector<std::string> input_names_;
  std::vector<std::string> output_names_;
  std::vector<int64_t> bound_shape_;
  std::vector<std::vector<float>> buffers_;
  std::vector<std::vector<int64_t>> output_shapes_;
  std::vector<Ort::Value> bound_values_;
  std::vector<Ort::Value> named_results_;  // outputs of the last RunNamed
};

}  // namespace

Result<std::unique_ptr<InferenceBackend>> CreateOrtBackend(const std::string& model_path,
                                                           const BackendOptions& options) {
  try {
    return std::unique_ptr<InferenceBackend>(std::make_unique<OrtBackend>(model_path, options));
  } catch (const Ort::Exception& e) {
    return DataLoss(model_path + ": not a loadable ONNX model: " + OneLine(e.what()));
  }
}

}  // namespace vloc::internal
