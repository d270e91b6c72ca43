#include "vloc/features/model_registry.h"

#include <filesystem>
#include <utility>

#include "vloc/util/resources.h"

namespace vloc {

Result<std::string> ResolveModelFile(LearnedModel model, const std::string& model_dir) {
  const std::string dir = ResolveModelDir(model_dir);
  const ModelSpec& spec = GetModelSpec(model);
  if (dir.empty()) {
    return NotFound(std::string("no model folder for ") + LearnedModelName(model) +
                    (model_dir.empty() ? ": pass --model-dir or set VLOC_MODEL_DIR"
                                       : ": '" + model_dir + "' does not exist"));
  }
  const std::filesystem::path path = std::filesystem::path(dir) / spec.file_name;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    return NotFound(path.string() + ": model file not found");
  }
  return path.string();
}

Result<std::unique_ptr<LearnedExtractor>> CreateLearnedExtractor(
    const LearnedExtractorOptions& options, BackendType backend,
    const BackendOptions& backend_options, const std::string& model_dir) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  VLOC_ASSIGN_OR_RETURN(const std::string path, ResolveModelFile(options.model, model_dir));
  VLOC_ASSIGN_OR_RETURN(auto engine, CreateInferenceBackend(backend, path, backend_options));
  return LearnedExtractor::Create(options, std::move(engine));
}

}  // namespace vloc
