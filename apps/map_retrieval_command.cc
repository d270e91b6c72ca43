// vloc map eval-retrieval: how often the map's global descriptor retrieves the right place.
//
//   vloc map eval-retrieval --map MAP --sequence DIR [--step 5] [--k 1,5,10]
//                           [--max-distance 5] [--max-angle 30] [--json FILE]
//                           [--features NAME] [--max-keypoints N] [--model-dir D] [--backend B]
//                           [--threads T]
//                           [--retrain SPEC,... --map-sequence DIR2]
//
// For every step-th frame of DIR that has a ground-truth pose (world_from_cam; the map's frame
// must be that world frame, as for the test world's sessions), the map's feature is extracted
// from the left / colour image, the global descriptor computed with the map's model
// (map/global_descriptor.h) and the top keyframes retrieved (MapIndex::Retrieve). A retrieved
// keyframe is correct when its centre lies within --max-distance metres of the query's and its
// orientation within --max-angle degrees. Printed: recall@k (a correct keyframe among the first
// k) for each k, the share of queries for which any map keyframe is correct (the bound), and the
// time per query of the descriptor and of the retrieval.
//
// --retrain compares descriptor settings without rebuilding the map: the map keyframes' images
// are found in DIR2 (the sequence the map was built from, by timestamp), their features
// extracted again, and for each SPEC a model trained and the keyframes described with it. SPEC
// is `mean`, `map` (the map's own model) or
// `vlad:CLUSTERS:DIMS[:SHRINKAGE[:ASSIGNMENTS[:POWER[:rn]]]]` (GlobalDescriptorOptions; `rn`
// normalises the residuals).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "command_table.h"
#include "extractor_by_name.h"
#include "vloc/dataset/open_sequence.h"
#include "vloc/map/global_descriptor.h"
#include "vloc/map/map_index.h"
#include "vloc/map/map_io.h"
#include "vloc/util/file.h"
#include "vloc/util/progress.h"
#include "vloc/util/timer.h"

namespace vloc::apps {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

struct RetrievalFlags {
  std::string map;
  std::string sequence;
  int step = 5;
  std::string k = "1,5,10";
  double max_distance_m = 5.0;
  double max_angle_deg = 30.0;
  std::string json;
  std::string retrain;
  std::string map_sequence;
  GlobalDescriptorOptions training;  // k-means iterations, sample size and seed of --retrain
  ExtractorFlags features;
};

Result<std::vector<int>> ParseList(const std::string& text, const std::string& flag) {
  std::vector<int> values;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    char* end = nullptr;
    const long value = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || value < 1 || value > 10000) {
      return InvalidArgument(flag + ": expected positive integers separated by commas, not '" +
                             text + "'");
    }
    values.push_back(static_cast<int>(value));
  }
  if (values.empty()) return InvalidArgument(flag + ": empty list");
  std::sort(values.begin(), values.end());
  return values;
}

// One descriptor setting to evaluate: a model and the keyframe descriptors made with it.
struct Variant {
  std::string name;
  GlobalDescriptorModel model;
  PriorMap map;  // the map's keyframes with this variant's global descriptors
};

Result<GlobalDescriptorOptions> ParseSpec(const std::string& spec,
                                          const GlobalDescriptorOptions& training) {
  GlobalDescriptorOptions options;
  options.kmeans_iterations = training.kmeans_iterations;
  options.max_training_descriptors = training.max_training_descriptors;
  options.seed = training.seed;
  if (spec == "mean") {
    options.method = GlobalDescriptorMethod::kMean;
    return options;
  }
  std::vector<std::string> parts;
  std::stringstream stream(spec);
  std::string part;
  while (std::getline(stream, part, ':')) parts.push_back(part);
  const auto bad = [&spec] {
    return InvalidArgument(
        "--retrain: '" + spec +
        "' is not mean, map or vlad:CLUSTERS:DIMS[:SHRINKAGE[:ASSIGNMENTS[:POWER[:rn]]]]");
  };
  if (parts.size() < 3 || parts.size() > 7 || parts[0] != "vlad") return bad();
  try {
    options.clusters = std::stoi(parts[1]);
    options.output_dims = std::stoi(parts[2]);
    if (parts.size() >= 4) options.whitening_shrinkage = std::stod(parts[3]);
    if (parts.size() >= 5) options.assignments = std::stoi(parts[4]);
    if (parts.size() >= 6) options.power = std::stod(parts[5]);
    if (parts.size() == 7) options.normalize_residuals = parts[6] == "rn";
  } catch (const std::exception&) {
    return bad();
  }
  VLOC_RETURN_IF_ERROR(options.Validate().WithContext("--retrain " + spec));
  return options;
}

