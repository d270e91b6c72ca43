#include "vloc/matching/lighterglue_matcher.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <map>
#include <random>

#include "vloc/features/model_registry.h"
#include "vloc/features/orb_extractor.h"
#include "vloc/matching/homography_eval.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

// A scripted LighterGlue: records its inputs and returns the given (a, b, score) triples.
class FakeGlueBackend final : public InferenceBackend {
 public:
  struct Triple {
    int64_t a;
    int64_t b;
    float score;
  };
  explicit FakeGlueBackend(std::vector<Triple> result,
                           std::vector<std::string> outputs = {"matches", "scores"})
      : result_(std::move(result)), output_names_(std::move(outputs)) {}

  BackendType type() const override { return BackendType::kMock; }
  const std::vector<std::string>& input_names() const override { return input_names_; }
  const std::vector<std::string>& output_names() const override { return output_names_; }
  Status Run(const float*, const std::vector<int64_t>&, std::vector<TensorView>*) override {
    return InvalidArgument("fake: needs named inputs");
  }
  Status RunNamed(const std::vector<NamedInput>& inputs,
                  std::vector<TensorView>* outputs) override {
    for (const NamedInput& in : inputs) {
      int64_t n = 1;
      for (const int64_t d : in.shape) n *= d;
      seen[in.name].assign(in.data, in.data + n);
      shapes[in.name] = in.shape;
    }
    pairs_.clear();
    scores_.clear();
    for (const Triple& t : result_) {
      pairs_.push_back(t.a);
      pairs_.push_back(t.b);
      scores_.push_back(t.score);
    }
    const int64_t m = static_cast<int64_t>(result_.size());
    outputs->assign(2, TensorView());
    (*outputs)[0].element = TensorElement::kInt64;
    (*outputs)[0].int64_data = pairs_.data();
    (*outputs)[0].shape = {m, 2};
    (*outputs)[1].data = scores_.data();
    (*outputs)[1].shape = {m};
    return Status::Ok();
  }

  std::map<std::string, std::vector<float>> seen;
  std::map<std::string, std::vector<int64_t>> shapes;

 private:
  std::vector<Triple> result_;
  std::vector<std::string> input_names_ = {"kpts0", "kpts1", "desc0", "desc1"};
  std::vector<std::string> output_names_;
  std::vector<int64_t> pairs_;
  std::vector<float> scores_;
};

FeatureSet RandomXFeatLike(int n, int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0F, 100.0F);
  FeatureSet f;
  f.model = "xfeat";
  f.descriptors.create(n, dim, CV_32F);
  cv::randn(f.descriptors, 0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    f.keypoints.push_back({u(rng), u(rng)});
    cv::normalize(f.descriptors.row(i), f.descriptors.row(i));
  }
  return f;
}

TEST(LighterGlueMatcherTest, NormalisesKeypointsAndFiltersSortsTheNetworkMatches) {
  auto backend = std::make_unique<FakeGlueBackend>(
      std::vector<FakeGlueBackend::Triple>{{2, 0, 0.9F}, {0, 1, 0.3F}, {1, 2, 0.05F}});
  FakeGlueBackend* fake = backend.get();
  LighterGlueOptions options;
  options.min_score = 0.1F;
  auto matcher = LighterGlueMatcher::Create(options, std::move(backend));
  ASSERT_TRUE(matcher.ok()) << matcher.status().ToString();
  FeatureSet a = RandomXFeatLike(3, 64, 1);
  const FeatureSet b = RandomXFeatLike(4, 64, 2);
  a.keypoints[0].x = 320.0F;  // the centre of a 640 x 480 image maps to (0, 0)
  a.keypoints[0].y = 240.0F;
  a.keypoints[1].x = 0.0F;  // the top-left corner to (-1, -0.75)
  a.keypoints[1].y = 0.0F;
  auto matches = (*matcher)->MatchPair(a, cv::Size(640, 480), b, cv::Size(100, 200));
  ASSERT_TRUE(matches.ok()) << matches.status().ToString();
  const std::vector<float>& k0 = fake->seen["kpts0"];
  ASSERT_EQ(k0.size(), 6U);
  EXPECT_FLOAT_EQ(k0[0], 0.0F);
  EXPECT_FLOAT_EQ(k0[1], 0.0F);
  EXPECT_FLOAT_EQ(k0[2], -1.0F);
  EXPECT_FLOAT_EQ(k0[3], -0.75F);
  // Image b is 100 x 200: scale by max(W, H) / 2 = 100.
  EXPECT_FLOAT_EQ(fake->seen["kpts1"][0], (b.keypoints[0].x - 50.0F) / 100.0F);
  EXPECT_FLOAT_EQ(fake->seen["kpts1"][1], (b.keypoints[0].y - 100.0F) / 100.0F);
  EXPECT_EQ(fake->shapes["desc1"], (std::vector<int64_t>{1, 4, 64}));
  EXPECT_FLOAT_EQ(fake->seen["desc0"][64 + 5], a.descriptors.at<float>(1, 5));
  // Score 0.05 is dropped; the rest sorted by query with distance 1 - score.
  ASSERT_EQ(matches->size(), 2U);
  EXPECT_EQ((*matches)[0].query, 0);
  EXPECT_EQ((*matches)[0].train, 1);
  EXPECT_NEAR((*matches)[0].distance, 0.7F, 1e-6F);
  EXPECT_EQ((*matches)[1].query, 2);
  EXPECT_EQ((*matches)[1].train, 0);
}

