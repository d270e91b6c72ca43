#pragma once

// One interface over the engines that run the learned feature networks: ONNX Runtime (default,
// when the build found it) and OpenCV DNN (fallback), plus a mock for unit tests (mock_backend.h).
// A backend loads one model once and runs it on one NCHW float32 input; its outputs are views into
// buffers the backend owns and reuses across calls with the same input shape.
// No engine type appears in this header: ONNX Runtime is linked privately by vloc_features.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vloc/util/status.h"

namespace vloc {

enum class BackendType {
  kOnnxRuntime,  // "ort"
  kOpenCvDnn,    // "opencv"
  kMock,         // "mock" (tests only; not creatable from a file)
};

const char* BackendTypeName(BackendType type);
// Accepts "ort", "onnxruntime", "opencv", "opencv-dnn".
Result<BackendType> ParseBackendType(const std::string& name);
// Whether this build contains the backend (ONNX Runtime may be absent; see VLOC_WITH_ONNXRUNTIME).
bool BackendAvailable(BackendType type);

struct BackendOptions {
  // Intra-op threads. OpenCV DNN has only a process-wide setting (cv::setNumThreads), which its
  // backend sets before each run.
  int num_threads = 2;

  Status Validate() const;
};

// A read-only view of a row-major float32 tensor. Valid until the next Run of the backend that made it.
struct TensorView {
  const float* data = nullptr;
  std::vector<int64_t> shape;

  int64_t num_elements() const;
  // Size of dimension i, or 1 past the rank (so NCHW accessors work on 3-D outputs too).
  int64_t dim(size_t i) const { return i < shape.size() ? shape[i] : 1; }
};

class InferenceBackend {
 public:
  virtual ~InferenceBackend() = default;

  virtual BackendType type() const = 0;
  // The model's output names in the order Run fills `outputs`.
  virtual const std::vector<std::string>& output_names() const = 0;

  // Runs the network on `input` (shape `shape`, NCHW, row-major, not retained after the call).
  // Fills `outputs` with one view per output_names() entry. Failure: kInvalidArgument when the
  // model rejects the shape, kInternal for engine errors; the message names the model file.
  virtual Status Run(const float* input, const std::vector<int64_t>& shape,
                     std::vector<TensorView>* outputs) = 0;
};

// Loads `model_path` (ONNX) into a new backend of `type`. Failure: kNotFound when the file is
// missing, kDataLoss when it is not a loadable model, kUnimplemented when the build lacks the
// backend, kInvalidArgument for bad options or type kMock.
Result<std::unique_ptr<InferenceBackend>> CreateInferenceBackend(BackendType type,
                                                                 const std::string& model_path,
                                                                 const BackendOptions& options);

}  // namespace vloc