// A copy of `map` whose keyframes carry the descriptors `model` gives their local descriptors.
Result<PriorMap> Redescribe(const PriorMap& map, const std::vector<cv::Mat>& keyframe_descriptors,
                            const GlobalDescriptorModel& model) {
  PriorMap out(map.metadata());
  for (size_t i = 0; i < map.keyframes().size(); ++i) {
    MapKeyframe keyframe = map.keyframes()[i];
    keyframe.global_descriptor =
        ComputeGlobalDescriptor(model, keyframe_descriptors[i], map.metadata().descriptor_type);
    VLOC_RETURN_IF_ERROR(out.AddKeyframe(std::move(keyframe)));
  }
  out.SetGlobalDescriptorModel(model);
  return out;
}

// The variants --retrain names, with the map keyframes' features extracted from the sequence.
Result<std::vector<Variant>> MakeVariants(const RetrievalFlags& flags, const PriorMap& map,
                                          const ExtractorFunction& extract) {
  std::vector<Variant> variants;
  if (flags.retrain.empty()) {
    variants.push_back({"map", map.global_descriptor_model(), PriorMap()});
    return variants;
  }
  if (flags.map_sequence.empty()) {
    return InvalidArgument("--retrain needs --map-sequence (the sequence the map was built from)");
  }
  VLOC_ASSIGN_OR_RETURN(const Sequence sequence, OpenSequence(flags.map_sequence));
  std::vector<cv::Mat> descriptors;
  ProgressBar progress("map keyframes", static_cast<long long>(map.keyframes().size()));
  for (const MapKeyframe& keyframe : map.keyframes()) {
    size_t best = 0;
    for (size_t i = 1; i < sequence.size(); ++i) {
      if (std::abs(sequence.timestamp_s(i) - keyframe.timestamp_s) <
          std::abs(sequence.timestamp_s(best) - keyframe.timestamp_s)) {
        best = i;
      }
    }
    if (sequence.size() == 0 ||
        std::abs(sequence.timestamp_s(best) - keyframe.timestamp_s) > 1e-3) {
      return InvalidArgument(flags.map_sequence + ": no frame at the time of map keyframe " +
                             std::to_string(keyframe.id.value) + " (not the map's sequence?)");
    }
    VLOC_ASSIGN_OR_RETURN(const Frame frame, sequence.LoadFrame(best));
    VLOC_ASSIGN_OR_RETURN(const FeatureSet features, extract(frame.left));
    descriptors.push_back(features.descriptors);
    progress.Update(static_cast<long long>(descriptors.size()));
  }
  progress.Finish();
  std::stringstream stream(flags.retrain);
  std::string spec;
  while (std::getline(stream, spec, ',')) {
    GlobalDescriptorModel model;
    if (spec == "map") {
      model = map.global_descriptor_model();
    } else {
      VLOC_ASSIGN_OR_RETURN(const GlobalDescriptorOptions options, ParseSpec(spec, flags.training));
      Stopwatch training;
      VLOC_ASSIGN_OR_RETURN(
          model, TrainGlobalDescriptorModel(descriptors, map.metadata().descriptor_type, options));
      std::printf("%s: trained on %zu keyframes in %.0f ms\n", spec.c_str(), descriptors.size(),
                  training.ElapsedMs());
    }
    VLOC_ASSIGN_OR_RETURN(PriorMap described, Redescribe(map, descriptors, model));
    variants.push_back({spec, std::move(model), std::move(described)});
  }
  return variants;
}

