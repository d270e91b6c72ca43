#include "extractor_by_name.h"

#include <memory>
#include <utility>

#include "vloc/features/model_registry.h"
#include "vloc/features/orb_extractor.h"

namespace vloc::apps {

Result<ExtractorFunction> MakeExtractorByName(const ExtractorFlags& flags) {
  if (flags.name == "orb") {
    OrbExtractorOptions options;
    options.num_features = flags.max_keypoints;
    VLOC_ASSIGN_OR_RETURN(OrbExtractor orb, OrbExtractor::Create(options));
    auto shared = std::make_shared<OrbExtractor>(std::move(orb));
    return ExtractorFunction([shared](const cv::Mat& image) { return shared->Extract(image); });
  }
  Result<LearnedModel> model = ParseLearnedModel(flags.name);
  if (!model.ok()) {
    return InvalidArgument(flags.flag + ": unknown model '" + flags.name +
                           "' (expected orb, xfeat, superpoint, alike_t, disk or d2net)");
  }
  VLOC_ASSIGN_OR_RETURN(const BackendType backend, ParseBackendType(flags.backend));
  LearnedExtractorOptions options;
  options.model = *model;
  options.selection.max_keypoints = flags.max_keypoints;
  VLOC_ASSIGN_OR_RETURN(
      std::unique_ptr<LearnedExtractor> extractor,
      CreateLearnedExtractor(options, backend, BackendOptions(), flags.model_dir));
  std::shared_ptr<LearnedExtractor> shared(std::move(extractor));
  return ExtractorFunction([shared](const cv::Mat& image) { return shared->Extract(image); });
}

}  // namespace vloc::apps
