#include "vloc/mapping/colmap_database.h"

#include <sqlite3.h>

#include <cmath>
#include <cstdio>
#include <Eigen/Geometry>

namespace vloc {
namespace {

constexpr uint64_t kMaxImageId = 2147483647;

// COLMAP 3.8's schema (the statements its Database class runs on a new file).
constexpr const char* kSchema = R"(
CREATE TABLE IF NOT EXISTS cameras (camera_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
  model INTEGER NOT NULL, width INTEGER NOT NULL, height INTEGER NOT NULL, params BLOB,
  prior_focal_length INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS images (image_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
  name TEXT NOT NULL UNIQUE, camera_id INTEGER NOT NULL, prior_qw REAL, prior_qx REAL,
  prior_qy REAL, prior_qz REAL, prior_tx REAL, prior_ty REAL, prior_tz REAL,
  CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647),
  FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));
CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);
CREATE TABLE IF NOT EXISTS keypoints (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,
  cols INTEGER NOT NULL, data BLOB,
  FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE IF NOT EXISTS descriptors (image_id INTEGER PRIMARY KEY NOT NULL,
  rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB,
  FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE IF NOT EXISTS matches (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,
  cols INTEGER NOT NULL, data BLOB);
CREATE TABLE IF NOT EXISTS two_view_geometries (pair_id INTEGER PRIMARY KEY NOT NULL,
  rows INTEGER NOT NULL, cols INTEGER NOT NULL, data BLOB, config INTEGER NOT NULL, F BLOB, E BLOB,
  H BLOB, qvec BLOB, tvec BLOB);
)";

// COLMAP's camera model ids and parameter orders (colmap/base/camera_models.h).
constexpr int kColmapPinhole = 1;        // fx fy cx cy
constexpr int kColmapOpencv = 4;         // fx fy cx cy k1 k2 p1 p2
constexpr int kColmapOpencvFisheye = 5;  // fx fy cx cy k1 k2 k3 k4

// A prepared statement, finalized on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) { rc_ = sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr); }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return rc_ == SQLITE_OK; }
  sqlite3_stmt* get() { return stmt_; }

 private:
  sqlite3_stmt* stmt_ = nullptr;
  int rc_ = SQLITE_OK;
};

}  // namespace

uint64_t ColmapPairId(uint32_t image_id1, uint32_t image_id2) {
  if (image_id1 > image_id2) std::swap(image_id1, image_id2);
  return kMaxImageId * image_id1 + image_id2;
}

Result<ColmapDatabase> ColmapDatabase::Create(const std::string& path) {
  std::remove(path.c_str());
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string message = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return Internal(path + ": cannot create the COLMAP database: " + message);
  }
  ColmapDatabase database(path, db);
  VLOC_RETURN_IF_ERROR(database.Exec(kSchema));
  return database;
}

ColmapDatabase::ColmapDatabase(ColmapDatabase&& other) noexcept
    : path_(std::move(other.path_)), db_(other.db_) {
  other.db_ = nullptr;
}

ColmapDatabase& ColmapDatabase::operator=(ColmapDatabase&& other) noexcept {
  if (this != &other) {
    sqlite3_close(db_);
    path_ = std::move(other.path_);
    db_ = other.db_;
    other.db_ = nullptr;
  }
  return *this;
}

ColmapDatabase::~ColmapDatabase() { sqlite3_close(db_); }

Status ColmapDatabase::Exec(const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : sqlite3_errmsg(db_);
    sqlite3_free(error);
    return Internal(path_ + ": COLMAP database: " + message);
  }
  return Status::Ok();
}

Status ColmapDatabase::Begin() { return Exec("BEGIN TRANSACTION"); }
Status ColmapDatabase::Commit() { return Exec("COMMIT"); }