TEST(LighterGlueMatcherTest, RejectsWrongFeaturesModelsAndIndices) {
  auto out_of_range = LighterGlueMatcher::Create(
      {}, std::make_unique<FakeGlueBackend>(std::vector<FakeGlueBackend::Triple>{{0, 9, 0.9F}}));
  ASSERT_TRUE(out_of_range.ok());
  const FeatureSet a = RandomXFeatLike(3, 64, 3);
  auto bad_index = (*out_of_range)->MatchPair(a, cv::Size(100, 100), a, cv::Size(100, 100));
  ASSERT_FALSE(bad_index.ok());
  EXPECT_EQ(bad_index.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(bad_index.status().message().find("out of range"), std::string::npos);

  const FeatureSet superpoint_like = RandomXFeatLike(3, 256, 4);
  auto wrong_dim =
      (*out_of_range)->MatchPair(a, cv::Size(100, 100), superpoint_like, cv::Size(100, 100));
  ASSERT_FALSE(wrong_dim.ok());
  EXPECT_EQ(wrong_dim.status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE((*out_of_range)->MatchPair(a, cv::Size(100, 100), FeatureSet(), cv::Size(1, 1))->empty());

  auto not_glue = LighterGlueMatcher::Create(
      {}, std::make_unique<FakeGlueBackend>(std::vector<FakeGlueBackend::Triple>{},
                                            std::vector<std::string>{"semi", "desc"}));
  ASSERT_FALSE(not_glue.ok());
  EXPECT_EQ(not_glue.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(not_glue.status().message().find("no output 'matches'"), std::string::npos);

  LighterGlueOptions bad;
  bad.min_score = 2.0F;
  EXPECT_FALSE(LighterGlueMatcher::Create(bad, std::make_unique<FakeGlueBackend>(
                                                   std::vector<FakeGlueBackend::Triple>{}))
                   .ok());
  auto opencv = LighterGlueMatcher::CreateFromModelDir({}, BackendType::kOpenCvDnn, {});
  ASSERT_FALSE(opencv.ok());
  EXPECT_EQ(opencv.status().code(), StatusCode::kUnimplemented);
  const std::string empty_dir = testing::MakeTempDir("vloc_glue_test");
  auto missing = LighterGlueMatcher::CreateFromModelDir({}, BackendType::kOnnxRuntime, {},
                                                        empty_dir);
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(missing.status().code() == StatusCode::kNotFound ||
              missing.status().code() == StatusCode::kUnimplemented)
      << missing.status().ToString();
}

// The real model on HPatches v_churchill 1-3 at half resolution (as homography_eval_test.cc):
// LighterGlue must keep more correct matches than mutual nearest neighbours, at a higher MMA.
TEST(LighterGlueMatcherTest, RealModelBeatsMutualNearestOnHpatchesPair) {
  VLOC_DATA_OR_SKIP(dir, "hpatches_v_churchill/H_1_3");
  VLOC_MODEL_OR_SKIP(glue_path, kLighterGlueFileName);
  VLOC_MODEL_OR_SKIP(xfeat_path, "xfeat.onnx");
  if (!BackendAvailable(BackendType::kOnnxRuntime)) GTEST_SKIP() << "no ONNX Runtime in this build";
  const std::string seq = testing::DataPath("hpatches_v_churchill");
  cv::Mat image1 = cv::imread(seq + "/1.png", cv::IMREAD_COLOR);
  cv::Mat image3 = cv::imread(seq + "/3.png", cv::IMREAD_COLOR);
  cv::resize(image1, image1, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  cv::resize(image3, image3, cv::Size(), 0.5, 0.5, cv::INTER_AREA);
  auto full = ReadHomography(seq + "/H_1_3");
  ASSERT_TRUE(full.ok()) << full.status().ToString();
  const cv::Matx33d half(0.5, 0, -0.25, 0, 0.5, -0.25, 0, 0, 1);
  const cv::Matx33d h = half * (*full) * half.inv();

  LearnedExtractorOptions options;
  options.model = LearnedModel::kXFeat;
  auto extractor = CreateLearnedExtractor(options, BackendType::kOnnxRuntime, BackendOptions());
  ASSERT_TRUE(extractor.ok()) << extractor.status().ToString();
  auto a = (*extractor)->Extract(image1);
  auto b = (*extractor)->Extract(image3);
  ASSERT_TRUE(a.ok() && b.ok());

  auto glue = LighterGlueMatcher::CreateFromModelDir({}, BackendType::kOnnxRuntime, {});
  ASSERT_TRUE(glue.ok()) << glue.status().ToString();
  auto glue_matches = (*glue)->MatchPair(*a, image1.size(), *b, image3.size());
  ASSERT_TRUE(glue_matches.ok()) << glue_matches.status().ToString();
  DescriptorMatchOptions mnn;
  mnn.ratio = 1.0F;
  auto mnn_matches = MatchFeatures(*a, *b, mnn);
  ASSERT_TRUE(mnn_matches.ok());

  const HomographyPairMetrics g =
      EvaluateHomographyPair(*a, *b, h, image1.size(), image3.size(), *glue_matches);
  const HomographyPairMetrics m =
      EvaluateHomographyPair(*a, *b, h, image1.size(), image3.size(), *mnn_matches);
  std::printf("xfeat 1-3 half resolution: lighterglue %d matches MMA@3 %.3f (%.1f ms); "
              "mnn %d matches MMA@3 %.3f\n",
              g.num_matches, g.mma[1], (*glue)->last_inference_ms(), m.num_matches, m.mma[1]);
  EXPECT_GT(g.mma[1], m.mma[1]);
  EXPECT_GT(g.mma[1] * g.num_matches, m.mma[1] * m.num_matches);
}

// The target on v_churchill 1-5 at full resolution, 1000 keypoints: XFeat with mutual
// nearest neighbours stays below ORB at 3 px (measured 0.59 against 0.70); with LighterGlue it
// reaches ORB (measured 0.78).
TEST(LighterGlueMatcherTest, XFeatWithLighterGlueReachesOrbOnPair15) {
  VLOC_DATA_OR_SKIP(dir, "hpatches_v_churchill/H_1_5");
  VLOC_MODEL_OR_SKIP(glue_path, kLighterGlueFileName);
  VLOC_MODEL_OR_SKIP(xfeat_path, "xfeat.onnx");
  if (!BackendAvailable(BackendType::kOnnxRuntime)) GTEST_SKIP() << "no ONNX Runtime in this build";
  const std::string seq = testing::DataPath("hpatches_v_churchill");
  const cv::Mat image1 = cv::imread(seq + "/1.png", cv::IMREAD_COLOR);
  const cv::Mat image5 = cv::imread(seq + "/5.png", cv::IMREAD_COLOR);
  auto h = ReadHomography(seq + "/H_1_5");
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  ASSERT_FALSE(image1.empty() || image5.empty());

  auto orb = OrbExtractor::Create(OrbExtractorOptions());
  ASSERT_TRUE(orb.ok());
  auto orb1 = orb->Extract(image1);
  auto orb5 = orb->Extract(image5);
  ASSERT_TRUE(orb1.ok() && orb5.ok());
  DescriptorMatchOptions mnn;
  mnn.ratio = 1.0F;
  auto orb_matches = MatchFeatures(*orb1, *orb5, mnn);
  ASSERT_TRUE(orb_matches.ok());
  const double orb_mma3 =
      EvaluateHomographyPair(*orb1, *orb5, *h, image1.size(), image5.size(), *orb_matches).mma[1];

  auto extractor =
      CreateLearnedExtractor(LearnedExtractorOptions(), BackendType::kOnnxRuntime, BackendOptions());
  ASSERT_TRUE(extractor.ok()) << extractor.status().ToString();
  auto a = (*extractor)->Extract(image1);
  auto b = (*extractor)->Extract(image5);
  ASSERT_TRUE(a.ok() && b.ok());
  auto glue = LighterGlueMatcher::CreateFromModelDir({}, BackendType::kOnnxRuntime, {});
  ASSERT_TRUE(glue.ok()) << glue.status().ToString();
  auto glue_matches = (*glue)->MatchPair(*a, image1.size(), *b, image5.size());
  ASSERT_TRUE(glue_matches.ok()) << glue_matches.status().ToString();
  const HomographyPairMetrics g =
      EvaluateHomographyPair(*a, *b, *h, image1.size(), image5.size(), *glue_matches);
  std::printf("1-5 full resolution MMA@3: orb %.3f, xfeat+lighterglue %.3f (%d matches)\n",
              orb_mma3, g.mma[1], g.num_matches);
  EXPECT_GE(g.mma[1], orb_mma3);
  EXPECT_GT(g.num_matches, 200);
}

}  // namespace
}  // namespace vloc
