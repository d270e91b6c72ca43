// vloc features bench: latency of the learned extractors, stage by stage.
//
//   vloc features bench --model NAME [--backend ort|opencv] [--size WxH] [--threads T] [--runs N]
//                       [--warmup N] [--max-keypoints N] [--image FILE] [--model-dir DIR]
//                       [--json FILE] [--all]
//
// One line per (model, backend, size): median [min, max] of inference, decode (raw outputs to the
// unified maps), selection, description and total (preprocess + all stages), in ms, and the number
// of keypoints. --all runs every model on every backend at 512x512 and 640x480 and reports
// combinations that cannot run (missing model, backend not built, engine refusal) as unsupported.
// The input is --image resized to the size, else a deterministic synthetic texture.
// --model lighterglue (also in --all) times the LighterGlue matcher on XFeat features of the image
// and of a copy rotated by 5 degrees: inference is the network run, total the whole MatchPair
// call, keypoints the features per image.
//
// JSON (--json): a list of objects {model, backend, width, height, threads, runs, keypoints,
//   status ("ok" | "unsupported"), reason (when unsupported), and for each of preprocess_ms,
//   inference_ms, decode_ms, selection_ms, description_ms, total_ms, post_inference_ms:
//   {median, min, max}}.

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "features_command.h"
#include "flag_parsing.h"
#include "vloc/dataset/image_file.h"
#include "vloc/features/model_registry.h"
#include "vloc/matching/lighterglue_matcher.h"
#include "vloc/util/file.h"
#include "vloc/util/timer.h"