Status ColmapDatabase::AddCamera(uint32_t camera_id, const Camera& camera) {
  std::vector<double> params = camera.params();
  params[2] += 0.5;
  params[3] += 0.5;
  int model = kColmapPinhole;
  if (camera.model() == CameraModelId::kRadTan) model = kColmapOpencv;
  if (camera.model() == CameraModelId::kKannalaBrandt) model = kColmapOpencvFisheye;
  Statement stmt(db_, "INSERT INTO cameras (camera_id, model, width, height, params, prior_focal_length) "
                      "VALUES (?, ?, ?, ?, ?, 1)");
  if (!stmt.ok()) return Internal(path_ + ": COLMAP database: " + sqlite3_errmsg(db_));
  sqlite3_bind_int64(stmt.get(), 1, camera_id);
  sqlite3_bind_int(stmt.get(), 2, model);
  sqlite3_bind_int(stmt.get(), 3, camera.width());
  sqlite3_bind_int(stmt.get(), 4, camera.height());
  sqlite3_bind_blob(stmt.get(), 5, params.data(), static_cast<int>(params.size() * sizeof(double)),
                    SQLITE_TRANSIENT);
  if (sqlite3_step(stmt.get()) != SQLITE_DONE) {
    return Internal(path_ + ": COLMAP database: camera " + std::to_string(camera_id) + ": " + sqlite3_errmsg(db_));
  }
  return Status::Ok();
}

Status ColmapDatabase::AddImage(uint32_t image_id, const std::string& name, uint32_t camera_id) {
  if (image_id == 0 || image_id >= kMaxImageId) {
    return InvalidArgument(path_ + ": COLMAP image id " + std::to_string(image_id) + " out of range");
  }
  Statement stmt(db_, "INSERT INTO images (image_id, name, camera_id) VALUES (?, ?, ?)");
  if (!stmt.ok()) return Internal(path_ + ": COLMAP database: " + sqlite3_errmsg(db_));
  sqlite3_bind_int64(stmt.get(), 1, image_id);
  sqlite3_bind_text(stmt.get(), 2, name.c_str(), static_cast<int>(name.size()), SQLITE_TRANSIENT);
  sqlite3_bind_int64(stmt.get(), 3, camera_id);
  if (sqlite3_step(stmt.get()) != SQLITE_DONE) {
    return Internal(path_ + ": COLMAP database: image " + name + ": " + sqlite3_errmsg(db_));
  }
  return Status::Ok();
}

Status ColmapDatabase::AddKeypoints(uint32_t image_id, const std::vector<Keypoint>& keypoints) {
  std::vector<float> data;
  data.reserve(keypoints.size() * 4);
  for (const Keypoint& k : keypoints) {
    data.push_back(k.x + 0.5F);
    data.push_back(k.y + 0.5F);
    data.push_back(k.scale > 0 ? k.scale : 1.0F);
    data.push_back(k.angle_deg >= 0 ? k.angle_deg * static_cast<float>(M_PI / 180.0) : 0.0F);
  }
  Statement stmt(db_, "INSERT INTO keypoints (image_id, rows, cols, data) VALUES (?, ?, 4, ?)");
  if (!stmt.ok()) return Internal(path_ + ": COLMAP database: " + sqlite3_errmsg(db_));
  sqlite3_bind_int64(stmt.get(), 1, image_id);
  sqlite3_bind_int64(stmt.get(), 2, static_cast<sqlite3_int64>(keypoints.size()));
  sqlite3_bind_blob(stmt.get(), 3, data.data(), static_cast<int>(data.size() * sizeof(float)), SQLITE_TRANSIENT);
  if (sqlite3_step(stmt.get()) != SQLITE_DONE) {
    return Internal(path_ + ": COLMAP database: keypoints of image " + std::to_string(image_id) + ": " +
                    sqlite3_errmsg(db_));
  }
  return Status::Ok();
}

