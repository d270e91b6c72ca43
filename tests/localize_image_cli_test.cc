// `vloc localize-image` as a user runs it: every bad input is one line on stderr naming the file
// or flag and the problem, with the README's exit code (2 invalid argument, 3 bad input file),
// before any image is processed.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "vloc/map/map_io.h"
#include "vloc/map/synthetic_map.h"
#include "vloc/testing/test_data.h"
#include "vloc_cli.h"

namespace vloc {
namespace {

using testing::CountLines;
using testing::RunResult;
using testing::RunVloc;
using testing::Slurp;

class LocalizeImageCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("localize_image_cli_data");
    map_ = dir_ + "/map.vmap";
    ASSERT_TRUE(SaveMap(MakeSyntheticMap({}), map_).ok());
    image_ = dir_ + "/image.png";
    ASSERT_TRUE(cv::imwrite(image_, cv::Mat(480, 640, CV_8UC1, cv::Scalar(90))));
  }
  // Exit code `code` and one line on stderr that contains `text`.
  static void ExpectError(const RunResult& run, int code, const std::string& text) {
    EXPECT_EQ(run.exit_code, code) << run.err;
    EXPECT_EQ(CountLines(run.err), 1) << run.err;
    EXPECT_NE(run.err.find(text), std::string::npos) << run.err;
  }
  std::string dir_, map_, image_;
};

TEST_F(LocalizeImageCli, MissingMapIsABadInputNamingTheFile) {
  ExpectError(RunVloc("localize-image --map " + dir_ + "/none.vmap " + image_ + " --camera pinhole:400,400,320,240"),
              3, "none.vmap");
}

TEST_F(LocalizeImageCli, CorruptMapIsABadInputNamingTheFile) {
  const std::string bytes = Slurp(map_);
  const std::string corrupt = dir_ + "/corrupt.vmap";
  std::ofstream(corrupt, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  ExpectError(RunVloc("localize-image --map " + corrupt + " " + image_ + " --camera pinhole:400,400,320,240"),
              3, "corrupt.vmap");
}

TEST_F(LocalizeImageCli, EmptyMapIsRefused) {
  MapMetadata meta;
  meta.feature_model = "xfeat";
  meta.descriptor_dim = 64;
  meta.cameras.push_back(Camera::Pinhole(640, 480, 400, 400, 319.5, 239.5));
  const std::string empty = dir_ + "/empty.vmap";
  ASSERT_TRUE(SaveMap(PriorMap(meta), empty).ok());
  ExpectError(RunVloc("localize-image --map " + empty + " " + image_ + " --camera pinhole:400,400,320,240"),
              2, "the map is empty");
}

TEST_F(LocalizeImageCli, FeaturesOtherThanTheMapsAreRefused) {
  ExpectError(RunVloc("localize-image --map " + map_ + " " + image_ + " --camera pinhole:400,400,320,240 --features orb"),
              2, "holds xfeat features, not orb");
}

TEST_F(LocalizeImageCli, BadCalibrationsAreOneLineErrors) {
  ExpectError(RunVloc("localize-image --map " + map_ + " " + image_ + " --camera pinhole:400,x,320,240"), 2,
              "'x' is not a number");
  ExpectError(RunVloc("localize-image --map " + map_ + " " + image_ + " --camera pinhole:-4,400,320,240"), 2,
              "fx and fy must be > 0");
  ExpectError(RunVloc("localize-image --map " + map_ + " " + image_ + " --camera " + dir_ + "/nothing.txt"), 3,
              "nothing.txt");
  const std::string cameras = testing::WriteTextFile(dir_, "cameras.txt", "1 FANCY 640 480 1 2 3\n");
  ExpectError(RunVloc("localize-image --map " + map_ + " " + image_ + " --camera " + cameras), 3,
              "cameras.txt:1: unknown camera model FANCY");
}

TEST_F(LocalizeImageCli, ImageOfAnotherSizeThanTheCalibrationIsRefused) {
  VLOC_MODEL_OR_SKIP(model, "xfeat.onnx");
  const std::string cameras =
      testing::WriteTextFile(dir_, "cameras_small.txt", "1 PINHOLE 320 240 200 200 160 120\n");
  ExpectError(RunVloc("localize-image --map " + map_ + " " + image_ + " --camera " + cameras), 2,
              "size 640x480 differs from the calibration's 320x240");
}

TEST_F(LocalizeImageCli, BadFlagsAreInvalidArguments) {
  ExpectError(RunVloc("localize-image --map " + map_ + " " + image_), 2, "images need --camera");
  ExpectError(RunVloc("localize-image --map " + map_), 2, "give either images");
  ExpectError(RunVloc("localize-image --map " + map_ + " " + image_ + " --camera pinhole:400,400,320,240 --prior 1,2,3"),
              2, "--prior: expected tx,ty,tz,qx,qy,qz,qw");
  ExpectError(RunVloc("localize-image --map " + map_ + " " + image_ +
                      " --camera pinhole:400,400,320,240 --json " + dir_ + "/no/such/folder/out.json"),
              2, "does not exist");
  ExpectError(RunVloc("localize-image --map " + map_ + " " + dir_ + "/missing.png --camera pinhole:400,400,320,240"),
              3, "missing.png");
}

TEST_F(LocalizeImageCli, MapWithoutVocabularyNeedsAPrior) {
  VLOC_MODEL_OR_SKIP(model, "xfeat.onnx");
  // The synthetic map has global descriptors but no vocabulary, as maps of format 1.0.
  const RunResult run =
      RunVloc("localize-image --map " + map_ + " " + image_ + " --camera pinhole:450,450,319.5,239.5");
  ExpectError(run, 2, "no global-descriptor vocabulary");
  // With a prior the same map is used; a uniform image has no features to match: not localized.
  const std::string json = dir_ + "/out.json";
  const RunResult with_prior = RunVloc("localize-image --map " + map_ + " " + image_ +
                                       " --camera pinhole:450,450,319.5,239.5 --prior 0,0,0,0,0,0,1 --json " + json);
  EXPECT_EQ(with_prior.exit_code, 0) << with_prior.err;
  EXPECT_NE(with_prior.out.find("not localized"), std::string::npos) << with_prior.out;
  const std::string text = Slurp(json);
  EXPECT_NE(text.find("\"localized\": false"), std::string::npos) << text;
  EXPECT_NE(text.find("\"reason\""), std::string::npos) << text;
}

}  // namespace
}  // namespace vloc
