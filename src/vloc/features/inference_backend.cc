#include "vloc/features/inference_backend.h"

#include <filesystem>

#include "vloc/features/internal/backends.h"

#ifndef VLOC_HAVE_ONNXRUNTIME
#define VLOC_HAVE_ONNXRUNTIME 0
#endif

namespace vloc {

const char* BackendTypeName(BackendType type) {
  switch (type) {
    case BackendType::kOnnxRuntime:
      return "ort";
    case BackendType::kOpenCvDnn:
      return "opencv";
    case BackendType::kMock:
      return "mock";
  }
  return "unknown";
}

Result<BackendType> ParseBackendType(const std::string& name) {
  if (name == "ort" || name == "onnxruntime") return BackendType::kOnnxRuntime;
  if (name == "opencv" || name == "opencv-dnn") return BackendType::kOpenCvDnn;
  return InvalidArgument("unknown inference backend '" + name + "' (expected ort or opencv)");
}

bool BackendAvailable(BackendType type) {
  switch (type) {
    case BackendType::kOnnxRuntime:
      return VLOC_HAVE_ONNXRUNTIME != 0;
    case BackendType::kOpenCvDnn:
      return true;
    case BackendType::kMock:
      return false;
  }
  return false;
}

Status BackendOptions::Validate() const {
  if (num_threads < 1 || num_threads > 256) {
    return InvalidArgument("backend num_threads must be in [1, 256], got " +
                           std::to_string(num_threads));
  }
  return Status::Ok();
}

int64_t TensorView::num_elements() const {
  int64_t n = 1;
  for (const int64_t d : shape) n *= d;
  return n;
}

Status InferenceBackend::RunNamed(const std::vector<NamedInput>& /*inputs*/,
                                  std::vector<TensorView>* /*outputs*/) {
  return Status(StatusCode::kUnimplemented, std::string("the ") + BackendTypeName(type()) +
                                                " backend cannot run multi-input models");
}

Result<std::unique_ptr<InferenceBackend>> CreateInferenceBackend(BackendType type,
                                                                 const std::string& model_path,
                                                                 const BackendOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  std::error_code error;
  if (!std::filesystem::is_regular_file(model_path, error)) {
    return NotFound(model_path + ": model file not found");
  }
  switch (type) {
    case BackendType::kOnnxRuntime:
#if VLOC_HAVE_ONNXRUNTIME
      return internal::CreateOrtBackend(model_path, options);
#else
      return Status(StatusCode::kUnimplemented,
                    "this vloc build has no ONNX Runtime backend (configure with "
                    "VLOC_WITH_ONNXRUNTIME=ON and VLOC_ONNXRUNTIME_ROOT); use --backend opencv");
#endif
    case BackendType::kOpenCvDnn:
      return internal::CreateOpenCvBackend(model_path, options);
    case BackendType::kMock:
      break;
  }
  return InvalidArgument("backend '" + std::string(BackendTypeName(type)) +
                         "' cannot load a model file");
}

}  // namespace vloc
