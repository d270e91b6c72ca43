#include "vloc/map/global_descriptor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "vloc/map/map_index.h"
#include "vloc/map/synthetic_map.h"

namespace vloc {
namespace {

cv::Mat UnitRows(const cv::Mat& rows) {
  cv::Mat out = rows.clone();
  for (int r = 0; r < out.rows; ++r) cv::normalize(out.row(r), out.row(r));
  return out;
}

// "Places": each a set of 200 unit descriptors drawn around 12 of 40 shared word centres, so
// that places differ by which words they hold and how often, as images do.
struct Places {
  std::vector<cv::Mat> descriptors;
  std::vector<std::vector<int>> words;  // per place: the word of each row
};

Places MakePlaces(int num_places, int dim, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0F, 1.0F);
  cv::Mat centres(40, dim, CV_32F);
  for (int r = 0; r < centres.rows; ++r) {
    for (int c = 0; c < dim; ++c) centres.at<float>(r, c) = normal(rng);
  }
  centres = UnitRows(centres);
  Places places;
  for (int p = 0; p < num_places; ++p) {
    std::vector<int> vocabulary;
    for (int w = 0; w < 12; ++w) vocabulary.push_back(static_cast<int>(rng() % 40));
    cv::Mat rows(200, dim, CV_32F);
    std::vector<int> words;
    for (int r = 0; r < rows.rows; ++r) {
      const int word = vocabulary[rng() % vocabulary.size()];
      words.push_back(word);
      for (int c = 0; c < dim; ++c) {
        rows.at<float>(r, c) = centres.at<float>(word, c) + 0.25F * normal(rng);
      }
    }
    places.descriptors.push_back(UnitRows(rows));
    places.words.push_back(words);
  }
  return places;
}

// A new view of a place: the same words with fresh noise, a third of the rows replaced by
// clutter from a random other place.
cv::Mat Revisit(const Places& places, int place, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0F, 1.0F);
  const cv::Mat& original = places.descriptors[static_cast<size_t>(place)];
  cv::Mat rows = original.clone();
  for (int r = 0; r < rows.rows; ++r) {
    for (int c = 0; c < rows.cols; ++c) rows.at<float>(r, c) += 0.15F * normal(rng);
    if (r % 3 == 0) {
      const int other = static_cast<int>(rng() % places.descriptors.size());
      places.descriptors[static_cast<size_t>(other)].row(r).copyTo(rows.row(r));
    }
  }
  return UnitRows(rows);
}

double SquaredNorm(const std::vector<float>& v) {
  double n = 0;
  for (float a : v) n += static_cast<double>(a) * a;
  return n;
}

TEST(GlobalDescriptor, EmptyModelIsTheMeanOfFloatAndBinaryRows) {
  const GlobalDescriptorModel empty;
  ASSERT_TRUE(empty.empty());
  EXPECT_EQ(empty.output_dim(), 0);
  const cv::Mat rows = (cv::Mat_<float>(2, 2) << 1, 0, 0, 1);
  const std::vector<float> g = ComputeGlobalDescriptor(empty, rows, DescriptorType::kFloat);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_NEAR(g[0], std::sqrt(0.5F), 1e-6F);
  EXPECT_NEAR(g[1], std::sqrt(0.5F), 1e-6F);
  const cv::Mat bits = (cv::Mat_<uchar>(1, 1) << 0x01);
  const std::vector<float> b = ComputeGlobalDescriptor(empty, bits, DescriptorType::kBinary);
  ASSERT_EQ(b.size(), 8u);
  EXPECT_GT(b[0], 0.0F);
  EXPECT_LT(b[1], 0.0F);
  EXPECT_TRUE(ComputeGlobalDescriptor(empty, cv::Mat(), DescriptorType::kFloat).empty());
  // method mean trains nothing.
  GlobalDescriptorOptions mean;
  mean.method = GlobalDescriptorMethod::kMean;
  const auto model = TrainGlobalDescriptorModel({rows}, DescriptorType::kFloat, mean);
  ASSERT_TRUE(model.ok());
  EXPECT_TRUE(model->empty());
}

TEST(GlobalDescriptor, VladRetrievesTheRevisitedPlaceFirst) {
  const Places places = MakePlaces(30, 32, 3);
  GlobalDescriptorOptions options;
  options.clusters = 16;
  options.output_dims = 20;
  const auto model =
      TrainGlobalDescriptorModel(places.descriptors, DescriptorType::kFloat, options);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->clusters(), 16);
  EXPECT_EQ(model->input_dim(), 32);
  EXPECT_EQ(model->output_dim(), 20);
  EXPECT_TRUE(model->Validate().ok());

  // A map whose keyframes carry the places' descriptors.
  SyntheticMapOptions map_options;
  map_options.num_keyframes = 30;
  PriorMap map = MakeSyntheticMap(map_options);
  PriorMap with_vlad(map.metadata());
  for (size_t i = 0; i < map.keyframes().size(); ++i) {
    MapKeyframe keyframe = map.keyframes()[i];
    keyframe.global_descriptor =
        ComputeGlobalDescriptor(*model, places.descriptors[i], DescriptorType::kFloat);
    ASSERT_EQ(keyframe.global_descriptor.size(), 20u);
    EXPECT_NEAR(SquaredNorm(keyframe.global_descriptor), 1.0, 1e-5);
    ASSERT_TRUE(with_vlad.AddKeyframe(std::move(keyframe)).ok());
  }
  with_vlad.SetGlobalDescriptorModel(*model);
  const MapIndex index(with_vlad);
  for (int place = 0; place < 30; ++place) {
    const std::vector<float> query =
        ComputeGlobalDescriptor(with_vlad.global_descriptor_model(),
                                Revisit(places, place, 100 + place), DescriptorType::kFloat);
    const auto retrieved = index.Retrieve(query, 1);
    ASSERT_EQ(retrieved.size(), 1u);
    EXPECT_EQ(retrieved[0].id, with_vlad.keyframes()[static_cast<size_t>(place)].id)
        << "place " << place;
  }
}

