#include "vloc/matching/descriptor_matcher.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numeric>
#include <random>

namespace vloc {
namespace {

// `rows` random L2-normalised float descriptors of `dims` dimensions.
cv::Mat RandomUnitRows(int rows, int dims, std::mt19937& rng) {
  std::normal_distribution<float> normal;
  cv::Mat m(rows, dims, CV_32F);
  for (int i = 0; i < rows; ++i) {
    for (int k = 0; k < dims; ++k) m.at<float>(i, k) = normal(rng);
    m.row(i) /= cv::norm(m.row(i));
  }
  return m;
}

cv::Mat RandomBits(int rows, std::mt19937& rng) {
  std::uniform_int_distribution<int> byte(0, 255);
  cv::Mat m(rows, 32, CV_8U);
  for (int i = 0; i < rows; ++i) {
    for (int k = 0; k < 32; ++k) m.at<uchar>(i, k) = static_cast<uchar>(byte(rng));
  }
  return m;
}

std::vector<int> Permutation(int n, std::mt19937& rng) {
  std::vector<int> p(n);
  std::iota(p.begin(), p.end(), 0);
  std::shuffle(p.begin(), p.end(), rng);
  return p;
}

TEST(DescriptorMatchOptionsTest, Validates) {
  EXPECT_TRUE(DescriptorMatchOptions().Validate().ok());
  DescriptorMatchOptions options;
  options.ratio = 0.0F;
  EXPECT_FALSE(options.Validate().ok());
  options.ratio = 1.5F;
  EXPECT_FALSE(options.Validate().ok());
  options = DescriptorMatchOptions();
  options.max_distance = -1.0F;
  EXPECT_FALSE(options.Validate().ok());
  options.max_distance = std::nanf("");
  EXPECT_FALSE(options.Validate().ok());
}

// Query i is train row perm[i] plus noise; 600 rows span several 256-row blocks.
TEST(DescriptorMatcherTest, FloatRecoversKnownPermutation) {
  std::mt19937 rng(1);
  const cv::Mat train = RandomUnitRows(700, 64, rng);
  const std::vector<int> perm = Permutation(700, rng);
  cv::Mat query(600, 64, CV_32F);
  const cv::Mat noise = RandomUnitRows(600, 64, rng);
  for (int i = 0; i < 600; ++i) {
    cv::Mat row = train.row(perm[i]) + 0.2F * noise.row(i);
    row /= cv::norm(row);
    row.copyTo(query.row(i));
  }
  const Result<std::vector<Match>> matches =
      MatchDescriptors(query, train, DescriptorType::kFloat, DescriptorMatchOptions());
  ASSERT_TRUE(matches.ok()) << matches.status().ToString();
  ASSERT_EQ(matches->size(), 600U);
  for (const Match& m : *matches) {
    EXPECT_EQ(m.train, perm[m.query]);
    EXPECT_NEAR(m.distance, cv::norm(query.row(m.query), train.row(m.train)), 1e-4);
  }
}

// Unnormalised descriptors: the matrix product must still give the true L2 nearest neighbour.
TEST(DescriptorMatcherTest, FloatAgreesWithBruteForceOnUnnormalisedRows) {
  std::mt19937 rng(2);
  cv::Mat train = RandomUnitRows(120, 16, rng);
  cv::Mat query = RandomUnitRows(90, 16, rng);
  std::uniform_real_distribution<float> scale(0.5F, 3.0F);
  for (int i = 0; i < train.rows; ++i) train.row(i) *= scale(rng);
  for (int i = 0; i < query.rows; ++i) query.row(i) *= scale(rng);
  DescriptorMatchOptions options;
  options.ratio = 1.0F;
  options.mutual = false;
  const Result<std::vector<Match>> matches =
      MatchDescriptors(query, train, DescriptorType::kFloat, options);
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 90U);
  for (const Match& m : *matches) {
    double best = 1e9;
    int best_j = -1;
    for (int j = 0; j < train.rows; ++j) {
      const double d = cv::norm(query.row(m.query), train.row(j));
      if (d < best) {
        best = d;
        best_j = j;
      }
    }
    EXPECT_EQ(m.train, best_j);
    EXPECT_NEAR(m.distance, best, 1e-3);
  }
}

TEST(DescriptorMatcherTest, BinaryRecoversPermutationWithHammingDistances) {
  std::mt19937 rng(3);
  const cv::Mat train = RandomBits(400, rng);
  const std::vector<int> perm = Permutation(400, rng);
  cv::Mat query(300, 32, CV_8U);
  std::vector<int> flipped(300);
  std::uniform_int_distribution<int> bit(0, 255);
  for (int i = 0; i < 300; ++i) {
    train.row(perm[i]).copyTo(query.row(i));
    flipped[i] = i % 20;  // 0..19 distinct bits flipped
    std::vector<int> bits(256);
    std::iota(bits.begin(), bits.end(), 0);
    std::shuffle(bits.begin(), bits.end(), rng);
    for (int k = 0; k < flipped[i]; ++k) query.at<uchar>(i, bits[k] / 8) ^= 1 << (bits[k] % 8);
  }
  const Result<std::vector<Match>> matches =
      MatchDescriptors(query, train, DescriptorType::kBinary, DescriptorMatchOptions());
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 300U);
  for (const Match& m : *matches) {
    EXPECT_EQ(m.train, perm[m.query]);
    EXPECT_EQ(m.distance, static_cast<float>(flipped[m.query]));
    EXPECT_EQ(HammingDistance(query.ptr<uchar>(m.query), train.ptr<uchar>(m.train), 32),
              flipped[m.query]);
  }
}

