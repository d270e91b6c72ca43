#pragma once

// Factories of the concrete backends (module-private). See inference_backend.h for the contract.

#include <memory>
#include <string>

#include "vloc/features/inference_backend.h"

namespace vloc::internal {

// Engine messages can span lines; a Status is one line.
inline std::string OneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

// Defined only when the build has ONNX Runtime (ort_backend.cc).
Result<std::unique_ptr<InferenceBackend>> CreateOrtBackend(const std::string& model_path,
                                                           const BackendOptions& options);
Result<std::unique_ptr<InferenceBackend>> CreateOpenCvBackend(const std::string& model_path,
                                                              const BackendOptions& options);

}  // namespace vloc::internal
