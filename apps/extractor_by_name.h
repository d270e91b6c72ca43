#pragma once

// The feature extractor a command-line flag names: "orb" (features/orb_extractor.h) or a learned
// model (features/model_registry.h), as one callable. Shared by the commands that take a
// --model / --features flag.

#include <functional>
#include <opencv2/core.hpp>
#include <string>

#include "vloc/features/types.h"
#include "vloc/util/status.h"

namespace vloc::apps {

using ExtractorFunction = std::function<Result<FeatureSet>(const cv::Mat& image)>;

struct ExtractorFlags {
  std::string name;              // orb | xfeat | superpoint | alike_t | disk | d2net
  std::string flag = "--model";  // the flag's name, for error messages
  std::string backend = "ort";   // learned models: ort | opencv
  std::string model_dir;         // learned models: empty = $VLOC_MODEL_DIR, else ../shared/models
  int max_keypoints = 1000;
};

// InvalidArgument for an unknown name or backend; the learned extractor's own Status when its
// model file is missing or invalid. The callable owns the extractor (copies share it).
Result<ExtractorFunction> MakeExtractorByName(const ExtractorFlags& flags);

}  // namespace vloc::apps
