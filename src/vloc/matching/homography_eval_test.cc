#include "vloc/matching/homography_eval.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <cstdio>
#include <random>

#include "vloc/features/model_registry.h"
#include "vloc/features/orb_extractor.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

// Mutual nearest neighbours without a ratio test: the HPatches MMA protocol.
std::vector<Match> MutualNearest(const FeatureSet& a, const FeatureSet& b) {
  DescriptorMatchOptions options;
  options.ratio = 1.0F;
  options.mutual = true;
  Result<std::vector<Match>> matches = MatchFeatures(a, b, options);
  EXPECT_TRUE(matches.ok()) << matches.status().ToString();
  return matches.ok() ? *matches : std::vector<Match>();
}

FeatureSet RandomFeatures(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(10.0F, 190.0F);
  FeatureSet f;
  f.descriptors.create(n, 8, CV_32F);
  cv::randn(f.descriptors, 0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    f.keypoints.push_back({u(rng), u(rng)});
    cv::normalize(f.descriptors.row(i), f.descriptors.row(i));
  }
  return f;
}

TEST(HomographyEvalTest, PerfectWarpGivesFullScoresAndShuffledMatchesFail) {
  const FeatureSet a = RandomFeatures(60, 1);
  // b = a translated by (5, -3) with the same descriptors in reverse order.
  const cv::Matx33d b_from_a(1, 0, 5, 0, 1, -3, 0, 0, 1);
  FeatureSet b;
  b.descriptors.create(a.descriptors.size(), CV_32F);
  for (int i = 59; i >= 0; --i) {
    b.keypoints.push_back({a.keypoints[i].x + 5.0F, a.keypoints[i].y - 3.0F});
    a.descriptors.row(i).copyTo(b.descriptors.row(59 - i));
  }
  const std::vector<Match> matches = MutualNearest(a, b);
  ASSERT_EQ(matches.size(), 60U);
  for (const Match& m : matches) EXPECT_EQ(m.train, 59 - m.query);
  const cv::Size size(200, 200);
  const HomographyPairMetrics m = EvaluateHomographyPair(a, b, b_from_a, size, size, matches);
  EXPECT_NEAR(m.repeatability, 1.0, 1e-12);
  ASSERT_EQ(m.mma.size(), 3U);
  for (const double v : m.mma) EXPECT_NEAR(v, 1.0, 1e-12);

  std::vector<Match> wrong;
  for (int i = 0; i < 60; ++i) wrong.push_back({i, i, 0.0F});  // wrong partners (b is reversed)
  const HomographyPairMetrics bad = EvaluateHomographyPair(a, b, b_from_a, size, size, wrong);
  EXPECT_LT(bad.mma[2], 0.1);
}

TEST(HomographyEvalTest, ReadHomographyReportsFileAndLine) {
  const std::string dir = testing::MakeTempDir("vloc_h_test");
  const std::string good = testing::WriteTextFile(dir, "H_good", "1 0 2\n0 1 3\n0 0 1\n");
  auto h = ReadHomography(good);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  EXPECT_EQ((*h)(0, 2), 2.0);
  const std::string bad = testing::WriteTextFile(dir, "H_bad", "1 0 2\n0 x 3\n0 0 1\n");
  auto failed = ReadHomography(bad);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.status().code(), StatusCode::kParseError);
  EXPECT_NE(failed.status().message().find("H_bad:2"), std::string::npos);
  EXPECT_FALSE(ReadHomography(testing::WriteTextFile(dir, "H_short", "1 0 0\n")).ok());
  EXPECT_EQ(ReadHomography(dir + "/absent").status().code(), StatusCode::kNotFound);
}

