#include "extractor_by_name.h"

#include <opencv2/imgcodecs.hpp>

#include <memory>
#include <utility>

#include "flag_parsing.h"
#include "vloc/dataset/image_file.h"
#include "vloc/features/model_registry.h"
#include "vloc/features/orb_extractor.h"
#include "vloc/matching/lighterglue_matcher.h"
#include "vloc/util/file.h"

namespace vloc::apps {

Result<ExtractorFunction> MakeExtractorByName(const ExtractorFlags& flags) {
  if (flags.max_keypoints < 1) {
    return InvalidArgument("--max-keypoints must be >= 1, got " +
                           std::to_string(flags.max_keypoints));
  }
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
  BackendOptions backend_options;
  backend_options.num_threads = flags.threads;
  VLOC_ASSIGN_OR_RETURN(
      std::unique_ptr<LearnedExtractor> extractor,
      CreateLearnedExtractor(options, backend, backend_options, flags.model_dir));
  std::shared_ptr<LearnedExtractor> shared(std::move(extractor));
  return ExtractorFunction([shared](const cv::Mat& image) { return shared->Extract(image); });
}

void AddExtractorOptions(CLI::App* command, ExtractorFlags* flags, const std::string& names_help) {
  command->add_option(flags->flag, flags->name, names_help)->capture_default_str();
  command->add_option("--max-keypoints", flags->max_keypoints, "Keypoints per image")
      ->capture_default_str();
  command->add_option("--model-dir", flags->model_dir,
                      ModelDirHelp());
  command->add_option("--backend", flags->backend, "Learned models: ort or opencv")
      ->capture_default_str();
  command->add_option("--threads", flags->threads, "Inference threads")->capture_default_str();
}

Result<cv::Mat> ReadColorImage(const std::string& path) {
  return ReadImageFile(path, cv::IMREAD_COLOR);
}

MatcherFlags MatcherFlagsFor(const ExtractorFlags& extractor, const std::string& name) {
  MatcherFlags flags;
  flags.name = name;
  flags.backend = extractor.backend;
  flags.model_dir = extractor.model_dir;
  flags.threads = extractor.threads;
  return flags;
}

Result<PairMatcherFunction> MakeMatcherByName(const MatcherFlags& flags,
                                              const std::string& features_name,
                                              double* last_inference_ms) {
  if (flags.name == "mnn") {
    VLOC_RETURN_IF_ERROR(flags.mnn.Validate());
    const DescriptorMatchOptions options = flags.mnn;
    return PairMatcherFunction(
        [options, last_inference_ms](const FeatureSet& a, cv::Size, const FeatureSet& b,
                                     cv::Size) -> Result<std::vector<Match>> {
          if (last_inference_ms != nullptr) *last_inference_ms = 0.0;
          return MatchFeatures(a, b, options);
        });
  }
  if (flags.name != "lighterglue") {
    return InvalidArgument(flags.flag + ": unknown matcher '" + flags.name +
                           "' (expected mnn or lighterglue)");
  }
  if (features_name != "xfeat") {
    return InvalidArgument(flags.flag + " lighterglue matches xfeat features only, not '" +
                           features_name + "'");
  }
  VLOC_ASSIGN_OR_RETURN(const BackendType backend, ParseBackendType(flags.backend));
  BackendOptions backend_options;
  backend_options.num_threads = flags.threads;
  VLOC_ASSIGN_OR_RETURN(std::unique_ptr<LighterGlueMatcher> glue,
                        LighterGlueMatcher::CreateFromModelDir(LighterGlueOptions(), backend,
                                                               backend_options, flags.model_dir));
  std::shared_ptr<LighterGlueMatcher> shared(std::move(glue));
  return PairMatcherFunction([shared, last_inference_ms](const FeatureSet& a, cv::Size size_a,
                                                         const FeatureSet& b, cv::Size size_b) {
    Result<std::vector<Match>> matches = shared->MatchPair(a, size_a, b, size_b);
    if (last_inference_ms != nullptr) *last_inference_ms = shared->last_inference_ms();
    return matches;
  });
}

}  // namespace vloc::apps
