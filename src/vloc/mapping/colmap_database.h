#pragma once

// Writing a COLMAP 3.8 feature database (an SQLite file, https://colmap.github.io/database.html)
// from vloc's own features and matches, for `colmap point_triangulator` / `colmap mapper`.
//
// Tables written: cameras, images, keypoints, matches, two_view_geometries (descriptors are left
// empty: the triangulator and the mapper read only keypoints and verified matches). The schema is
// COLMAP 3.8's, so COLMAP opens the file without migrating it.
// Conventions converted on writing:
//  - keypoints are float32 rows (x, y, scale, orientation) in COLMAP's pixel convention: the
//    corner of the top-left pixel at (0, 0), where vloc puts its centre (features/types.h), so
//    +0.5; cameras' principal points likewise.
//  - pair_id = i * 2147483647 + j with image ids i < j; the match columns follow that order.
//  - camera models: pinhole -> PINHOLE, radtan -> OPENCV, kannala_brandt -> OPENCV_FISHEYE.
// Image ids start at 1 (COLMAP's own numbering). Failures: kInternal "DB: sqlite error" naming
// the file and SQLite's message; kInvalidArgument for an id out of range.

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vloc/camera/camera.h"
#include "vloc/features/types.h"
#include "vloc/util/status.h"

struct sqlite3;

namespace vloc {

// COLMAP's pair id of images i and j (either order).
uint64_t ColmapPairId(uint32_t image_id1, uint32_t image_id2);

// COLMAP's two-view geometry configuration CALIBRATED: an essential matrix explains the inliers.
constexpr int kColmapCalibrated = 2;

class ColmapDatabase {
 public:
  // Creates the file (replacing one that exists) with COLMAP 3.8's tables.
  static Result<ColmapDatabase> Create(const std::string& path);
  ColmapDatabase(ColmapDatabase&&) noexcept;
  ColmapDatabase& operator=(ColmapDatabase&&) noexcept;
  ~ColmapDatabase();

  // Groups the writes into one transaction (much faster); Commit() writes it.
  Status Begin();
  Status Commit();

  Status AddCamera(uint32_t camera_id, const Camera& camera);
  Status AddImage(uint32_t image_id, const std::string& name, uint32_t camera_id);
  Status AddKeypoints(uint32_t image_id, const std::vector<Keypoint>& keypoints);
  // Raw matches of keypoint indices (in image_id1, in image_id2).
  Status AddMatches(uint32_t image_id1, uint32_t image_id2,
                    const std::vector<std::pair<uint32_t, uint32_t>>& matches);
  // Verified inlier matches with their configuration and the relative pose
  // (cam2_from_cam1 = rotation, translation); E = [t]x R.
  Status AddTwoViewGeometry(uint32_t image_id1, uint32_t image_id2,
                            const std::vector<std::pair<uint32_t, uint32_t>>& inliers, int config,
                            const Eigen::Quaterniond& cam2_from_cam1_rotation,
                            const Eigen::Vector3d& cam2_from_cam1_translation);

  const std::string& path() const { return path_; }

 private:
  ColmapDatabase(std::string path, sqlite3* db) : path_(std::move(path)), db_(db) {}
  Status Exec(const std::string& sql);
  Status PutMatchBlob(const char* table, uint32_t image_id1, uint32_t image_id2,
                      const std::vector<std::pair<uint32_t, uint32_t>>& matches, int config,
                      const Eigen::Quaterniond* rotation, const Eigen::Vector3d* translation);
  std::string path_;
  sqlite3* db_ = nullptr;
};

}  // namespace vloc