// Real data: learned features on HPatches v_churchill pair 1-k at half resolution (fast), with the
// homography conjugated by the scaling x' = (x + 0.5) / 2 - 0.5.
HomographyPairMetrics EvaluatePair(LearnedModel model, int k, int max_keypoints) {
  HomographyPairMetrics none;
  const std::string dir = testing::DataPath("hpatches_v_churchill");
  cv::Mat image1 = cv::imread(dir + "/1.png", cv::IMREAD_COLOR);
  cv::Mat image_k = cv::imread(dir + "/" + std::to_string(k) + ".png", cv::IMREAD_COLOR);
  cv::resize(image1, image1, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  cv::resize(image_k, image_k, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  auto full = ReadHomography(dir + "/H_1_" + std::to_string(k));
  EXPECT_TRUE(full.ok());
  if (!full.ok()) return none;
  const cv::Matx33d half(0.5, 0, -0.25, 0, 0.5, -0.25, 0, 0, 1);
  const Result<cv::Matx33d> h = cv::Matx33d(half * (*full) * half.inv());
  LearnedExtractorOptions options;
  options.model = model;
  options.selection.max_keypoints = max_keypoints;
  const BackendType backend = BackendAvailable(BackendType::kOnnxRuntime)
                                  ? BackendType::kOnnxRuntime
                                  : BackendType::kOpenCvDnn;
  auto extractor = CreateLearnedExtractor(options, backend, BackendOptions());
  EXPECT_TRUE(extractor.ok()) << extractor.status().ToString();
  if (!extractor.ok()) return none;
  auto a = (*extractor)->Extract(image1);
  auto b = (*extractor)->Extract(image_k);
  EXPECT_TRUE(a.ok() && b.ok());
  if (!a.ok() || !b.ok()) return none;
  const HomographyPairMetrics m = EvaluateHomographyPair(*a, *b, *h, image1.size(), image_k.size(),
                                                         MutualNearest(*a, *b));
  std::printf("%s 1-%d half resolution: repeatability %.3f, %d matches, MMA@1/3/5 %.3f %.3f %.3f\n",
              LearnedModelName(model), k, m.repeatability, m.num_matches, m.mma[0], m.mma[1],
              m.mma[2]);
  return m;
}

TEST(HomographyEvalTest, XFeatOnHpatchesPair) {
  VLOC_DATA_OR_SKIP(dir, "hpatches_v_churchill/H_1_3");
  VLOC_MODEL_OR_SKIP(model, "xfeat.onnx");
  const HomographyPairMetrics m = EvaluatePair(LearnedModel::kXFeat, 3, 1000);
  // Measured: repeatability 0.43, 448 matches, MMA@3 0.56; bounds leave room for backend noise.
  EXPECT_EQ(m.num_keypoints_a, 1000);
  EXPECT_GT(m.repeatability, 0.33);
  EXPECT_GT(m.num_matches, 300);
  ASSERT_EQ(m.mma.size(), 3U);
  EXPECT_GT(m.mma[1], 0.45);  // MMA@3
}

TEST(HomographyEvalTest, SuperPointOnHpatchesPair) {
  VLOC_DATA_OR_SKIP(dir, "hpatches_v_churchill/H_1_3");
  VLOC_MODEL_OR_SKIP(model, "superpoint.onnx");
  const HomographyPairMetrics m = EvaluatePair(LearnedModel::kSuperPoint, 3, 1000);
  // Measured: repeatability 0.65, MMA@3 0.77.
  EXPECT_GT(m.repeatability, 0.5);
  ASSERT_EQ(m.mma.size(), 3U);
  EXPECT_GT(m.mma[1], 0.65);
}

// The target on the hardest pair, 1-6 (strongest viewpoint change), at full resolution and
// 1000 keypoints with the HPatches protocol: the learned features beat ORB at 3 px. (On 1-5 XFeat
// at 1000 keypoints does not: measured 0.59 against ORB's 0.70; see the eval-hpatches report.)
double FullResolutionMma3(const std::string& name, int k) {
  const std::string dir = testing::DataPath("hpatches_v_churchill");
  const cv::Mat image1 = cv::imread(dir + "/1.png", cv::IMREAD_COLOR);
  const cv::Mat image_k = cv::imread(dir + "/" + std::to_string(k) + ".png", cv::IMREAD_COLOR);
  auto h = ReadHomography(dir + "/H_1_" + std::to_string(k));
  EXPECT_TRUE(h.ok() && !image1.empty() && !image_k.empty());
  if (!h.ok() || image1.empty() || image_k.empty()) return 0.0;
  Result<FeatureSet> a = FeatureSet();
  Result<FeatureSet> b = FeatureSet();
  if (name == "orb") {
    auto orb = OrbExtractor::Create(OrbExtractorOptions());
    EXPECT_TRUE(orb.ok());
    if (!orb.ok()) return 0.0;
    a = orb->Extract(image1);
    b = orb->Extract(image_k);
  } else {
    LearnedExtractorOptions options;
    options.model = *ParseLearnedModel(name);
    const BackendType backend = BackendAvailable(BackendType::kOnnxRuntime)
                                    ? BackendType::kOnnxRuntime
                                    : BackendType::kOpenCvDnn;
    auto extractor = CreateLearnedExtractor(options, backend, BackendOptions());
    EXPECT_TRUE(extractor.ok()) << extractor.status().ToString();
    if (!extractor.ok()) return 0.0;
    a = (*extractor)->Extract(image1);
    b = (*extractor)->Extract(image_k);
  }
  EXPECT_TRUE(a.ok() && b.ok());
  if (!a.ok() || !b.ok()) return 0.0;
  const HomographyPairMetrics m =
      EvaluateHomographyPair(*a, *b, *h, image1.size(), image_k.size(), MutualNearest(*a, *b));
  std::printf("%s 1-%d full resolution: %d matches, MMA@3 %.3f\n", name.c_str(), k,
              m.num_matches, m.mma[1]);
  return m.mma[1];
}

TEST(HomographyEvalTest, LearnedFeaturesBeatOrbOnTheHardestPair) {
  VLOC_DATA_OR_SKIP(dir, "hpatches_v_churchill/H_1_6");
  VLOC_MODEL_OR_SKIP(xfeat, "xfeat.onnx");
  VLOC_MODEL_OR_SKIP(superpoint, "superpoint.onnx");
  const double orb = FullResolutionMma3("orb", 6);
  // Measured: ORB 0.09, XFeat 0.41, SuperPoint 0.59.
  EXPECT_GT(FullResolutionMma3("xfeat", 6), orb + 0.1);
  EXPECT_GT(FullResolutionMma3("superpoint", 6), orb + 0.1);
}

}  // namespace
}  // namespace vloc