double AngleDeg(const Rigid3d& a_from_cam, const Rigid3d& b_from_cam) {
  return a_from_cam.rotation.angularDistance(b_from_cam.rotation) * kRadToDeg;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

Status RunEvalRetrieval(RetrievalFlags flags) {
  if (flags.step < 1) return InvalidArgument("--step must be >= 1");
  if (!(flags.max_distance_m > 0) || !(flags.max_angle_deg > 0)) {
    return InvalidArgument("--max-distance and --max-angle must be > 0");
  }
  VLOC_ASSIGN_OR_RETURN(const std::vector<int> ks, ParseList(flags.k, "--k"));
  VLOC_ASSIGN_OR_RETURN(const PriorMap map, LoadMap(flags.map));
  if (map.keyframes().empty()) return InvalidArgument(flags.map + ": the map has no keyframes");
  const std::string& map_feature = map.metadata().feature_model;
  if (flags.features.name.empty()) flags.features.name = map_feature;
  if (flags.features.name != map_feature) {
    return InvalidArgument(flags.map + ": the map holds " + map_feature + " features, not " +
                           flags.features.name + " (--features)");
  }
  VLOC_ASSIGN_OR_RETURN(const Sequence sequence, OpenSequence(flags.sequence));
  VLOC_ASSIGN_OR_RETURN(const ExtractorFunction extract, MakeExtractorByName(flags.features));
  VLOC_ASSIGN_OR_RETURN(std::vector<Variant> variants, MakeVariants(flags, map, extract));

  std::vector<std::unique_ptr<MapIndex>> indices;
  for (const Variant& v : variants) {
    indices.push_back(std::make_unique<MapIndex>(v.map.keyframes().empty() ? map : v.map));
  }
  std::vector<Rigid3d> map_from_keyframe;
  for (const MapKeyframe& k : map.keyframes())
    map_from_keyframe.push_back(k.cam_from_map.Inverse());
  const auto correct = [&](const Rigid3d& map_from_query, size_t keyframe) {
    return (map_from_keyframe[keyframe].translation - map_from_query.translation).norm() <=
               flags.max_distance_m &&
           AngleDeg(map_from_keyframe[keyframe], map_from_query) <= flags.max_angle_deg;
  };
  std::unordered_map<MapKeyframeId, size_t> keyframe_index;
  for (size_t i = 0; i < map.keyframes().size(); ++i) keyframe_index[map.keyframes()[i].id] = i;

  const size_t k_max = static_cast<size_t>(ks.back());
  std::vector<std::vector<int>> hits(variants.size(), std::vector<int>(ks.size(), 0));
  std::vector<std::vector<double>> describe_ms(variants.size());
  std::vector<std::vector<double>> retrieve_ms(variants.size());
  std::vector<nlohmann::json> per_query(variants.size(), nlohmann::json::array());
  int queries = 0;
  int reachable = 0;
  std::vector<double> extract_ms;
  std::vector<size_t> frames;
  for (size_t i = 0; i < sequence.size(); i += static_cast<size_t>(flags.step)) {
    if (sequence.ReferencePoseAt(i)) frames.push_back(i);
  }
  if (frames.empty()) {
    return InvalidArgument(flags.sequence + ": no frame with a ground-truth pose to query");
  }
  ProgressBar progress("queries", static_cast<long long>(frames.size()));
  for (const size_t i : frames) {
    const Rigid3d map_from_query = *sequence.ReferencePoseAt(i);
    VLOC_ASSIGN_OR_RETURN(const Frame frame, sequence.LoadFrame(i));
    Stopwatch extract_clock;
    VLOC_ASSIGN_OR_RETURN(const FeatureSet features, extract(frame.left));
    extract_ms.push_back(extract_clock.ElapsedMs());
    ++queries;
    bool any = false;
    for (size_t k = 0; k < map.keyframes().size(); ++k) any = any || correct(map_from_query, k);
    reachable += any ? 1 : 0;
    for (size_t v = 0; v < variants.size(); ++v) {
      Stopwatch describe_clock;
      const std::vector<float> query = ComputeGlobalDescriptor(
          variants[v].model, features.descriptors, map.metadata().descriptor_type);
      describe_ms[v].push_back(describe_clock.ElapsedMs());
      Stopwatch retrieve_clock;
      const std::vector<RetrievedKeyframe> retrieved = indices[v]->Retrieve(query, k_max);
      retrieve_ms[v].push_back(retrieve_clock.ElapsedMs());
      int first_correct = -1;  // rank, from 1
      nlohmann::json ids = nlohmann::json::array();
      for (size_t r = 0; r < retrieved.size(); ++r) {
        const size_t k = keyframe_index.at(retrieved[r].id);
        ids.push_back(retrieved[r].id.value);
        if (first_correct < 0 && correct(map_from_query, k))
          first_correct = static_cast<int>(r) + 1;
      }
      for (size_t j = 0; j < ks.size(); ++j) {
        if (first_correct > 0 && first_correct <= ks[j]) ++hits[v][j];
      }
      per_query[v].push_back(
          {{"frame", i}, {"first_correct_rank", first_correct}, {"retrieved", ids}});
    }
    progress.Update(queries);
  }
  progress.Finish();

  std::printf(
      "%s against %s: %d queries (every %d frames), correct within %.1f m and %.0f deg; "
      "a correct keyframe exists for %.1f %%; extraction %.1f ms per query\n",
      sequence.info().name.c_str(), flags.map.c_str(), queries, flags.step, flags.max_distance_m,
      flags.max_angle_deg, 100.0 * reachable / queries, Median(extract_ms));
  nlohmann::json out;
  out["map"] = flags.map;
  out["sequence"] = flags.sequence;
  out["queries"] = queries;
  out["step"] = flags.step;
  out["max_distance_m"] = flags.max_distance_m;
  out["max_angle_deg"] = flags.max_angle_deg;
  out["reachable"] = static_cast<double>(reachable) / queries;
  out["extract_ms_median"] = Median(extract_ms);
  out["variants"] = nlohmann::json::array();
  for (size_t v = 0; v < variants.size(); ++v) {
    const GlobalDescriptorModel& model = variants[v].model;
    std::string line = "  " + variants[v].name + " (" +
                       (model.empty() ? std::string("mean")
                                      : "vlad K=" + std::to_string(model.clusters()) + " -> " +
                                            std::to_string(model.output_dim())) +
                       "):";
    nlohmann::json recall;
    for (size_t j = 0; j < ks.size(); ++j) {
      const double r = static_cast<double>(hits[v][j]) / queries;
      recall[std::to_string(ks[j])] = r;
      char cell[64];
      std::snprintf(cell, sizeof(cell), " R@%d %.1f %%", ks[j], 100.0 * r);
      line += cell;
    }
    char times[96];
    std::snprintf(times, sizeof(times), "  (describe %.2f ms, retrieve %.3f ms)",
                  Median(describe_ms[v]), Median(retrieve_ms[v]));
    std::printf("%s%s\n", line.c_str(), times);
    out["variants"].push_back({{"name", variants[v].name},
                               {"method", model.empty() ? "mean" : "vlad"},
                               {"clusters", model.clusters()},
                               {"dims", model.output_dim()},
                               {"recall", recall},
                               {"describe_ms_median", Median(describe_ms[v])},
                               {"retrieve_ms_median", Median(retrieve_ms[v])},
                               {"queries", per_query[v]}});
  }
  if (!flags.json.empty())
    VLOC_RETURN_IF_ERROR(WriteFileAtomically(flags.json, out.dump(1) + "\n"));
  return Status::Ok();
}

}  // namespace

