#pragma once

// The feature extractor a command-line flag names: "orb" (features/orb_extractor.h) or a learned
// model (features/model_registry.h), as one callable; and the matcher a --matcher flag names:
// "mnn" (matching/descriptor_matcher.h: nearest neighbours, mutual check, ratio test) or
// "lighterglue" (matching/lighterglue_matcher.h, XFeat features only). Shared by the commands that
// take a --model / --features / --matcher flag.

#include <CLI/CLI.hpp>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vloc/features/types.h"
#include "vloc/matching/descriptor_matcher.h"
#include "vloc/util/status.h"

namespace vloc::apps {

using ExtractorFunction = std::function<Result<FeatureSet>(const cv::Mat& image)>;

struct ExtractorFlags {
  std::string name;              // orb | xfeat | superpoint | alike_t | disk | d2net
  std::string flag = "--model";  // the flag's name, for error messages
  std::string backend = "ort";   // learned models: ort | opencv
  std::string model_dir;         // learned models: empty = $VLOC_MODEL_DIR, else ../shared/models
  int max_keypoints = 1000;
  int threads = 2;               // learned models: inference threads
};

// InvalidArgument for an unknown name or backend; the learned extractor's own Status when its
// model file is missing or invalid. The callable owns the extractor (copies share it).
Result<ExtractorFunction> MakeExtractorByName(const ExtractorFlags& flags);

// Registers the extractor's flags on `command`, bound to *flags: flags->flag (the name, described
// by `names_help`), --max-keypoints, --model-dir, --backend and --threads.
void AddExtractorOptions(CLI::App* command, ExtractorFlags* flags, const std::string& names_help);

// A colour image from disk: NotFound when the file is missing, DataLoss when it does not decode.
Result<cv::Mat> ReadColorImage(const std::string& path);

// Matches features of image a (size_a pixels) to those of image b: Match::query indexes a.
using PairMatcherFunction = std::function<Result<std::vector<Match>>(
    const FeatureSet& a, cv::Size size_a, const FeatureSet& b, cv::Size size_b)>;

struct MatcherFlags {
  std::string name = "mnn";        // mnn | lighterglue
  std::string flag = "--matcher";  // the flag's name, for error messages
  DescriptorMatchOptions mnn;      // mnn: ratio and mutual check
  std::string backend = "ort";     // lighterglue: ort (OpenCV DNN cannot run it)
  std::string model_dir;           // lighterglue: as ExtractorFlags::model_dir
  int threads = 2;
};

// `features_name` is the extractor's name (LighterGlue needs "xfeat"). InvalidArgument for an
// unknown matcher or a LighterGlue on other features; the LighterGlue loader's Status otherwise.
// The callable owns the matcher (copies share it); `last_inference_ms`, if given, receives the
// LighterGlue network time of each call (0 for mnn) and must outlive the callable.
// Matcher flags named `name` that run LighterGlue as `extractor` runs its model (backend, model
// folder, threads).
MatcherFlags MatcherFlagsFor(const ExtractorFlags& extractor, const std::string& name);

Result<PairMatcherFunction> MakeMatcherByName(const MatcherFlags& flags,
                                              const std::string& features_name,
                                              double* last_inference_ms = nullptr);

}  // namespace vloc::apps
