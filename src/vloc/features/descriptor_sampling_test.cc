#include "vloc/features/descriptor_sampling.h"

#include <gtest/gtest.h>

#include <random>

#include "vloc/features/model_adapter.h"

namespace vloc {
namespace {

DescriptorMap RandomMap(int rows, int cols, int dim, unsigned seed) {
  DescriptorMap map;
  map.rows = rows;
  map.cols = cols;
  map.dim = dim;
  map.data.resize(static_cast<size_t>(rows) * cols * dim);
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0F, 3.0F);
  for (float& v : map.data) v = normal(rng);
  return map;
}

TEST(DescriptorSamplingTest, RowsAreUnitLengthAndCellCentresAreExact) {
  const DescriptorMap map = RandomMap(6, 9, 32, 1);
  std::vector<cv::Point2f> points = {{3.5F, 3.5F}, {8 * 4 + 3.5F, 8 * 2 + 3.5F}, {10.2F, 30.7F},
                                     {-5.0F, 100.0F}};
  cv::Mat descriptors;
  SampleDescriptors(map, points, &descriptors);
  ASSERT_EQ(descriptors.rows, 4);
  ASSERT_EQ(descriptors.cols, 32);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(cv::norm(descriptors.row(i)), 1.0, 1e-5);
  // At cell (2, 4)'s centre the sample is that cell's vector, normalised.
  cv::Mat cell(1, 32, CV_32F, const_cast<float*>(map.cell(2, 4)));
  cv::Mat expected = cell / cv::norm(cell);
  EXPECT_LT(cv::norm(descriptors.row(1) - expected), 1e-5);
  // Beyond the outer centres the border cell is used (clamping): (-5, 100) -> cell (5, 0).
  cv::Mat corner(1, 32, CV_32F, const_cast<float*>(map.cell(5, 0)));
  EXPECT_LT(cv::norm(descriptors.row(3) - corner / cv::norm(corner)), 1e-5);
}

TEST(DescriptorSamplingTest, BilinearBetweenCells) {
  DescriptorMap map;
  map.rows = 2;
  map.cols = 2;
  map.dim = 2;
  // Component 0 = cell-centre x, component 1 = 1: interpolation must reproduce x.
  map.data = {3.5F, 1.0F, 11.5F, 1.0F, 3.5F, 1.0F, 11.5F, 1.0F};
  cv::Mat descriptors;
  SampleDescriptors(map, {{6.25F, 5.0F}}, &descriptors);
  const float* d = descriptors.ptr<float>(0);
  EXPECT_NEAR(d[0] / d[1], 6.25F, 1e-5);
}

TEST(DescriptorSamplingTest, PoolingAveragesBlocks) {
  // 2 channels, 4 x 8 map pooled by 4 -> 1 x 2 cells.
  std::vector<float> chw(2 * 4 * 8);
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 8; ++x) {
      chw[y * 8 + x] = static_cast<float>(x);
      chw[32 + y * 8 + x] = static_cast<float>(y);
    }
  }
  DescriptorMap map;
  PoolToCells(chw.data(), 2, 4, 8, 4, &map);
  ASSERT_EQ(map.rows, 1);
  ASSERT_EQ(map.cols, 2);
  EXPECT_EQ(map.stride, 4);
  EXPECT_FLOAT_EQ(map.cell(0, 0)[0], 1.5F);
  EXPECT_FLOAT_EQ(map.cell(0, 1)[0], 5.5F);
  EXPECT_FLOAT_EQ(map.cell(0, 1)[1], 1.5F);
}

TEST(ModelAdapterTest, UnfoldPlacesChannelsInTheirCellAndSumsToOneWithDustbin) {
  const int rows = 2;
  const int cols = 3;
  std::vector<float> semi(65 * rows * cols, 0.0F);
  semi[(8 * 5 + 2) * rows * cols + 1 * cols + 2] = 6.0F;  // cell (1, 2), channel 42: pixel (18, 13)
  cv::Mat score;
  cv::Mat work;
  UnfoldCellLogits(semi.data(), rows, cols, &score, &work);
  ASSERT_EQ(score.size(), cv::Size(24, 16));
  cv::Point max_at;
  cv::minMaxLoc(score, nullptr, nullptr, nullptr, &max_at);
  EXPECT_EQ(max_at, cv::Point(8 * 2 + 2, 8 * 1 + 5));
  // Each cell's 64 probabilities sum to 1 - p(dustbin).
  const double cell_sum = cv::sum(score(cv::Rect(0, 0, 8, 8)))[0];
  EXPECT_NEAR(cell_sum, 64.0 / 65.0, 1e-5);
}

TEST(ModelAdapterTest, NamesRoundTrip) {
  for (const LearnedModel model : AllLearnedModels()) {
    auto parsed = ParseLearnedModel(LearnedModelName(model));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, model);
  }
  EXPECT_EQ(ParseLearnedModel("sift").status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace vloc
