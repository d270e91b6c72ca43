// vloc features eval-hpatches: repeatability and mean matching accuracy on one HPatches sequence.
//
//   vloc features eval-hpatches DIR [--model xfeat|superpoint|alike_t|disk|d2net|orb]
//                               [--backend ort|opencv] [--threads T] [--max-keypoints N]
//                               [--model-dir DIR] [--matcher mnn|lighterglue] [--json FILE]
//
// DIR holds 1.png .. 6.png and H_1_2 .. H_1_6 (H_1_k maps pixels of image 1 to image k). For each
// pair 1-k: keypoints of both images at full resolution, repeatability at 3 px, and MMA at 1, 3
// and 5 px of the matches (definitions in matching/homography_eval.h). --matcher mnn (default) is
// the HPatches protocol of D2-Net and XFeat: mutual nearest neighbours, no ratio test;
// lighterglue (xfeat only) uses LighterGlue's matches and also reports its latency.
// JSON: {model, backend, matcher, sequence, max_keypoints, pairs: [{pair, keypoints_1,
//   keypoints_k, repeatability_3px, matches, mma: {"1": x, "3": x, "5": x}, matcher_ms}],
//   mean: {repeatability_3px, matches, mma}}.

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "extractor_by_name.h"
#include "features_command.h"
#include "vloc/matching/homography_eval.h"
#include "vloc/util/file.h"

