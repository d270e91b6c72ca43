// vloc_dataset_fuzz_seed OUT_DIR: writes the seed corpora of the dataset fuzzers, one folder per
// target (OUT_DIR/vloc_sequence_fuzzer, .../vloc_tum_fuzzer, ...), each a few small valid inputs
// in the layout of its target (parts joined by kFuzzFileSeparator, fuzz_files.h), so that the
// fuzzers start past the first checks of every reader. The contents follow the formats' own
// examples (EuRoC's V1_01 calibration, KITTI's calib.txt layout, TUM's list files).

#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "vloc/dataset/fuzz/fuzz_files.h"

namespace {

using vloc::fuzz::JoinFuzzInput;

struct Seeds {
  std::string target;
  std::vector<std::string> inputs;
};

std::string VlocYaml(const std::string& sensor, const std::string& extra) {
  return "format: vloc-sequence\nversion: 1\nname: fuzz\nsensor: " + sensor +
         "\ncamera: {model: pinhole, width: 64, height: 48, params: [50, 50, 32, 24]}\n" + extra +
         "frames: frames.txt\ngroundtruth: groundtruth.txt\n";
}

Seeds VlocSequenceSeeds() {
  const std::string groundtruth =
      "# timestamp tx ty tz qx qy qz qw\n0.0 0 0 0 0 0 0 1\n0.1 0.1 0 0 0 0 0.1 1\n";
  return {"vloc_sequence_fuzzer",
          {JoinFuzzInput({VlocYaml("mono", ""),
                          "# timestamp_s left\n0.0 left/000000.png\n0.1 left/000001.png\n",
                          groundtruth}),
           JoinFuzzInput({VlocYaml("stereo", "stereo: {baseline_m: 0.12}\n"),
                          "0.0 left/000000.png right/000000.png\n0.1 left/000001.png "
                          "right/000001.png\n",
                          groundtruth}),
           JoinFuzzInput(
               {VlocYaml("rgbd", "depth: {scale: 5000}\nrolling_shutter: {readout_s: 0.02}\n"),
                "0.0 left/000000.png depth/000000.png\n", ""}),
           JoinFuzzInput({"format: vloc-sequence\nversion: 1\nsensor: mono\ncamera:\n  model: "
                          "radtan\n  width: 64\n  height: 48\n  params: [50, 50, 32, 24, 0.01, "
                          "0.001, 0, 0]\nframes: frames.txt\n",
                          "0.5 left/a.png\n"})}};
}

Seeds TumSeeds() {
  const std::string rgb =
      "# color images\n# timestamp filename\n1305031102.175304 rgb/1305031102.175304.png\n"
      "1305031102.211214 rgb/1305031102.211214.png\n1305031102.243211 rgb/1305031102.243211.png\n";
  const std::string depth =
      "# depth maps\n1305031102.160407 depth/1305031102.160407.png\n"
      "1305031102.194330 depth/1305031102.194330.png\n1305031102.226738 "
      "depth/1305031102.226738.png\n";
  const std::string groundtruth =
      "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n"
      "1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 -0.3311 -0.3986\n"
      "1305031098.6758 1.3543 0.6306 1.6360 0.6129 0.5966 -0.3316 -0.3980\n";
  return {"vloc_tum_fuzzer",
          {JoinFuzzInput({rgb, depth, groundtruth}), JoinFuzzInput({rgb, depth})}};
}

std::string EurocSensorYaml(bool right, bool small) {
  const std::string t_bs =
      right ? "[0.0125552670891, -0.999755099723, 0.0182237714554, -0.0198435579556,\n"
              "  0.999598781151, 0.0130119051815, 0.0251588363115, 0.0453689425024,\n"
              " -0.0253898008918, 0.0179005838253, 0.999517347078, 0.00786212447038,\n"
              "  0.0, 0.0, 0.0, 1.0]"
            : "[0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,\n"
              "  0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,\n"
              " -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,\n"
              "  0.0, 0.0, 0.0, 1.0]";
  const std::string intrinsics = small ? (right ? "[45.7587, 45.6134, 37.9999, 25.5238]"
                                                : "[45.8654, 45.7296, 36.7215, 24.8375]")
                                       : (right ? "[457.587, 456.134, 379.999, 255.238]"
                                                : "[458.654, 457.296, 367.215, 248.375]");
  const std::string distortion = right ? "[-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05]"
                                       : "[-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]";
  return std::string("%YAML:1.0\nsensor_type: camera\ncomment: VI-Sensor cam") +
         (right ? "1" : "0") + "\nT_BS:\n  cols: 4\n  rows: 4\n  data: " + t_bs +
         "\nrate_hz: 20\nresolution: " + (small ? "[75, 48]" : "[752, 480]") +
         "\ncamera_model: pinhole\nintrinsics: " + intrinsics +
         "\ndistortion_model: radial-tangential\ndistortion_coefficients: " + distortion + "\n";
}

Seeds EurocSeeds() {
  const std::string images =
      "#timestamp [ns],filename\n1403715273262142976,1403715273262142976.png\n"
      "1403715273312143104,1403715273312143104.png\n";
  const std::string state =
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z []\n1403715273262142976,0.878612,2.142470,0.947262,0.060514,-0.828459,-0.058956,"
      "-0.553641,0.009474,-0.014009,-0.002145\n";
  const std::string left_cam =
      "#timestamp,x,y,z,qw,qx,qy,qz\n1403715273262142976.000,0.87,2.14,0.94,0.06,-0.82,-0.05,"
      "-0.55\n";
  return {"vloc_euroc_fuzzer",
          {JoinFuzzInput({EurocSensorYaml(false, true), images}),
           JoinFuzzInput(
               {EurocSensorYaml(false, true), images, EurocSensorYaml(true, true), images, state}),
           JoinFuzzInput({EurocSensorYaml(false, false), images, EurocSensorYaml(true, false),
                          images, "", left_cam})}};
}

Seeds KittiSeeds() {
  const std::string calib =
      "P0: 2.000000000000e+01 0.000000000000e+00 1.600000000000e+01 0.000000000000e+00 "
      "0.000000000000e+00 2.000000000000e+01 1.200000000000e+01 0.000000000000e+00 "
      "0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 0.000000000000e+00\n"
      "P1: 2.000000000000e+01 0 1.600000000000e+01 -1.080000000000e+01 0 2.000000000000e+01 "
      "1.200000000000e+01 0 0 0 1 0\n";
  const std::string times = "0.000000e+00\n1.036000e-01\n2.072000e-01\n";
  const std::string poses =
      "1 0 0 0 0 1 0 0 0 0 1 0\n"
      "9.999978e-01 5.272628e-04 -2.066935e-03 -4.690294e-02 -5.296506e-04 9.999992e-01 "
      "-1.154865e-03 -2.839928e-02 2.066324e-03 1.155958e-03 9.999971e-01 8.586941e-01\n"
      "1 0 0 0.1 0 1 0 0 0 0 1 1.7\n";
  return {"vloc_kitti_fuzzer",
          {JoinFuzzInput({calib, times, poses}), JoinFuzzInput({calib, times, poses, "stereo"}),
           JoinFuzzInput({calib, times})}};
}

Seeds FourSeasonsSeeds() {
  const std::string times =
      "1602074877357449216 1602074877.357449216 5.1\n1602074877390782976 "
      "1602074877.390782976 5.1\n1602074877424116992 1602074877.424116992 5.2\n";
  const std::string gnss =
      "# timestamp, tx, ty, tz, qx, qy, qz, qw, scale, fusion_quality, v3\n"
      "1602074877357449216, 0.10, 0.02, 0.30, 0.5, -0.5, 0.5, -0.5, 1.52, 1, 0\n"
      "1602074877424116992, 0.11, 0.02, 0.41, 0.5, -0.5, 0.5, -0.5, 1.52, 1, 0\n";
  const std::string transformations =
      "# transform_S_AS: tx,ty,tz,qx,qy,qz,qw\n0,0,0,0.001,0.002,0.003,1\n"
      "# TS_cam_imu:\n0.17,-0.01,-0.05,0.5,-0.5,0.5,0.5\n"
      "# transform_w_gpsw:\n0,0,0,0,0,0.7,0.7\n"
      "# transform_gps_imu:\n0.1,0.2,0.3,0,0,0,1\n"
      "# transform_e_gpsw:\n4164000.1,856000.2,4742000.3,0.3,0.2,0.5,0.78\n"
      "# GNSS scale:\n1.0\n";
  const std::string calib =
      "Pinhole 501.47 501.47 421.75 167.66 0 0 0 0\n1280 720\ncrop\n800 400\n";
  const std::string stereo = "1 0 0 -0.30049616\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  return {"vloc_fourseasons_fuzzer",
          {JoinFuzzInput({times, gnss, transformations, calib, calib, stereo}),
           JoinFuzzInput({times, "", "", calib, calib, stereo})}};
}