cv::Mat Rows(std::initializer_list<std::initializer_list<float>> rows) {
  cv::Mat m(static_cast<int>(rows.size()), static_cast<int>(rows.begin()->size()), CV_32F);
  int i = 0;
  for (const auto& row : rows) {
    int k = 0;
    for (float v : row) m.at<float>(i, k++) = v;
    ++i;
  }
  return m;
}

// d(q, A) = 0.566, d(q, B) = 0.849: ratio 0.667 passes 0.8 and fails 0.6.
TEST(DescriptorMatcherTest, RatioTestRejectsAmbiguousMatches) {
  const cv::Mat train = Rows({{1, 0, 0, 0}, {0, 1, 0, 0}});
  const cv::Mat query = Rows({{0.6F, 0.4F, 0, 0}});
  DescriptorMatchOptions options;
  options.ratio = 0.8F;
  Result<std::vector<Match>> matches = MatchDescriptors(query, train, DescriptorType::kFloat, options);
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 1U);
  EXPECT_EQ((*matches)[0].train, 0);
  EXPECT_NEAR((*matches)[0].distance, std::sqrt(0.32F), 1e-5);
  options.ratio = 0.6F;
  matches = MatchDescriptors(query, train, DescriptorType::kFloat, options);
  ASSERT_TRUE(matches.ok());
  EXPECT_TRUE(matches->empty());
}

TEST(DescriptorMatcherTest, TiesFailTheRatioTestAndOtherwiseKeepTheLowestIndex) {
  const cv::Mat train = Rows({{0, 0, 1, 0}, {1, 0, 0, 0}, {1, 0, 0, 0}});
  const cv::Mat query = Rows({{1, 0, 0, 0}});
  DescriptorMatchOptions options;
  Result<std::vector<Match>> matches = MatchDescriptors(query, train, DescriptorType::kFloat, options);
  ASSERT_TRUE(matches.ok());
  EXPECT_TRUE(matches->empty());
  options.ratio = 1.0F;
  matches = MatchDescriptors(query, train, DescriptorType::kFloat, options);
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 1U);
  EXPECT_EQ((*matches)[0].train, 1);
  EXPECT_EQ((*matches)[0].distance, 0.0F);
}

TEST(DescriptorMatcherTest, MutualCheckKeepsOnlyTheNearestQuery) {
  const cv::Mat train = Rows({{1, 0, 0, 0}, {0, 0, 0, 1}});
  const cv::Mat query = Rows({{0.9F, 0.1F, 0, 0}, {0.7F, 0.3F, 0, 0}});
  DescriptorMatchOptions options;
  options.ratio = 1.0F;
  options.mutual = true;
  Result<std::vector<Match>> matches = MatchDescriptors(query, train, DescriptorType::kFloat, options);
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 1U);
  EXPECT_EQ((*matches)[0].query, 0);
  options.mutual = false;
  matches = MatchDescriptors(query, train, DescriptorType::kFloat, options);
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 2U);
  EXPECT_EQ((*matches)[1].train, 0);
}

TEST(DescriptorMatcherTest, MaxDistanceRejectsFarMatches) {
  const cv::Mat train = Rows({{1, 0, 0, 0}});
  const cv::Mat query = Rows({{1, 0, 0, 0}, {0, 1, 0, 0}});
  DescriptorMatchOptions options;
  options.mutual = false;
  options.max_distance = 1.0F;  // the second query is sqrt(2) away
  const Result<std::vector<Match>> matches =
      MatchDescriptors(query, train, DescriptorType::kFloat, options);
  ASSERT_TRUE(matches.ok());
  ASSERT_EQ(matches->size(), 1U);
  EXPECT_EQ((*matches)[0].query, 0);
}

TEST(DescriptorMatcherTest, RejectsMismatchedInputs) {
  std::mt19937 rng(4);
  const cv::Mat floats = RandomUnitRows(5, 64, rng);
  const cv::Mat bits = RandomBits(5, rng);
  const DescriptorMatchOptions options;
  EXPECT_EQ(MatchDescriptors(bits, bits, DescriptorType::kFloat, options).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(MatchDescriptors(floats, floats, DescriptorType::kBinary, options).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(MatchDescriptors(floats, floats.colRange(0, 32).clone(), DescriptorType::kFloat,
                             options).status().code(),
            StatusCode::kInvalidArgument);
  DescriptorMatchOptions bad;
  bad.ratio = 2.0F;
  EXPECT_FALSE(MatchDescriptors(floats, floats, DescriptorType::kFloat, bad).ok());

  FeatureSet a;
  a.descriptors = floats;
  a.keypoints.resize(5);
  a.model = "xfeat";
  FeatureSet b;
  b.descriptors = bits;
  b.keypoints.resize(5);
  b.descriptor_type = DescriptorType::kBinary;
  b.model = "orb";
  const Result<std::vector<Match>> mixed = MatchFeatures(a, b, options);
  ASSERT_FALSE(mixed.ok());
  EXPECT_THAT(mixed.status().message(), ::testing::HasSubstr("orb"));
  EXPECT_TRUE(MatchFeatures(a, a, options).ok());
}

TEST(DescriptorMatcherTest, EmptyInputsGiveNoMatches) {
  std::mt19937 rng(5);
  const cv::Mat bits = RandomBits(4, rng);
  const Result<std::vector<Match>> a =
      MatchDescriptors(cv::Mat(), bits, DescriptorType::kBinary, DescriptorMatchOptions());
  const Result<std::vector<Match>> b =
      MatchDescriptors(bits, cv::Mat(0, 32, CV_8U), DescriptorType::kBinary, DescriptorMatchOptions());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(a->empty());
  EXPECT_TRUE(b->empty());
}

}  // namespace
}  // namespace vloc
