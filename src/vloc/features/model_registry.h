#pragma once

// Model names to files: "xfeat" -> <model dir>/xfeat.onnx, where the model folder is the explicit
// one, else $VLOC_MODEL_DIR, else the build's default (util/resources.h ResolveModelDir).
// Upstream sources of the files are listed in the project's setup documentation.

#include <memory>
#include <string>

#include "vloc/features/inference_backend.h"
#include "vloc/features/learned_extractor.h"

namespace vloc {

// Failure: kNotFound naming the folder or the file that is missing.
Result<std::string> ResolveModelFile(LearnedModel model, const std::string& model_dir = "");

// Resolves, loads and wraps the model. Failure: as ResolveModelFile, CreateInferenceBackend and
// LearnedExtractor::Create.
Result<std::unique_ptr<LearnedExtractor>> CreateLearnedExtractor(
    const LearnedExtractorOptions& options, BackendType backend, const BackendOptions& backend_options,
    const std::string& model_dir = "");

}  // namespace vloc