Seeds TrajectorySeeds() {
  return {"vloc_trajectory_fuzzer",
          {"# timestamp tx ty tz qx qy qz qw\n1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 "
           "-0.3311 -0.3986\n1305031098.6758 1.3543 0.6306 1.6360 0.6129 0.5966 -0.3316 -0.3980\n",
           "#timestamp [ns],p_x [m],p_y [m],p_z [m],q_w [],q_x [],q_y [],q_z []\n"
           "1403715273262142976,0.878612,2.142470,0.947262,0.060514,-0.828459,-0.058956,-0.553641\n"
           "1403715273267142912.000,0.878,2.142,0.947,0.0605,-0.8284,-0.0589,-0.5536,0.1,0.2\n",
           JoinFuzzInput({"1 0 0 0 0 1 0 0 0 0 1 0\n9.999978e-01 5.272628e-04 -2.066935e-03 "
                          "-4.690294e-02 -5.296506e-04 9.999992e-01 -1.154865e-03 -2.839928e-02 "
                          "2.066324e-03 1.155958e-03 9.999971e-01 8.586941e-01\n",
                          "0.000000e+00\n1.036000e-01\n"})}};
}

std::string Encode(const std::string& extension, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  cv::imencode(extension, image, bytes);
  return std::string(bytes.begin(), bytes.end());
}

Seeds ImageSeeds() {
  cv::Mat gray(12, 16, CV_8UC1);
  cv::randu(gray, 0, 255);
  cv::Mat colour(12, 16, CV_8UC3);
  cv::randu(colour, 0, 255);
  cv::Mat depth(12, 16, CV_16UC1);
  cv::randu(depth, 0, 20000);
  return {"vloc_image_fuzzer",
          {Encode(".png", gray), Encode(".png", colour), Encode(".png", depth),
           Encode(".jpg", gray), Encode(".jpg", colour), Encode(".pgm", gray),
           Encode(".ppm", colour), Encode(".bmp", colour)}};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const std::vector<Seeds> all = {VlocSequenceSeeds(), TumSeeds(),         EurocSeeds(),
                                  KittiSeeds(),        FourSeasonsSeeds(), TrajectorySeeds(),
                                  ImageSeeds()};
  for (const Seeds& seeds : all) {
    if (!vloc::fuzz::WriteSeeds(dir, seeds.target, seeds.inputs)) return 1;
  }
  return 0;
}
