// Backends on a tiny hand-written ONNX model (always) and on the real models (skipped when absent):
// they load once, reject bad files with a clear Status, and agree with each other.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "vloc/features/inference_backend.h"
#include "vloc/features/learned_extractor.h"
#include "vloc/features/model_registry.h"
#include "vloc/features/onnx_test_model.h"
#include "vloc/testing/test_data.h"

namespace vloc {
namespace {

std::string WriteBytes(const std::string& name, const std::string& bytes) {
  const std::string dir = testing::MakeTempDir("vloc_backend_test");
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::vector<BackendType> BuiltBackends() {
  std::vector<BackendType> types = {BackendType::kOpenCvDnn};
  if (BackendAvailable(BackendType::kOnnxRuntime)) types.push_back(BackendType::kOnnxRuntime);
  return types;
}

// ReLU(conv) with kernel = stride = s, computed directly.
std::vector<float> ReferenceConv(const std::vector<float>& input, int h, int w, int dim, int s,
                                 const std::vector<float>& weights) {
  const int oh = h / s;
  const int ow = w / s;
  std::vector<float> out(static_cast<size_t>(dim) * oh * ow);
  const float* bias = weights.data() + static_cast<size_t>(dim) * 3 * s * s;
  for (int d = 0; d < dim; ++d) {
    for (int r = 0; r < oh; ++r) {
      for (int c = 0; c < ow; ++c) {
        double acc = bias[d];
        for (int ch = 0; ch < 3; ++ch) {
          for (int ky = 0; ky < s; ++ky) {
            for (int kx = 0; kx < s; ++kx) {
              acc += weights[((d * 3 + ch) * s + ky) * s + kx] *
                     input[(static_cast<size_t>(ch) * h + r * s + ky) * w + c * s + kx];
            }
          }
        }
        out[(static_cast<size_t>(d) * oh + r) * ow + c] = std::max(0.0F, static_cast<float>(acc));
      }
    }
  }
  return out;
}

// Keypoints found by both sets (same pixel) and the smallest descriptor cosine among them. Float
// differences between engines can swap near-equal candidates, so sets are compared, not orders.
void CompareFeatureSets(const FeatureSet& a, const FeatureSet& b, int* common,
                        double* worst_cosine) {
  *common = 0;
  *worst_cosine = 1.0;
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < b.size(); ++j) {
      if (a.keypoints[i].x == b.keypoints[j].x && a.keypoints[i].y == b.keypoints[j].y) {
        ++*common;
        *worst_cosine = std::min(*worst_cosine, a.descriptors.row(static_cast<int>(i))
                                                    .dot(b.descriptors.row(static_cast<int>(j))));
        break;
      }
    }
  }
}

TEST(BackendTest, TinyModelRunsOnEveryBackendAndMatchesReference) {
  const int dim = 16;
  const int stride = 4;
  const std::string path = WriteBytes("tiny_d2net.onnx", testing::TinyD2NetModelBytes(dim, stride, 3));
  const std::vector<float> weights = testing::TinyD2NetWeights(dim, stride, 3);
  const int h = 24;
  const int w = 32;
  std::vector<float> input(3 * h * w);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> uniform(0.0F, 1.0F);
  for (float& v : input) v = uniform(rng);
  const std::vector<float> expected = ReferenceConv(input, h, w, dim, stride, weights);
  for (const BackendType type : BuiltBackends()) {
    SCOPED_TRACE(BackendTypeName(type));
    auto backend = CreateInferenceBackend(type, path, BackendOptions());
    ASSERT_TRUE(backend.ok()) << backend.status().ToString();
    ASSERT_EQ((*backend)->output_names(), std::vector<std::string>{"dense_features"});
    std::vector<TensorView> outputs;
    for (int run = 0; run < 2; ++run) {  // the second run reuses the bound buffers
      ASSERT_TRUE((*backend)->Run(input.data(), {1, 3, h, w}, &outputs).ok());
      ASSERT_EQ(outputs.size(), 1U);
      ASSERT_EQ(outputs[0].shape, (std::vector<int64_t>{1, dim, h / stride, w / stride}));
      for (size_t i = 0; i < expected.size(); ++i) {
        ASSERT_NEAR(outputs[0].data[i], expected[i], 1e-4) << "element " << i;
      }
    }
    // A new input size works too.
    std::vector<float> bigger(3 * 2 * h * w, 0.5F);
    ASSERT_TRUE((*backend)->Run(bigger.data(), {1, 3, 2 * h, w}, &outputs).ok());
    EXPECT_EQ(outputs[0].shape[2], 2 * h / stride);
  }
}

TEST(BackendTest, TinyD2NetThroughTheExtractor) {
  const std::string path = WriteBytes("d2net.onnx", testing::TinyD2NetModelBytes(16, 4, 9));
  cv::Mat image(70, 90, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(image, image, cv::Size(5, 5), 1.5);
  LearnedExtractorOptions options;
  options.model = LearnedModel::kD2Net;
  options.selection.max_keypoints = 50;
  std::vector<FeatureSet> results;
  for (const BackendType type : BuiltBackends()) {
    auto backend = CreateInferenceBackend(type, path, BackendOptions());
    ASSERT_TRUE(backend.ok()) << backend.status().ToString();
    auto extractor = LearnedExtractor::Create(options, std::move(*backend));
    ASSERT_TRUE(extractor.ok()) << extractor.status().ToString();
    auto features = (*extractor)->Extract(image);
    ASSERT_TRUE(features.ok()) << features.status().ToString();
    EXPECT_GT(features->size(), 10U);
    EXPECT_EQ((*extractor)->descriptor_map().stride, 8);
    EXPECT_EQ((*extractor)->descriptor_map().dim, 16);
    results.push_back(std::move(*features));
  }
  if (results.size() < 2) {
    GTEST_SKIP() << "this build has one inference backend (no ONNX Runtime): the agreement of "
                    "ONNX Runtime and OpenCV DNN is not checked";
  }
  ASSERT_EQ(results[0].size(), results[1].size());
  int common = 0;
  double worst_cosine = 0.0;
  CompareFeatureSets(results[0], results[1], &common, &worst_cosine);
  EXPECT_GE(common, static_cast<int>(0.95 * results[0].size()));
  EXPECT_GT(worst_cosine, 0.9999);
}

TEST(BackendTest, MissingAndInvalidModelFilesGiveClearStatus) {
  const std::string garbage = WriteBytes("garbage.onnx", "this is not an onnx model");
  for (const BackendType type : BuiltBackends()) {
    SCOPED_TRACE(BackendTypeName(type));
    auto missing = CreateInferenceBackend(type, garbage + ".absent", BackendOptions());
    ASSERT_FALSE(missing.ok());
    EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
    EXPECT_NE(missing.status().message().find(".absent"), std::string::npos);
    auto invalid = CreateInferenceBackend(type, garbage, BackendOptions());
    ASSERT_FALSE(invalid.ok());
    EXPECT_EQ(invalid.status().code(), StatusCode::kDataLoss);
    EXPECT_NE(invalid.status().message().find("garbage.onnx"), std::string::npos);
    EXPECT_EQ(invalid.status().message().find('\n'), std::string::npos);
  }
  BackendOptions bad;
  bad.num_threads = 0;
  EXPECT_EQ(CreateInferenceBackend(BackendType::kOpenCvDnn, garbage, bad).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseBackendType("tensorrt").status().code(), StatusCode::kInvalidArgument);
}

TEST(BackendTest, ModelNamesResolveInTheModelFolder) {
  const std::string dir = testing::MakeTempDir("vloc_model_dir");
  auto missing = ResolveModelFile(LearnedModel::kXFeat, dir);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("xfeat.onnx"), std::string::npos);
  std::ofstream(dir + "/xfeat.onnx") << "x";
  auto found = ResolveModelFile(LearnedModel::kXFeat, dir);
  ASSERT_TRUE(found.ok());
  EXPECT_EQ(*found, dir + "/xfeat.onnx");
  // A non-model file named like one is caught at load time.
  auto extractor =
      CreateLearnedExtractor(LearnedExtractorOptions(), BackendType::kOpenCvDnn, {}, dir);
  EXPECT_EQ(extractor.status().code(), StatusCode::kDataLoss);
}

// A multi-input model (LighterGlue): ONNX Runtime runs it by named inputs, with an int64 output;
// the single-input Run and a missing or unknown input fail with a Status naming the problem.
TEST(BackendTest, NamedInputsAndInt64OutputsOnLighterGlue) {
  VLOC_MODEL_OR_SKIP(path, "lighterglue_xfeat_L3.onnx");
  if (!BackendAvailable(BackendType::kOnnxRuntime)) GTEST_SKIP() << "no ONNX Runtime in this build";
  auto backend = CreateInferenceBackend(BackendType::kOnnxRuntime, path, BackendOptions());
  ASSERT_TRUE(backend.ok()) << backend.status().ToString();
  InferenceBackend& glue = **backend;
  EXPECT_EQ(glue.input_names().size(), 4U);
  // Identical keypoint sets with distinct descriptors: LighterGlue pairs each point with itself.
  constexpr int kPoints = 64;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.9F, 0.9F);
  std::vector<float> kpts(2 * kPoints);
  for (float& v : kpts) v = u(rng);
  cv::Mat desc(kPoints, 64, CV_32F);
  cv::randn(desc, 0.0, 1.0);
  for (int i = 0; i < kPoints; ++i) cv::normalize(desc.row(i), desc.row(i));
  const std::vector<int64_t> kpts_shape = {1, kPoints, 2};
  const std::vector<int64_t> desc_shape = {1, kPoints, 64};
  std::vector<InferenceBackend::NamedInput> inputs = {{"desc1", desc.ptr<float>(), desc_shape},
                                                      {"kpts0", kpts.data(), kpts_shape},
                                                      {"desc0", desc.ptr<float>(), desc_shape},
                                                      {"kpts1", kpts.data(), kpts_shape}};
  std::vector<TensorView> outputs;
  const Status run = glue.RunNamed(inputs, &outputs);
  ASSERT_TRUE(run.ok()) << run.ToString();
  ASSERT_EQ(outputs.size(), glue.output_names().size());
  const size_t mi = static_cast<size_t>(
      std::find(glue.output_names().begin(), glue.output_names().end(), "matches") -
      glue.output_names().begin());
  ASSERT_LT(mi, outputs.size());
  const TensorView& matches = outputs[mi];
  ASSERT_EQ(matches.element, TensorElement::kInt64);
  ASSERT_EQ(matches.shape.back(), 2);
  const int64_t m = matches.num_elements() / 2;
  EXPECT_GT(m, kPoints / 2);
  int identical = 0;
  for (int64_t i = 0; i < m; ++i) identical += matches.int64_data[2 * i] == matches.int64_data[2 * i + 1];
  EXPECT_EQ(identical, m);

