#pragma once

// One interface over the engines that run the learned feature networks: ONNX Runtime (default,
// when the build found it) and OpenCV DNN (fallback), plus a mock that the unit tests compile in (mock_backend.h).
// A backend loads one model once. Run is the fast path for the feature networks: one NCHW float32
// input, float32 outputs bound to buffers the backend owns and reuses across calls with the same
// input shape. RunNamed serves models with several named inputs and outputs whose shapes change
// from run to run (LighterGlue: keypoints and descriptors of two images in, a match list out).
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

enum class TensorElement { kFloat32, kInt64 };

// A read-only view of a row-major tensor: float32 in `data`, or int64 in `int64_data` (RunNamed
// only). Valid until the next Run or RunNamed of the backend that made it.
struct TensorView {
  const float* data = nullptr;
  std::vector<int64_t> shape;
  TensorElement element = TensorElement::kFloat32;
  const int64_t* int64_data = nullptr;

  int64_t num_elements() const;
  // Size of dimension i, or 1 past the rank (so NCHW accessors work on 3-D outputs too).
  int64_t dim(size_t i) const { return i < shape.size() ? shape[i] : 1; }
};

class InferenceBackend {
 public:
  virtual ~InferenceBackend() = default;

  virtual BackendType type() const = 0;
  // The model's input names, and its output names in the order Run and RunNamed fill `outputs`.
  virtual const std::vector<std::string>& input_names() const = 0;
  virtual const std::vector<std::string>& output_names() const = 0;

  // Runs the network on `input` (shape `shape`, NCHW, row-major, not retained after the call).
  // Fills `outputs` with one view per output_names() entry. Failure: kInvalidArgument when the
  // model rejects the shape, kInternal for engine errors; the message names the model file.
  // Failure also: kInvalidArgument when the model has more than one input (use RunNamed).
  virtual Status Run(const float* input, const std::vector<int64_t>& shape,
                     std::vector<TensorView>* outputs) = 0;

  // Runs the network on every input of input_names(), given by name in any order (float32,
  // row-major, not retained). Outputs are float32 or int64 views, one per output_names() entry.
  // Failure: kInvalidArgument naming the model file and the missing or unknown input, or the
  // engine's rejection of a shape; kUnimplemented when the engine cannot run such a model.
  struct NamedInput {
    std::string name;
    const float* data = nullptr;
    std::vector<int64_t> shape;
  };
  virtual Status RunNamed(const std::vector<NamedInput>& inputs,
                          std::vector<TensorView>* outputs);
};

// Loads `model_path` (ONNX) into a new backend of `type`. Failure: kNotFound when the file is
// missing, kDataLoss when it is not a loadable model, kUnimplemented when the build lacks the
// backend, kInvalidArgument for bad options or type kMock.
Result<std::unique_ptr<InferenceBackend>> CreateInferenceBackend(BackendType type,
                                                                 const std::string& model_path,
                                                                 const BackendOptions& options);

}  // namespace vloc