void RegisterMapRetrievalCommand(CLI::App& map_group, CommandTable& table) {
  auto flags = std::make_shared<RetrievalFlags>();
  flags->features.name = "";  // the map's feature by default
  flags->features.flag = "--features";
  CLI::App* c =
      table.Add(map_group, "eval-retrieval",
                "Recall@k of global-descriptor retrieval against a sequence's ground truth",
                [flags] { return RunEvalRetrieval(*flags); });
  c->add_option("--map", flags->map, "Map file (.vmap)")->required();
  c->add_option("--sequence", flags->sequence, "Query sequence with ground truth in the map frame")
      ->required();
  c->add_option("--step", flags->step, "Query every N-th frame (default 5)");
  c->add_option("--k", flags->k, "Recall cut-offs, comma-separated (default 1,5,10)");
  c->add_option("--max-distance", flags->max_distance_m,
                "A keyframe is correct within this many metres (default 5)");
  c->add_option("--max-angle", flags->max_angle_deg, "... and this many degrees (default 30)");
  c->add_option("--json", flags->json, "Write the recalls and every query's ranks as JSON");
  c->add_option("--retrain", flags->retrain,
                "Compare settings, comma-separated: mean | map | "
                "vlad:CLUSTERS:DIMS[:SHRINKAGE[:ASSIGNMENTS[:POWER[:rn]]]]");
  c->add_option("--kmeans-iterations", flags->training.kmeans_iterations,
                "With --retrain: k-means iterations (default 20)");
  c->add_option("--max-training-descriptors", flags->training.max_training_descriptors,
                "With --retrain: descriptors k-means runs on (default 60000)");
  c->add_option("--seed", flags->training.seed, "With --retrain: the k-means seed (default 1)");
  c->add_option("--map-sequence", flags->map_sequence,
                "With --retrain: the sequence the map was built from");
  AddExtractorOptions(c, &flags->features, "the map's feature (default: the one the map holds)");
}

}  // namespace vloc::apps
