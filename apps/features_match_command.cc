// vloc features match: extract features in two images, match them and draw the matches.
//
//   vloc features match IMG1 IMG2 --model NAME --out match.png [--max-keypoints N]
//                       [--model-dir DIR] [--backend ort|opencv] [--threads T]
//                       [--matcher mnn|lighterglue] [--ratio R] [--no-mutual]
//
// NAME is `orb` (vloc's ORB extractor, Hamming distance) or a learned model (xfeat, superpoint,
// alike_t, disk, d2net; L2 distance of normalised descriptors). With --matcher mnn (default) the
// matches are mutual nearest neighbours passing the ratio test; with --matcher lighterglue (XFeat
// only, ONNX Runtime) LighterGlue's. A fundamental matrix fitted by RANSAC (3 px) splits them
// into inliers (green lines) and outliers (red). The PNG shows both images side by side under a
// title with the model, keypoint, match and inlier counts; one summary line goes to stdout.
// Errors (unreadable image, unknown model, missing model file, unwritable output) are one line
// naming the file.

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "extractor_by_name.h"
#include "features_command.h"
#include "vloc/matching/descriptor_matcher.h"
#include "vloc/util/file.h"

namespace vloc::apps {
namespace {

struct MatchFlags {
  std::string image1;
  std::string image2;
  ExtractorFlags extractor;  // name defaults to "orb" (set where the flags are registered)
  std::string out = "match.png";
  std::string matcher = "mnn";
  float ratio = 0.9F;
  bool no_mutual = false;
};

// Inlier flags of the matches under a RANSAC fundamental matrix; all false below 8 matches.
std::vector<bool> FundamentalInliers(const FeatureSet& a, const FeatureSet& b,
                                     const std::vector<Match>& matches) {
  std::vector<bool> inlier(matches.size(), false);
  if (matches.size() < 8) return inlier;
  std::vector<cv::Point2f> pa;
  std::vector<cv::Point2f> pb;
  for (const Match& m : matches) {
    pa.emplace_back(a.keypoints[m.query].x, a.keypoints[m.query].y);
    pb.emplace_back(b.keypoints[m.train].x, b.keypoints[m.train].y);
  }
  cv::Mat mask;
  const cv::Mat f = cv::findFundamentalMat(pa, pb, cv::FM_RANSAC, 3.0, 0.999, mask);
  if (f.empty() || mask.empty()) return inlier;
  for (size_t i = 0; i < matches.size(); ++i) inlier[i] = mask.at<uchar>(static_cast<int>(i)) != 0;
  return inlier;
}

// Both images side by side at a common height of at least 480 px, under a title strip.
cv::Mat DrawMatchImage(const cv::Mat& image1, const cv::Mat& image2, const FeatureSet& f1,
                       const FeatureSet& f2, const std::vector<Match>& matches,
                       const std::vector<bool>& inlier, const std::string& title) {
  const int height = std::max({480, image1.rows, image2.rows});
  const double s1 = double(height) / image1.rows;
  const double s2 = double(height) / image2.rows;
  cv::Mat left;
  cv::Mat right;
  cv::resize(image1, left, cv::Size(cvRound(image1.cols * s1), height));
  cv::resize(image2, right, cv::Size(cvRound(image2.cols * s2), height));
  constexpr int kTitleHeight = 40;
  cv::Mat canvas(height + kTitleHeight, left.cols + right.cols, CV_8UC3, cv::Scalar(32, 32, 32));
  left.copyTo(canvas(cv::Rect(0, kTitleHeight, left.cols, height)));
  right.copyTo(canvas(cv::Rect(left.cols, kTitleHeight, right.cols, height)));
  // Keypoints as small dots; matched ones drawn over them with the lines.
  const auto to_canvas1 = [&](const Keypoint& kp) {
    return cv::Point2d((kp.x + 0.5) * s1 - 0.5, (kp.y + 0.5) * s1 - 0.5 + kTitleHeight);
  };
  const auto to_canvas2 = [&](const Keypoint& kp) {
    return cv::Point2d((kp.x + 0.5) * s2 - 0.5 + left.cols, (kp.y + 0.5) * s2 - 0.5 + kTitleHeight);
  };
  constexpr int kShift = 4;  // sub-pixel drawing
  const auto fixed = [](const cv::Point2d& p) {
    return cv::Point(cvRound(p.x * (1 << kShift)), cvRound(p.y * (1 << kShift)));
  };
  for (const Keypoint& kp : f1.keypoints) {
    cv::circle(canvas, fixed(to_canvas1(kp)), 2 << kShift, cv::Scalar(255, 200, 0), 1,
               cv::LINE_AA, kShift);
  }
  for (const Keypoint& kp : f2.keypoints) {
    cv::circle(canvas, fixed(to_canvas2(kp)), 2 << kShift, cv::Scalar(255, 200, 0), 1,
               cv::LINE_AA, kShift);
  }
  // Outliers first, thin, so that the inliers stay visible on top.
  for (const bool draw_inliers : {false, true}) {
    for (size_t i = 0; i < matches.size(); ++i) {
      if (inlier[i] != draw_inliers) continue;
      const cv::Scalar color = draw_inliers ? cv::Scalar(60, 220, 60) : cv::Scalar(60, 60, 230);
      const cv::Point p1 = fixed(to_canvas1(f1.keypoints[matches[i].query]));
      const cv::Point p2 = fixed(to_canvas2(f2.keypoints[matches[i].train]));
      cv::line(canvas, p1, p2, color, draw_inliers ? 2 : 1, cv::LINE_AA, kShift);
      cv::circle(canvas, p1, 3 << kShift, color, 1, cv::LINE_AA, kShift);
      cv::circle(canvas, p2, 3 << kShift, color, 1, cv::LINE_AA, kShift);
    }
  }
  double font_scale = 0.7;
  int baseline = 0;
  while (font_scale > 0.3 &&
         cv::getTextSize(title, cv::FONT_HERSHEY_SIMPLEX, font_scale, 1, &baseline).width >
             canvas.cols - 20) {
    font_scale -= 0.05;
  }
  cv::putText(canvas, title, cv::Point(10, 27), cv::FONT_HERSHEY_SIMPLEX, font_scale,
              cv::Scalar(240, 240, 240), 1, cv::LINE_AA);
  return canvas;
}

Status RunMatch(const MatchFlags& flags) {
  VLOC_ASSIGN_OR_RETURN(const ExtractorFunction extract, MakeExtractorByName(flags.extractor));
  MatcherFlags matcher_flags = MatcherFlagsFor(flags.extractor, flags.matcher);
  matcher_flags.mnn.ratio = flags.ratio;
  matcher_flags.mnn.mutual = !flags.no_mutual;
  VLOC_ASSIGN_OR_RETURN(const PairMatcherFunction match,
                        MakeMatcherByName(matcher_flags, flags.extractor.name));
  VLOC_ASSIGN_OR_RETURN(const cv::Mat image1, ReadColorImage(flags.image1));
  VLOC_ASSIGN_OR_RETURN(const cv::Mat image2, ReadColorImage(flags.image2));
  Result<FeatureSet> f1 = extract(image1);
  if (!f1.ok()) return f1.status().WithContext(flags.image1);
  Result<FeatureSet> f2 = extract(image2);
  if (!f2.ok()) return f2.status().WithContext(flags.image2);

  VLOC_ASSIGN_OR_RETURN(const std::vector<Match> matches,
                        match(*f1, image1.size(), *f2, image2.size()));
  const std::vector<bool> inlier = FundamentalInliers(*f1, *f2, matches);
  const auto num_inliers = std::count(inlier.begin(), inlier.end(), true);

  char how[64];
  if (flags.matcher == "mnn") {
    std::snprintf(how, sizeof(how), "mutual%s, ratio %.2f", flags.no_mutual ? " off" : "",
                  flags.ratio);
  } else {
    std::snprintf(how, sizeof(how), "%s", flags.matcher.c_str());
  }
  char title[256];
  std::snprintf(title, sizeof(title),
                "%s | keypoints %zu / %zu | matches %zu (%s) | F-RANSAC inliers %ld (green)",
                flags.extractor.name.c_str(), f1->size(), f2->size(), matches.size(), how,
                static_cast<long>(num_inliers));
  const cv::Mat canvas = DrawMatchImage(image1, image2, *f1, *f2, matches, inlier, title);
  bool written = false;
  try {
    written = cv::imwrite(flags.out, canvas);
  } catch (const cv::Exception& e) {
    return InvalidArgument(flags.out + ": cannot write image: " + e.what());
  }
  if (!written) return InvalidArgument(flags.out + ": cannot write image");
  std::printf("%s -> %s: %s\n", flags.image1.c_str(), flags.out.c_str(), title);
  return Status::Ok();
}

}  // namespace

void RegisterFeaturesMatchCommand(CLI::App& features_group, CommandTable& table) {
  auto flags = std::make_shared<MatchFlags>();
  CLI::App* cmd = table.Add(features_group, "match",
                            "Match two images with ORB or a learned model and draw the matches",
                            [flags]() { return RunMatch(*flags); });
  cmd->add_option("image1", flags->image1, "First image")->required();
  cmd->add_option("image2", flags->image2, "Second image")->required();
  flags->extractor.name = "orb";
  AddExtractorOptions(cmd, &flags->extractor, "orb, xfeat, superpoint, alike_t, disk or d2net");
  cmd->add_option("--out", flags->out, "Output PNG")->capture_default_str();
  cmd->add_option("--matcher", flags->matcher, "mnn, or lighterglue (xfeat, ort only)")
      ->capture_default_str();
  cmd->add_option("--ratio", flags->ratio,
                  "mnn ratio test: best < ratio * second best (1: off)")
      ->capture_default_str();
  cmd->add_flag("--no-mutual", flags->no_mutual, "Keep matches that are not mutual");
}

}  // namespace vloc::apps