namespace vloc::apps {
namespace {

struct EvalFlags {
  std::string dir;
  ExtractorFlags extractor;  // name defaults to "xfeat" (set where the flags are registered)
  std::string matcher = "mnn";
  std::string json_path;
};

nlohmann::json MmaJson(const HomographyPairMetrics& m) {
  nlohmann::json j = nlohmann::json::object();
  for (size_t t = 0; t < m.thresholds_px.size(); ++t) {
    j[std::to_string(static_cast<int>(m.thresholds_px[t]))] = m.mma[t];
  }
  return j;
}

Status RunEval(const EvalFlags& flags) {
  const ExtractorFlags& extractor = flags.extractor;
  if (!IsDirectory(flags.dir)) return NotFound(flags.dir + ": not a folder");
  VLOC_ASSIGN_OR_RETURN(const ExtractorFunction extract, MakeExtractorByName(extractor));
  // The HPatches protocol (D2-Net, XFeat): mutual nearest neighbours, no ratio test.
  MatcherFlags matcher_flags = MatcherFlagsFor(extractor, flags.matcher);
  matcher_flags.mnn.ratio = 1.0F;
  matcher_flags.mnn.mutual = true;
  double matcher_ms = 0.0;
  VLOC_ASSIGN_OR_RETURN(const PairMatcherFunction match,
                        MakeMatcherByName(matcher_flags, extractor.name, &matcher_ms));
  VLOC_ASSIGN_OR_RETURN(const cv::Mat image1, ReadColorImage(JoinPath(flags.dir, "1.png")));
  VLOC_ASSIGN_OR_RETURN(const FeatureSet features1, extract(image1));
  const bool learned = extractor.name != "orb";
  std::printf("HPatches %s: %s%s%s, up to %d keypoints, %s\n",
              std::filesystem::path(flags.dir).filename().c_str(), extractor.name.c_str(),
              learned ? " on " : "", learned ? extractor.backend.c_str() : "", extractor.max_keypoints,
              flags.matcher == "mnn" ? "mutual nearest neighbours" : flags.matcher.c_str());
  std::printf("%-5s %6s %6s %8s %7s %7s %7s %7s %9s\n", "pair", "kp1", "kpk", "rep@3", "matches",
              "MMA@1", "MMA@3", "MMA@5", "match_ms");
  nlohmann::json pairs = nlohmann::json::array();
  HomographyPairMetrics sum;
  int num_pairs = 0;
  for (int k = 2; k <= 6; ++k) {
    const std::string h_path = JoinPath(flags.dir, "H_1_" + std::to_string(k));
    const std::string image_path = JoinPath(flags.dir, std::to_string(k) + ".png");
    if (!FileExists(h_path) && !FileExists(image_path)) continue;
    VLOC_ASSIGN_OR_RETURN(const cv::Matx33d k_from_1, ReadHomography(h_path));
    VLOC_ASSIGN_OR_RETURN(const cv::Mat image_k, ReadColorImage(image_path));
    VLOC_ASSIGN_OR_RETURN(const FeatureSet features_k, extract(image_k));
    VLOC_ASSIGN_OR_RETURN(const std::vector<Match> matches,
                          match(features1, image1.size(), features_k, image_k.size()));
    const HomographyPairMetrics m = EvaluateHomographyPair(
        features1, features_k, k_from_1, image1.size(), image_k.size(), matches);
    std::printf("1-%-3d %6d %6d %8.3f %7d %7.3f %7.3f %7.3f %9.2f\n", k, m.num_keypoints_a,
                m.num_keypoints_b, m.repeatability, m.num_matches, m.mma[0], m.mma[1], m.mma[2],
                matcher_ms);
    pairs.push_back({{"pair", "1-" + std::to_string(k)},
                     {"keypoints_1", m.num_keypoints_a},
                     {"keypoints_k", m.num_keypoints_b},
                     {"repeatability_3px", m.repeatability},
                     {"matches", m.num_matches},
                     {"mma", MmaJson(m)},
                     {"matcher_ms", matcher_ms}});
    if (num_pairs == 0) {
      sum = m;
    } else {
      sum.repeatability += m.repeatability;
      sum.num_matches += m.num_matches;
      for (size_t t = 0; t < sum.mma.size(); ++t) sum.mma[t] += m.mma[t];
    }
    ++num_pairs;
  }
  if (num_pairs == 0) return NotFound(flags.dir + ": no pairs (expected 2.png .. 6.png, H_1_k)");
  sum.repeatability /= num_pairs;
  for (double& v : sum.mma) v /= num_pairs;
  const double mean_matches = static_cast<double>(sum.num_matches) / num_pairs;
  std::printf("%-5s %6s %6s %8.3f %7.0f %7.3f %7.3f %7.3f\n", "mean", "", "", sum.repeatability,
              mean_matches, sum.mma[0], sum.mma[1], sum.mma[2]);
  if (!flags.json_path.empty()) {
    const nlohmann::json j = {
        {"model", extractor.name},
        {"backend", learned ? extractor.backend : "none"},
        {"matcher", flags.matcher},
        {"sequence", std::filesystem::path(flags.dir).filename().string()},
        {"max_keypoints", extractor.max_keypoints},
        {"pairs", pairs},
        {"mean",
         {{"repeatability_3px", sum.repeatability}, {"matches", mean_matches}, {"mma", MmaJson(sum)}}}};
    VLOC_RETURN_IF_ERROR(WriteFileAtomically(flags.json_path, j.dump(2) + "\n"));
  }
  return Status::Ok();
}

}  // namespace

void RegisterFeaturesEvalHpatchesCommand(CLI::App& features_group, CommandTable& table) {
  auto flags = std::make_shared<EvalFlags>();
  CLI::App* cmd = table.Add(features_group, "eval-hpatches",
                            "Repeatability and matching accuracy on an HPatches sequence",
                            [flags]() { return RunEval(*flags); });
  cmd->add_option("dir", flags->dir, "Sequence folder (1.png .. 6.png, H_1_2 .. H_1_6)")
      ->required();
  flags->extractor.name = "xfeat";
  AddExtractorOptions(cmd, &flags->extractor, "xfeat, superpoint, alike_t, disk, d2net or orb");
  cmd->add_option("--matcher", flags->matcher, "mnn (the protocol), or lighterglue (xfeat only)")
      ->capture_default_str();
  cmd->add_option("--json", flags->json_path, "Write the results as JSON");
}

}  // namespace vloc::apps
