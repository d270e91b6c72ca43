// Geometry of every adapter through the mock backend: a known peak in the raw network output comes
// out at the right pixel of the original image, for each model's grid, with padding and resizing.

#include "vloc/features/learned_extractor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <utility>

#include "vloc/features/mock_backend.h"

namespace vloc {
namespace {

// A peak at network pixel (x, y); everything else small noise.
struct Peak {
  int x = 0;
  int y = 0;
};

// Mock outputs in each model's raw layout with peaks at `peaks` (the first is the strongest).
// Coarse descriptor maps encode cell-centre pixel coordinates (x, y, 1000); full-resolution ones
// encode pixel coordinates, so a sampled descriptor reveals where it was sampled.
MockBackend::Compute MakeCompute(LearnedModel model, std::vector<Peak> peaks) {
  return [model, peaks](const TensorView& input, std::vector<Tensor>* out) -> Status {
    const int64_t h = input.shape[2];
    const int64_t w = input.shape[3];
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> noise(0.0F, 0.01F);
    const auto coarse_desc = [&](Tensor* t) {
      for (int64_t r = 0; r < h / 8; ++r) {
        for (int64_t c = 0; c < w / 8; ++c) {
          t->at(0, 0, r, c) = 8.0F * c + 3.5F;
          t->at(0, 1, r, c) = 8.0F * r + 3.5F;
          t->at(0, 2, r, c) = 1000.0F;
        }
      }
    };
    switch (model) {
      case LearnedModel::kXFeat:
      case LearnedModel::kSuperPoint: {
        Tensor semi({1, 65, h / 8, w / 8});
        for (float& v : semi.data) v = noise(rng);
        for (size_t i = 0; i < peaks.size(); ++i) {
          const Peak& p = peaks[i];
          semi.at(0, (p.y % 8) * 8 + p.x % 8, p.y / 8, p.x / 8) = 10.0F - static_cast<float>(i);
        }
        Tensor desc({1, model == LearnedModel::kXFeat ? 64 : 256, h / 8, w / 8});
        coarse_desc(&desc);
        out->at(0) = std::move(semi);
        out->at(1) = std::move(desc);
        if (model == LearnedModel::kXFeat) {
          Tensor reliability({1, 1, h / 8, w / 8});
          for (float& v : reliability.data) v = 1.0F;
          out->at(2) = std::move(reliability);
        }
        break;
      }
      case LearnedModel::kAlikeT:
      case LearnedModel::kDisk: {
        Tensor score({1, 1, h, w});
        for (float& v : score.data) v = noise(rng);
        for (size_t i = 0; i < peaks.size(); ++i) {
          score.at(0, 0, peaks[i].y, peaks[i].x) = 0.9F - 0.1F * static_cast<float>(i);
        }
        Tensor desc({1, model == LearnedModel::kAlikeT ? 64 : 128, h, w});
        for (int64_t y = 0; y < h; ++y) {
          for (int64_t x = 0; x < w; ++x) {
            desc.at(0, 0, y, x) = static_cast<float>(x);
            desc.at(0, 1, y, x) = static_cast<float>(y);
            desc.at(0, 2, y, x) = 1000.0F;
          }
        }
        out->at(0) = std::move(score);
        out->at(1) = std::move(desc);
        break;
      }
      case LearnedModel::kD2Net: {
        Tensor features({1, 16, h / 4, w / 4});
        for (float& v : features.data) v = 0.1F + noise(rng);
        for (size_t i = 0; i < peaks.size(); ++i) {
          features.at(0, 3, peaks[i].y / 4, peaks[i].x / 4) = 5.0F - static_cast<float>(i);
        }
        out->at(0) = std::move(features);
        break;
      }
    }
    return Status::Ok();
  };
}

std::unique_ptr<LearnedExtractor> MakeExtractor(LearnedModel model, std::vector<Peak> peaks,
                                                LearnedExtractorOptions options = {}) {
  options.model = model;
  auto backend = std::make_unique<MockBackend>(GetModelSpec(model).output_names,
                                               MakeCompute(model, std::move(peaks)));
  auto extractor = LearnedExtractor::Create(options, std::move(backend));
  EXPECT_TRUE(extractor.ok()) << extractor.status().ToString();
  return extractor.ok() ? std::move(*extractor) : nullptr;
}

cv::Mat TestImage(cv::Size size) {
  cv::Mat image(size, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  return image;
}

class AdapterGeometryTest : public ::testing::TestWithParam<LearnedModel> {};

TEST_P(AdapterGeometryTest, PeakComesOutAtItsPixelWithPadding) {
  const LearnedModel model = GetParam();
  // 100 x 75 is a multiple of none of the models' grids, so every model pads.
  const cv::Size size(100, 75);
  const std::vector<Peak> peaks = {{93, 67}, {21, 30}, {50, 12}};
  LearnedExtractorOptions options;
  options.selection.max_keypoints = 3;
  options.selection.min_distance_px = 4.0F;
  auto extractor = MakeExtractor(model, peaks, options);
  ASSERT_NE(extractor, nullptr);
  auto features = extractor->Extract(TestImage(size));
  ASSERT_TRUE(features.ok()) << features.status().ToString();
  const cv::Size net = extractor->network_size();
  const int m = GetModelSpec(model).size_multiple;
  EXPECT_EQ(net.width % m, 0);
  EXPECT_EQ(net.height % m, 0);
  EXPECT_GE(net.width, size.width);
  EXPECT_GE(net.height, size.height);
  EXPECT_EQ(extractor->score_map().size(), net);
  ASSERT_EQ(features->size(), 3U);
  // D2-Net's map is at stride 4: the peak is found within its cell, at the upsampled maximum.
  const float tolerance = model == LearnedModel::kD2Net ? 2.0F : 0.0F;
  for (size_t i = 0; i < peaks.size(); ++i) {
    const Keypoint& k = features->keypoints[i];
    float expected_x = static_cast<float>(peaks[i].x);
    float expected_y = static_cast<float>(peaks[i].y);
    if (model == LearnedModel::kD2Net) {
      expected_x = 4.0F * static_cast<float>(peaks[i].x / 4) + 1.5F;
      expected_y = 4.0F * static_cast<float>(peaks[i].y / 4) + 1.5F;
    }
    EXPECT_LE(std::abs(k.x - expected_x), tolerance) << "keypoint " << i;
    EXPECT_LE(std::abs(k.y - expected_y), tolerance) << "keypoint " << i;
    if (i > 0) {
      EXPECT_GE(features->keypoints[i - 1].score, k.score);
    }
  }
  ASSERT_EQ(features->descriptors.rows, 3);
  EXPECT_EQ(features->descriptors.type(), CV_32F);
  EXPECT_EQ(features->model, LearnedModelName(model));
  EXPECT_EQ(extractor->descriptor_map().rows, net.height / 8);
  EXPECT_EQ(extractor->descriptor_map().cols, net.width / 8);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(cv::norm(features->descriptors.row(i)), 1.0, 1e-5);
    if (model == LearnedModel::kD2Net) continue;
    // The descriptor was sampled where the keypoint is: (x, y) / 1000 after normalisation.
    const float* d = features->descriptors.ptr<float>(i);
    const Keypoint& k = features->keypoints[i];
    const float expected_x = std::clamp(k.x, 3.5F, net.width - 4.5F);
    const float expected_y = std::clamp(k.y, 3.5F, net.height - 4.5F);
    EXPECT_NEAR(d[0] / d[2] * 1000.0F, expected_x, 1e-2) << "keypoint " << i;
    EXPECT_NEAR(d[1] / d[2] * 1000.0F, expected_y, 1e-2) << "keypoint " << i;
  }
}

TEST_P(AdapterGeometryTest, PaddingIsNeverSelected) {
  const LearnedModel model = GetParam();
  const cv::Size size(100, 75);
  // The strongest peak lies in the padding (x >= 100, inside every model's padded width of at
  // least 104); the weaker one inside the image wins.
  auto extractor = MakeExtractor(model, {{101, 40}, {40, 40}});
  ASSERT_NE(extractor, nullptr);
  auto features = extractor->Extract(TestImage(size));
  ASSERT_TRUE(features.ok()) << features.status().ToString();
  ASSERT_FALSE(features->empty());
  for (const Keypoint& k : features->keypoints) {
    EXPECT_LT(k.x, size.width - 3.0F);
    EXPECT_LT(k.y, size.height - 3.0F);
  }
  EXPECT_NEAR(features->keypoints[0].x, 40.0F, model == LearnedModel::kD2Net ? 2.0F : 0.0F);
}

INSTANTIATE_TEST_SUITE_P(AllModels, AdapterGeometryTest,
                         ::testing::ValuesIn(AllLearnedModels()),
                         [](const auto& info) { return std::string(LearnedModelName(info.param)); });

TEST(LearnedExtractorTest, ResizeModeMapsKeypointsBackToImagePixels) {
  LearnedExtractorOptions options;
  options.fit = InputFit::kResize;
  options.selection.max_keypoints = 1;
  auto extractor = MakeExtractor(LearnedModel::kXFeat, {{40, 20}}, options);
  ASSERT_NE(extractor, nullptr);
  auto features = extractor->Extract(TestImage(cv::Size(100, 75)));
  ASSERT_TRUE(features.ok()) << features.status().ToString();
  EXPECT_EQ(extractor->network_size(), cv::Size(96, 64));
  ASSERT_EQ(features->size(), 1U);
  EXPECT_NEAR(features->keypoints[0].x, 40.5F * 100.0F / 96.0F - 0.5F, 1e-4);
  EXPECT_NEAR(features->keypoints[0].y, 20.5F * 75.0F / 64.0F - 0.5F, 1e-4);
}

TEST(LearnedExtractorTest, XFeatScoreIsHeatmapTimesReliability) {
  LearnedExtractorOptions options;
  options.model = LearnedModel::kXFeat;
  options.selection.max_keypoints = 1;
  // Two equal heatmap peaks; the reliability map favours the second one's cell.
  auto compute = [](const TensorView& input, std::vector<Tensor>* out) -> Status {
    const int64_t h = input.shape[2] / 8;
    const int64_t w = input.shape[3] / 8;
    Tensor semi({1, 65, h, w});
    semi.at(0, 0, 1, 1) = 10.0F;  // pixel (8, 8)
    semi.at(0, 0, 4, 6) = 10.0F;  // pixel (48, 32)
    Tensor reliability({1, 1, h, w});
    for (float& v : reliability.data) v = 0.2F;
    reliability.at(0, 0, 4, 6) = 0.9F;
    out->at(0) = std::move(semi);
    out->at(1) = Tensor({1, 64, h, w});
    out->at(2) = std::move(reliability);
    return Status::Ok();
  };
  auto backend = std::make_unique<MockBackend>(
      std::vector<std::string>{"reliability", "semi", "desc"},  // any order
      [compute](const TensorView& in, std::vector<Tensor>* out) {
        std::vector<Tensor> ordered(3);
        VLOC_RETURN_IF_ERROR(compute(in, &ordered));
        (*out)[0] = std::move(ordered[2]);
        (*out)[1] = std::move(ordered[0]);
        (*out)[2] = std::move(ordered[1]);
        return Status::Ok();
      });
  auto extractor = LearnedExtractor::Create(options, std::move(backend));
  ASSERT_TRUE(extractor.ok()) << extractor.status().ToString();
  auto features = (*extractor)->Extract(TestImage(cv::Size(64, 64)));
  ASSERT_TRUE(features.ok()) << features.status().ToString();
  ASSERT_EQ(features->size(), 1U);
  EXPECT_EQ(features->keypoints[0].x, 48.0F);
  EXPECT_EQ(features->keypoints[0].y, 32.0F);
  // Reliability upsampled bilinearly with cell centres at 8c + 3.5: pixel (48, 32) sits 0.5625
  // cells past the centre of cell (3, 5) towards cell (4, 6).
  const float heat = std::exp(10.0F) / (std::exp(10.0F) + 64.0F);
  const float reliability = 0.2F + 0.7F * 0.5625F * 0.5625F;
  EXPECT_NEAR((*extractor)->score_map().at<float>(32, 48), heat * reliability, 1e-4);
}

TEST(LearnedExtractorTest, PreprocessConvertsBgrToRgbAndReplicatesBorder) {
  auto backend = std::make_unique<MockBackend>(GetModelSpec(LearnedModel::kAlikeT).output_names,
                                               MakeCompute(LearnedModel::kAlikeT, {{5, 5}}));
  MockBackend* mock = backend.get();
  LearnedExtractorOptions options;
  options.model = LearnedModel::kAlikeT;
  auto extractor = LearnedExtractor::Create(options, std::move(backend));
  ASSERT_TRUE(extractor.ok());
  cv::Mat image(40, 50, CV_8UC3, cv::Scalar(10, 20, 30));  // B, G, R
  image.at<cv::Vec3b>(39, 49) = cv::Vec3b(255, 0, 51);
  ASSERT_TRUE((*extractor)->Extract(image).ok());
  const Tensor& in = mock->last_input();
  ASSERT_EQ(in.shape, (std::vector<int64_t>{1, 3, 64, 64}));
  Tensor copy = in;
  EXPECT_NEAR(copy.at(0, 0, 0, 0), 30.0F / 255.0F, 1e-6);  // R first
  EXPECT_NEAR(copy.at(0, 2, 0, 0), 10.0F / 255.0F, 1e-6);
  EXPECT_NEAR(copy.at(0, 0, 63, 63), 51.0F / 255.0F, 1e-6);  // replicated corner
  EXPECT_NEAR(copy.at(0, 2, 39, 60), 1.0F, 1e-6);
}

TEST(LearnedExtractorTest, MaskExcludesKeypoints) {
  LearnedExtractorOptions options;
  options.selection.max_keypoints = 1;
  auto extractor = MakeExtractor(LearnedModel::kSuperPoint, {{30, 30}, {60, 50}}, options);
  ASSERT_NE(extractor, nullptr);
  cv::Mat mask(75, 100, CV_8U, cv::Scalar(255));
  mask(cv::Rect(20, 20, 20, 20)).setTo(0);
  auto features = extractor->Extract(TestImage(cv::Size(100, 75)), mask);
  ASSERT_TRUE(features.ok());
  ASSERT_EQ(features->size(), 1U);
  EXPECT_EQ(features->keypoints[0].x, 60.0F);
  EXPECT_EQ(features->keypoints[0].y, 50.0F);
}

TEST(LearnedExtractorTest, RejectsBadInputsWithStatus) {
  auto extractor = MakeExtractor(LearnedModel::kXFeat, {{30, 30}});
  ASSERT_NE(extractor, nullptr);
  EXPECT_EQ(extractor->Extract(cv::Mat()).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(extractor->Extract(cv::Mat(8, 8, CV_8U)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(extractor->Extract(cv::Mat(64, 64, CV_32F)).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(extractor->Extract(TestImage({64, 64}), cv::Mat(10, 10, CV_8U)).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(LearnedExtractorTest, MissingOutputOrWrongShapeIsDataLoss) {
  LearnedExtractorOptions options;
  options.model = LearnedModel::kXFeat;
  auto missing = LearnedExtractor::Create(
      options, std::make_unique<MockBackend>(std::vector<std::string>{"semi", "desc"},
                                             MakeCompute(LearnedModel::kSuperPoint, {})));
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(missing.status().message().find("reliability"), std::string::npos);

  // SuperPoint-shaped outputs (256-channel desc is fine) but a 64-channel semi: rejected.
  auto wrong = LearnedExtractor::Create(
      options, std::make_unique<MockBackend>(
                   GetModelSpec(LearnedModel::kXFeat).output_names,
                   [](const TensorView& in, std::vector<Tensor>* out) {
                     (*out)[0] = Tensor({1, 64, in.shape[2] / 8, in.shape[3] / 8});
                     (*out)[1] = Tensor({1, 64, in.shape[2] / 8, in.shape[3] / 8});
                     (*out)[2] = Tensor({1, 1, in.shape[2] / 8, in.shape[3] / 8});
                     return Status::Ok();
                   }));
  ASSERT_TRUE(wrong.ok());
  const auto result = (*wrong)->Extract(TestImage({64, 64}));
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.status().code(), StatusCode::kDataLoss);
  EXPECT_NE(result.status().message().find("semi"), std::string::npos);
}

TEST(LearnedExtractorTest, ReusesBackendAcrossCalls) {
  auto backend = std::make_unique<MockBackend>(GetModelSpec(LearnedModel::kXFeat).output_names,
                                               MakeCompute(LearnedModel::kXFeat, {{30, 30}}));
  MockBackend* mock = backend.get();
  auto extractor = LearnedExtractor::Create({}, std::move(backend));
  ASSERT_TRUE(extractor.ok());
  FeatureSet features;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE((*extractor)->Extract(TestImage({64, 64}), cv::Mat(), &features).ok());
  }
  EXPECT_EQ(mock->num_runs(), 3);
  EXPECT_GE((*extractor)->last_timings().total_ms, (*extractor)->last_timings().inference_ms);
}

}  // namespace
}  // namespace vloc
