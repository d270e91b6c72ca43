#pragma once

// Reading COLMAP sparse models (cameras, images, points3D), text (*.txt) or binary (*.bin), as
// COLMAP writes them (https://colmap.github.io/format.html), and writing them as text (the input
// model of `colmap point_triangulator`). `vloc map import-colmap` takes the
// cameras and poses and triangulates learned features; COLMAP's own points are read for
// completeness and checks, not used for matching.
//
// Conventions converted on reading:
//  - COLMAP poses are cam_from_world (qw qx qy qz tx ty tz): kept as cam_from_world.
//  - COLMAP pixel coordinates put the corner of the top-left pixel at (0, 0); vloc puts its
//    centre there (features/types.h). Principal points and 2D points are shifted by -0.5.
//  - Camera models: SIMPLE_PINHOLE, PINHOLE -> pinhole; SIMPLE_RADIAL, RADIAL, OPENCV -> radtan;
//    OPENCV_FISHEYE -> kannala_brandt. Others fail with the model's name.
// Failures: kNotFound for a missing folder or file, kParseError "file:line: problem" (text) or
// kDataLoss "file: truncated at record N" (binary), kInvalidArgument for unsupported models.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "vloc/camera/camera.h"
#include "vloc/geometry/rigid3d.h"
#include "vloc/util/status.h"

namespace vloc {

struct ColmapImage {
  uint32_t image_id = 0;
  uint32_t camera_id = 0;
  std::string name;  // relative to the image folder
  Rigid3d cam_from_world;
  std::vector<Eigen::Vector2d> points2d;  // vloc pixel convention
  std::vector<int64_t> point3d_ids;       // -1 where none
};

struct ColmapPoint {
  uint64_t point3d_id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double error = 0.0;
  std::vector<std::pair<uint32_t, uint32_t>> track;  // (image id, point2D index)
};

struct ColmapModel {
  std::map<uint32_t, Camera> cameras;  // by camera id
  std::vector<ColmapImage> images;     // sorted by image id
  std::vector<ColmapPoint> points;
};

// One line of cameras.txt ("CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]"), converted as above; the id
// into *camera_id when given. ParseError naming the problem, or the model's InvalidArgument text.
Result<Camera> ParseColmapCameraLine(const std::string& line, uint32_t* camera_id = nullptr);

// Reads DIR/{cameras,images,points3D}.bin when cameras.bin exists, else the .txt files. A missing
// points3D file is accepted (empty points).
Result<ColmapModel> ReadColmapModel(const std::string& dir);
Result<ColmapModel> ReadColmapModelText(const std::string& dir);
Result<ColmapModel> ReadColmapModelBinary(const std::string& dir);

// Writes DIR/{cameras,images,points3D}.txt (DIR must exist), converting back to COLMAP's
// conventions: pinhole cameras as PINHOLE, radtan as OPENCV, kannala_brandt as OPENCV_FISHEYE,
// principal points and 2D points +0.5. An image without points2d gets an empty points line.
// 2D points are written with their point3d_ids; points with their tracks. Failure: the file
// writer's status naming the file.
Status WriteColmapModelText(const ColmapModel& model, const std::string& dir);

}  // namespace vloc