  std::vector<TensorView> unused;
  const Status single = glue.Run(kpts.data(), kpts_shape, &unused);
  EXPECT_EQ(single.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(single.message().find("4 inputs"), std::string::npos) << single.ToString();
  inputs.pop_back();
  const Status missing = glue.RunNamed(inputs, &unused);
  EXPECT_EQ(missing.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(missing.message().find("'kpts1' not given"), std::string::npos) << missing.ToString();
  inputs.push_back({"keypoints", kpts.data(), kpts_shape});
  const Status unknown = glue.RunNamed(inputs, &unused);
  EXPECT_NE(unknown.message().find("no input 'keypoints'"), std::string::npos)
      << unknown.ToString();
}

// Real models: both backends give the same keypoints and close descriptors at a small size.
class RealModelAgreementTest : public ::testing::TestWithParam<LearnedModel> {};

TEST_P(RealModelAgreementTest, OrtAndOpenCvAgree) {
  const LearnedModel model = GetParam();
  VLOC_MODEL_OR_SKIP(path, GetModelSpec(model).file_name);
  VLOC_DATA_OR_SKIP(image_path, "hpatches_v_churchill/1.png");
  if (!BackendAvailable(BackendType::kOnnxRuntime)) GTEST_SKIP() << "built without ONNX Runtime";
  cv::Mat image = cv::imread(image_path, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  cv::resize(image, image, cv::Size(160, 208), 0, 0, cv::INTER_AREA);
  LearnedExtractorOptions options;
  options.model = model;
  options.selection.max_keypoints = 200;
  std::vector<FeatureSet> results;
  for (const BackendType type : {BackendType::kOnnxRuntime, BackendType::kOpenCvDnn}) {
    auto backend = CreateInferenceBackend(type, path, BackendOptions());
    ASSERT_TRUE(backend.ok()) << backend.status().ToString();
    auto extractor = LearnedExtractor::Create(options, std::move(*backend));
    ASSERT_TRUE(extractor.ok()) << extractor.status().ToString();
    auto features = (*extractor)->Extract(image);
    ASSERT_TRUE(features.ok()) << features.status().ToString();
    ASSERT_GT(features->size(), 50U);
    results.push_back(std::move(*features));
  }
  int common = 0;
  double worst_cosine = 0.0;
  CompareFeatureSets(results[0], results[1], &common, &worst_cosine);
  EXPECT_GE(common, static_cast<int>(0.95 * results[0].size()));
  EXPECT_GT(worst_cosine, 0.999);
}

INSTANTIATE_TEST_SUITE_P(Models, RealModelAgreementTest,
                         ::testing::Values(LearnedModel::kXFeat, LearnedModel::kSuperPoint,
                                           LearnedModel::kAlikeT, LearnedModel::kDisk),
                         [](const auto& info) { return std::string(LearnedModelName(info.param)); });

}  // namespace
}  // namespace vloc