TEST(GlobalDescriptor, MultipleAssignmentStillRetrievesTheRevisitedPlace) {
  const Places places = MakePlaces(20, 32, 4);
  GlobalDescriptorOptions options;
  options.clusters = 16;
  options.output_dims = 19;
  options.assignments = 3;
  const auto model =
      TrainGlobalDescriptorModel(places.descriptors, DescriptorType::kFloat, options);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->assignments, 3);
  std::vector<std::vector<float>> database;
  for (const cv::Mat& rows : places.descriptors) {
    database.push_back(ComputeGlobalDescriptor(*model, rows, DescriptorType::kFloat));
  }
  for (int place = 0; place < 20; ++place) {
    const std::vector<float> query = ComputeGlobalDescriptor(
        *model, Revisit(places, place, 200 + place), DescriptorType::kFloat);
    int best = -1;
    double best_similarity = -2;
    for (size_t i = 0; i < database.size(); ++i) {
      double similarity = 0;
      for (size_t d = 0; d < query.size(); ++d) similarity += query[d] * database[i][d];
      if (similarity > best_similarity) {
        best_similarity = similarity;
        best = static_cast<int>(i);
      }
    }
    EXPECT_EQ(best, place);
  }
  options.assignments = 0;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(GlobalDescriptor, TrainingIsDeterministicForASeed) {
  const Places places = MakePlaces(12, 16, 5);
  GlobalDescriptorOptions options;
  options.clusters = 8;
  options.output_dims = 6;
  options.max_training_descriptors = 1000;  // exercises the seeded subsample
  const auto a = TrainGlobalDescriptorModel(places.descriptors, DescriptorType::kFloat, options);
  const auto b = TrainGlobalDescriptorModel(places.descriptors, DescriptorType::kFloat, options);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->centroids, b->centroids);
  EXPECT_EQ(a->pca_projection, b->pca_projection);
  EXPECT_EQ(a->pca_whitening, b->pca_whitening);
  options.seed = 2;
  const auto c = TrainGlobalDescriptorModel(places.descriptors, DescriptorType::kFloat, options);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(a->centroids, c->centroids);
}

TEST(GlobalDescriptor, BinaryDescriptorsAsSignedBits) {
  std::mt19937 rng(9);
  std::vector<cv::Mat> keyframes;
  for (int k = 0; k < 6; ++k) {
    cv::Mat rows(50, 32, CV_8U);
    for (int r = 0; r < rows.rows; ++r) {
      for (int c = 0; c < rows.cols; ++c) rows.at<uchar>(r, c) = static_cast<uchar>(rng());
    }
    keyframes.push_back(rows);
  }
  GlobalDescriptorOptions options;
  options.clusters = 64;
  options.max_vlad_dims = 1024;  // 4 clusters of 256 bits
  options.output_dims = 100;     // capped at keyframes - 1
  const auto model = TrainGlobalDescriptorModel(keyframes, DescriptorType::kBinary, options);
  ASSERT_TRUE(model.ok()) << model.status().ToString();
  EXPECT_EQ(model->input_dim(), 256);
  EXPECT_EQ(model->output_dim(), 5);
  for (const cv::Mat& rows : keyframes) {
    const std::vector<float> g = ComputeGlobalDescriptor(*model, rows, DescriptorType::kBinary);
    ASSERT_EQ(g.size(), 5u);
    EXPECT_NEAR(SquaredNorm(g), 1.0, 1e-5);
  }
  // Without PCA the raw K·D VLAD.
  options.output_dims = 0;
  const auto raw = TrainGlobalDescriptorModel(keyframes, DescriptorType::kBinary, options);
  ASSERT_TRUE(raw.ok());
  EXPECT_FALSE(raw->has_pca());
  EXPECT_EQ(raw->output_dim(), 4 * 256);
}

TEST(GlobalDescriptor, BadOptionsAndInputsAreErrors) {
  GlobalDescriptorOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.clusters = 0;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.output_dims = -1;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.whitening_shrinkage = std::nan("");
  EXPECT_FALSE(options.Validate().ok());
  const cv::Mat floats(3, 4, CV_32F, cv::Scalar(0.5));
  const auto wrong_type = TrainGlobalDescriptorModel({floats}, DescriptorType::kBinary, {});
  ASSERT_FALSE(wrong_type.ok());
  EXPECT_EQ(wrong_type.status().code(), StatusCode::kInvalidArgument);
  // Fewer descriptors than clusters: K shrinks; no descriptors: the mean.
  const auto few = TrainGlobalDescriptorModel({floats}, DescriptorType::kFloat, {});
  ASSERT_TRUE(few.ok());
  EXPECT_EQ(few->clusters(), 3);
  EXPECT_FALSE(few->has_pca());  // one keyframe: no PCA
  const auto none = TrainGlobalDescriptorModel({cv::Mat()}, DescriptorType::kFloat, {});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
}

}  // namespace
}  // namespace vloc