Status ColmapDatabase::PutMatchBlob(const char* table, uint32_t image_id1, uint32_t image_id2,
                                    const std::vector<std::pair<uint32_t, uint32_t>>& matches, int config,
                                    const Eigen::Quaterniond* rotation, const Eigen::Vector3d* translation) {
  if (image_id1 == image_id2) {
    return InvalidArgument(path_ + ": COLMAP matches of image " + std::to_string(image_id1) + " with itself");
  }
  const bool swapped = image_id1 > image_id2;
  std::vector<uint32_t> data;
  data.reserve(matches.size() * 2);
  for (const auto& m : matches) {
    data.push_back(swapped ? m.second : m.first);
    data.push_back(swapped ? m.first : m.second);
  }
  const std::string sql = std::string("INSERT INTO ") + table +
                          (rotation ? " (pair_id, rows, cols, data, config, F, E, H, qvec, tvec) "
                                      "VALUES (?, ?, 2, ?, ?, ?, ?, ?, ?, ?)"
                                    : " (pair_id, rows, cols, data) VALUES (?, ?, 2, ?)");
  Statement stmt(db_, sql.c_str());
  if (!stmt.ok()) return Internal(path_ + ": COLMAP database: " + sqlite3_errmsg(db_));
  sqlite3_bind_int64(stmt.get(), 1, static_cast<sqlite3_int64>(ColmapPairId(image_id1, image_id2)));
  sqlite3_bind_int64(stmt.get(), 2, static_cast<sqlite3_int64>(matches.size()));
  sqlite3_bind_blob(stmt.get(), 3, data.data(), static_cast<int>(data.size() * sizeof(uint32_t)), SQLITE_TRANSIENT);
  if (rotation) {
    // The pose is of image 2 from image 1 in the order the pair id implies.
    Eigen::Quaterniond q = rotation->normalized();
    Eigen::Vector3d t = *translation;
    if (swapped) {
      q = q.conjugate();
      t = -(q * t);
    }
    const Eigen::Matrix3d r = q.toRotationMatrix();
    Eigen::Matrix3d skew;
    skew << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
    // Row-major 3x3 blobs, as COLMAP stores Eigen matrices.
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> e = skew * r;
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> zero = Eigen::Matrix3d::Zero();
    const double qvec[4] = {q.w(), q.x(), q.y(), q.z()};
    sqlite3_bind_int(stmt.get(), 4, config);
    sqlite3_bind_blob(stmt.get(), 5, zero.data(), 9 * sizeof(double), SQLITE_TRANSIENT);
    sqlite3_bind_blob(stmt.get(), 6, e.data(), 9 * sizeof(double), SQLITE_TRANSIENT);
    sqlite3_bind_blob(stmt.get(), 7, zero.data(), 9 * sizeof(double), SQLITE_TRANSIENT);
    sqlite3_bind_blob(stmt.get(), 8, qvec, 4 * sizeof(double), SQLITE_TRANSIENT);
    sqlite3_bind_blob(stmt.get(), 9, t.data(), 3 * sizeof(double), SQLITE_TRANSIENT);
  }
  if (sqlite3_step(stmt.get()) != SQLITE_DONE) {
    return Internal(path_ + ": COLMAP database: " + table + " of images " + std::to_string(image_id1) + ", " +
                    std::to_string(image_id2) + ": " + sqlite3_errmsg(db_));
  }
  return Status::Ok();
}

Status ColmapDatabase::AddMatches(uint32_t image_id1, uint32_t image_id2,
                                  const std::vector<std::pair<uint32_t, uint32_t>>& matches) {
  return PutMatchBlob("matches", image_id1, image_id2, matches, 0, nullptr, nullptr);
}

Status ColmapDatabase::AddTwoViewGeometry(uint32_t image_id1, uint32_t image_id2,
                                          const std::vector<std::pair<uint32_t, uint32_t>>& inliers, int config,
                                          const Eigen::Quaterniond& cam2_from_cam1_rotation,
                                          const Eigen::Vector3d& cam2_from_cam1_translation) {
  return PutMatchBlob("two_view_geometries", image_id1, image_id2, inliers, config, &cam2_from_cam1_rotation,
                      &cam2_from_cam1_translation);
}

}  // namespace vloc