namespace vloc::apps {
namespace {

struct BenchFlags {
  std::string model = "xfeat";
  std::string backend = "ort";
  std::string size = "640x480";
  int threads = 2;
  int runs = 20;
  int warmup = 2;
  int max_keypoints = 1000;
  std::string image_path;
  std::string model_dir;
  std::string json_path;
  bool all = false;
};

struct BenchCase {
  bool lighterglue = false;  // time the LighterGlue matcher instead of an extractor
  LearnedModel model = LearnedModel::kXFeat;
  BackendType backend = BackendType::kOnnxRuntime;
  cv::Size size;
};

struct BenchResult {
  BenchCase which;
  bool ok = false;
  std::string reason;
  int keypoints = 0;
  LatencySummary preprocess, inference, decode, selection, description, total, post;
};

// Blurred random rectangles and discs over noise: corners and blobs at many scales.
cv::Mat SyntheticTexture(cv::Size size) {
  std::mt19937 rng(7);
  cv::Mat image(size, CV_8UC3, cv::Scalar(110, 120, 130));
  std::uniform_int_distribution<int> ux(0, size.width - 1);
  std::uniform_int_distribution<int> uy(0, size.height - 1);
  std::uniform_int_distribution<int> ur(3, std::max(4, std::min(size.width, size.height) / 10));
  std::uniform_int_distribution<int> uc(0, 255);
  for (int i = 0; i < 400; ++i) {
    // Braces evaluate the draws in order (a call's arguments have none): the same image from
    // every compiler.
    const cv::Vec3i bgr{uc(rng), uc(rng), uc(rng)};
    const cv::Scalar color(bgr[0], bgr[1], bgr[2]);
    const cv::Point p{ux(rng), uy(rng)};
    if (i % 2 == 0) {
      cv::rectangle(image, p, p + cv::Point{ur(rng), ur(rng)}, color, cv::FILLED);
    } else {
      cv::circle(image, p, ur(rng), color, cv::FILLED, cv::LINE_AA);
    }
  }
  cv::Mat noise(size, CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(6));
  image += noise;
  cv::GaussianBlur(image, image, cv::Size(3, 3), 0.8);
  return image;
}

BenchResult RunCase(const BenchCase& which, const cv::Mat& image, const BenchFlags& flags) {
  BenchResult result;
  result.which = which;
  LearnedExtractorOptions options;
  options.model = which.model;
  options.selection.max_keypoints = flags.max_keypoints;
  BackendOptions backend_options;
  backend_options.num_threads = flags.threads;
  auto extractor = CreateLearnedExtractor(options, which.backend, backend_options, flags.model_dir);
  if (!extractor.ok()) {
    result.reason = extractor.status().ToString();
    return result;
  }
  std::vector<double> pre, inf, dec, sel, des, tot, post;
  FeatureSet features;
  for (int i = 0; i < flags.warmup + flags.runs; ++i) {
    const Status status = (*extractor)->Extract(image, cv::Mat(), &features);
    if (!status.ok()) {
      result.reason = status.ToString();
      return result;
    }
    if (i < flags.warmup) continue;
    const ExtractionTimings& t = (*extractor)->last_timings();
    pre.push_back(t.preprocess_ms);
    inf.push_back(t.inference_ms);
    dec.push_back(t.decode_ms);
    sel.push_back(t.selection_ms);
    des.push_back(t.description_ms);
    tot.push_back(t.total_ms);
    post.push_back(t.total_ms - t.inference_ms);
  }
  result.ok = true;
  result.keypoints = static_cast<int>(features.size());
  result.preprocess = Summarize(pre);
  result.inference = Summarize(inf);
  result.decode = Summarize(dec);
  result.selection = Summarize(sel);
  result.description = Summarize(des);
  result.total = Summarize(tot);
  result.post = Summarize(post);
  return result;
}

// LighterGlue on XFeat features of `image` and of the image rotated by 5 degrees.
BenchResult RunGlueCase(const BenchCase& which, const cv::Mat& image, const BenchFlags& flags) {
  BenchResult result;
  result.which = which;
  BackendOptions backend_options;
  backend_options.num_threads = flags.threads;
  auto glue = LighterGlueMatcher::CreateFromModelDir(LighterGlueOptions(), which.backend,
                                                     backend_options, flags.model_dir);
  if (!glue.ok()) {
    result.reason = glue.status().ToString();
    return result;
  }
  LearnedExtractorOptions options;
  options.selection.max_keypoints = flags.max_keypoints;
  auto extractor = CreateLearnedExtractor(options, BackendType::kOnnxRuntime, backend_options,
                                          flags.model_dir);
  if (!extractor.ok()) {
    result.reason = extractor.status().ToString();
    return result;
  }
  cv::Mat rotated;
  const cv::Point2f centre(0.5F * image.cols, 0.5F * image.rows);
  cv::warpAffine(image, rotated, cv::getRotationMatrix2D(centre, 5.0, 1.0), image.size(),
                 cv::INTER_LINEAR, cv::BORDER_REFLECT);
  auto a = (*extractor)->Extract(image);
  auto b = (*extractor)->Extract(rotated);
  if (!a.ok() || !b.ok()) {
    result.reason = (a.ok() ? b.status() : a.status()).ToString();
    return result;
  }
  std::vector<double> inf, tot;
  for (int i = 0; i < flags.warmup + flags.runs; ++i) {
    const Stopwatch watch;
    auto matches = (*glue)->MatchPair(*a, image.size(), *b, rotated.size());
    const double total_ms = watch.ElapsedMs();
    if (!matches.ok()) {
      result.reason = matches.status().ToString();
      return result;
    }
    if (i < flags.warmup) continue;
    inf.push_back((*glue)->last_inference_ms());
    tot.push_back(total_ms);
  }
  result.ok = true;
  result.keypoints = static_cast<int>(std::min(a->size(), b->size()));
  result.inference = Summarize(inf);
  result.total = Summarize(tot);
  std::vector<double> zeros(inf.size(), 0.0);
  result.preprocess = result.decode = result.selection = result.description = Summarize(zeros);
  std::vector<double> post;
  for (size_t i = 0; i < inf.size(); ++i) post.push_back(tot[i] - inf[i]);
  result.post = Summarize(post);
  return result;
}

const char* CaseName(const BenchCase& which) {
  return which.lighterglue ? "lighterglue" : LearnedModelName(which.model);
}

nlohmann::json SummaryJson(const LatencySummary& s) {
  return {{"median", s.median}, {"min", s.min}, {"max", s.max}};
}

nlohmann::json ResultJson(const BenchResult& r, const BenchFlags& flags) {
  nlohmann::json j = {{"model", CaseName(r.which)},
                      {"backend", BackendTypeName(r.which.backend)},
                      {"width", r.which.size.width},
                      {"height", r.which.size.height},
                      {"threads", flags.threads},
                      {"runs", flags.runs},
                      {"keypoints", r.keypoints},
                      {"status", r.ok ? "ok" : "unsupported"}};
  if (!r.ok) {
    j["reason"] = r.reason;
    return j;
  }
  j["preprocess_ms"] = SummaryJson(r.preprocess);
  j["inference_ms"] = SummaryJson(r.inference);
  j["decode_ms"] = SummaryJson(r.decode);
  j["selection_ms"] = SummaryJson(r.selection);
  j["description_ms"] = SummaryJson(r.description);
  j["total_ms"] = SummaryJson(r.total);
  j["post_inference_ms"] = SummaryJson(r.post);
  return j;
}

void PrintResult(const BenchResult& r) {
  std::printf("%-11s %-7s %4dx%-4d ", CaseName(r.which),
              BackendTypeName(r.which.backend), r.which.size.width, r.which.size.height);
  if (!r.ok) {
    std::printf("unsupported: %s\n", r.reason.c_str());
    return;
  }
  const auto cell = [](const LatencySummary& s) {
    std::printf(" %8.2f [%7.2f,%8.2f]", s.median, s.min, s.max);
  };
  std::printf("%5d", r.keypoints);
  cell(r.inference);
  std::printf(" %6.2f %6.2f %6.2f", r.decode.median, r.selection.median, r.description.median);
  cell(r.total);
  std::printf(" %6.2f\n", r.post.median);
}

Status RunBench(const BenchFlags& flags) {
  if (flags.runs < 1 || flags.warmup < 0) return InvalidArgument("--runs must be >= 1, --warmup >= 0");
  if (flags.threads < 1) return InvalidArgument("--threads must be >= 1");
  if (flags.max_keypoints < 1) return InvalidArgument("--max-keypoints must be >= 1");
  std::vector<BenchCase> cases;
  if (flags.all) {
    for (const LearnedModel model : AllLearnedModels()) {
      for (const BackendType backend : {BackendType::kOnnxRuntime, BackendType::kOpenCvDnn}) {
        for (const cv::Size size : {cv::Size(512, 512), cv::Size(640, 480)}) {
          cases.push_back({false, model, backend, size});
        }
      }
    }
    for (const BackendType backend : {BackendType::kOnnxRuntime, BackendType::kOpenCvDnn}) {
      for (const cv::Size size : {cv::Size(512, 512), cv::Size(640, 480)}) {
        cases.push_back({true, LearnedModel::kXFeat, backend, size});
      }
    }
  } else {
    const bool lighterglue = flags.model == "lighterglue";
    LearnedModel model = LearnedModel::kXFeat;
    if (!lighterglue) {
      VLOC_ASSIGN_OR_RETURN(model, ParseLearnedModel(flags.model));
    }
    VLOC_ASSIGN_OR_RETURN(const BackendType backend, ParseBackendType(flags.backend));
    VLOC_ASSIGN_OR_RETURN(const ImageSize parsed, ParseImageSize(flags.size, 16, 8192));
    const cv::Size size(parsed.width, parsed.height);
    cases.push_back({lighterglue, model, backend, size});
  }
  cv::Mat source;
  if (!flags.image_path.empty()) {
    VLOC_ASSIGN_OR_RETURN(source, ReadImageFile(flags.image_path, cv::IMREAD_COLOR));
  }
  std::printf("%d runs after %d warm-up, %d threads, up to %d keypoints; ms as median [min, max]\n",
              flags.runs, flags.warmup, flags.threads, flags.max_keypoints);
  std::printf("%-11s %-7s %-9s %5s %27s %6s %6s %6s %27s %6s\n", "model", "backend", "size", "kpts",
              "inference", "decode", "select", "descr", "total", "post");
  nlohmann::json all = nlohmann::json::array();
  bool any_ok = false;
  for (const BenchCase& which : cases) {
    cv::Mat image;
    if (source.empty()) {
      image = SyntheticTexture(which.size);
    } else {
      cv::resize(source, image, which.size, 0, 0, cv::INTER_AREA);
    }
    const BenchResult result =
        which.lighterglue ? RunGlueCase(which, image, flags) : RunCase(which, image, flags);
    PrintResult(result);
    std::fflush(stdout);
    any_ok = any_ok || result.ok;
    all.push_back(ResultJson(result, flags));
    if (!flags.all && !result.ok) return InvalidArgument(result.reason);
  }
  if (!flags.json_path.empty()) {
    VLOC_RETURN_IF_ERROR(WriteFileAtomically(flags.json_path, all.dump(2) + "\n"));
  }
  if (!any_ok) return NotFound("no model/backend combination could run");
  return Status::Ok();
}

}  // namespace

void RegisterFeaturesBenchCommand(CLI::App& features_group, CommandTable& table) {
  auto flags = std::make_shared<BenchFlags>();
  CLI::App* cmd = table.Add(features_group, "bench",
                            "Time the learned extractors: inference, decode, selection, description",
                            [flags]() { return RunBench(*flags); });
  cmd->add_option("--model", flags->model,
                  "xfeat, superpoint, alike_t, disk, d2net, or lighterglue (the matcher)")
      ->capture_default_str();
  cmd->add_option("--backend", flags->backend, "ort or opencv")->capture_default_str();
  cmd->add_option("--size", flags->size, "Input size WxH")->capture_default_str();
  cmd->add_option("--threads", flags->threads, "Inference threads")->capture_default_str();
  cmd->add_option("--runs", flags->runs, "Timed runs")->capture_default_str();
  cmd->add_option("--warmup", flags->warmup, "Untimed runs first")->capture_default_str();
  cmd->add_option("--max-keypoints", flags->max_keypoints, "Keypoints per image")
      ->capture_default_str();
  cmd->add_option("--image", flags->image_path, "Input image (resized to --size)");
  cmd->add_option("--model-dir", flags->model_dir,
                  ModelDirHelp());
  cmd->add_option("--json", flags->json_path, "Write the results as JSON");
  cmd->add_flag("--all", flags->all, "Every model and backend at 512x512 and 640x480");
}

}  // namespace vloc::apps
