#pragma once

// vloc's own sequence folder format, version 1:
//   DIR/sequence.yaml     header (below)
//   DIR/frames.txt        one line per frame "timestamp_s left [right|depth]", paths relative to
//                         DIR: mono "t left/000000.png", stereo "t left/.. right/..", RGB-D
//                         "t left/.. depth/.."; '#' comments
//   DIR/groundtruth.txt   optional, TUM format, world_from_cam of the left camera
//   DIR/left/000000.png ..., DIR/right/..., DIR/depth/... (depth: 16-bit PNG, raw / scale = metres)
// sequence.yaml:
//   format: vloc-sequence
//   version: 1
//   name: day
//   sensor: stereo                 # stereo | rgbd | mono
//   camera: {model: pinhole, width: 640, height: 480, params: [fx, fy, cx, cy]}
//   stereo: {baseline_m: 0.12}     # stereo only (rectified: right = left moved +baseline in x)
//   depth: {scale: 1000.0}         # rgbd only; 0 = no depth
//   rolling_shutter: {readout_s: 0.02}  # optional: first to last row, top down; absent = global
//   frames: frames.txt
//   groundtruth: groundtruth.txt   # optional
// Any camera model of camera.h may be used (model names of CameraModelName). Unknown keys, a
// wrong format/version, a missing required key, or an invalid camera are errors naming the file.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vloc/dataset/image_degradation.h"
#include "vloc/dataset/sequence.h"

namespace vloc {

struct VlocSequenceHeader {
  std::string name;
  SensorType sensor = SensorType::kMono;
  Camera camera;             // camera of the left images (and the right ones for stereo)
  double baseline_m = 0.0;   // stereo only, > 0
  double depth_scale = 0.0;  // rgbd only, raw units per metre, > 0 (e.g. 1000 or 5000)
  double rolling_shutter_readout_s = 0.0;  // optional, >= 0 (SequenceCalibration)
  Status Validate() const;
};

bool LooksLikeVlocSequence(const std::string& dir);  // has sequence.yaml

Result<Sequence> ReadVlocSequence(const std::string& dir);

// Streams a sequence to disk: images are written as PNG when each frame is added, so a renderer
// need not hold the frames in memory; frames.txt, groundtruth.txt and finally sequence.yaml are
// written (atomically) by Finish(), so a folder without sequence.yaml is an unfinished write.
// Not thread-safe. An existing folder is reused; files of the same names are overwritten.
class VlocSequenceWriter {
 public:
  // Validates the header and creates DIR/left (and right/ or depth/).
  static Result<VlocSequenceWriter> Create(const std::string& dir, VlocSequenceHeader header);

  // Appends a frame. left (and right for stereo): 8-bit 1 or 3 channels of the camera's size;
  // depth (rgbd): CV_32FC1 metres (non-finite, <= 0 or beyond the 16-bit range -> 0 = no depth)
  // or CV_16UC1 raw units. Timestamps must not decrease. InvalidArgument for wrong images,
  // DataLoss when a PNG cannot be written.
  Status AddFrame(const Frame& frame);
  // Adds a ground-truth pose (any rate; timestamps must not decrease).
  Status AddReferencePose(const StampedPose& pose);

  Status Finish();
  size_t num_frames() const { return frame_lines_.size(); }

 private:
  VlocSequenceWriter() = default;
  Status WriteImage(const std::string& relative, const cv::Mat& image) const;

  std::string dir_;
  VlocSequenceHeader header_;
  std::vector<std::string> frame_lines_;
  std::optional<double> last_timestamp_s_;
  Trajectory reference_poses_;
  bool finished_ = false;
};

struct ConvertOptions {
  // Frames [first_frame, end_frame) are written (end beyond the sequence: to its end).
  size_t first_frame = 0;
  size_t end_frame = static_cast<size_t>(-1);
  // When set, the left and right images are degraded (image_degradation.h); depth is kept.
  std::optional<DegradationOptions> degradation;
};

// Writes the frames of `sequence` that the options select (decoding, rectifying, undistorting as
// LoadFrame does), degraded if asked, and its reference poses to `dir` in vloc's format.
// InvalidArgument when the range selects no frame or the degradation options are invalid.
Status ConvertToVlocSequence(const Sequence& sequence, const std::string& dir,
                             const ConvertOptions& options = {});

}  // namespace vloc
