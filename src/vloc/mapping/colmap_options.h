#pragma once

// Options of the COLMAP triangulation back-end of `vloc map build` (colmap_triangulator.h):
// the `colmap` program and the options it is run with (`colmap point_triangulator -h`).

#include <string>

#include "vloc/util/status.h"

namespace vloc {

struct ColmapTriangulatorOptions {
  std::string executable = "colmap";  // on PATH, or a path
  // Folder for the database, models and log; empty: a temporary folder, removed afterwards.
  // Given: created if needed and kept.
  std::string work_dir;
  // Pairs with fewer verified matches are not given to COLMAP (its Mapper.min_num_matches).
  int min_num_matches = 15;
  // COLMAP Mapper.* options (degrees and pixels as COLMAP takes them).
  double tri_min_angle_deg = 1.5;
  double tri_create_max_angle_error_deg = 2.0;
  double tri_continue_max_angle_error_deg = 2.0;
  double tri_merge_max_reproj_error_px = 4.0;
  double tri_complete_max_reproj_error_px = 4.0;
  double filter_max_reproj_error_px = 4.0;
  double filter_min_tri_angle_deg = 1.5;
  bool tri_ignore_two_view_tracks = true;
  int num_threads = -1;  // -1: all cores
  // COLMAP's tracks (its associations, merged and filtered) then go through vloc's own steps:
  // sub-pixel alignment of each track's observations, triangulation and refinement with the
  // depths, and the build filters (builtin_triangulator.h with given tracks). Off: COLMAP's
  // points as it triangulated them from the detected keypoints.
  bool refine_tracks = true;
  // With refine_tracks: the keyframes' depths (stereo, depth image) enter that refinement and
  // its depth filters. Off: the points rest on the views alone (on the test world the 12 cm
  // stereo depths were less accurate than COLMAP's multi-view tracks).
  bool use_depth = false;
  // The build filters and sub-pixel thresholds for COLMAP's tracks (they replace the build.*
  // values of the same names in that refinement). Test world (XFeat 1000, 200 kf, without
  // depths): sigma 0.1 / reprojection 2 px / ZNCC 0.8, 10.6 points/kf, median 1.1 cm;
  // 0.2 / 1 px / 0.6: 31 points/kf, 148 keypoints per keyframe with a point, median 1.5 cm, p90 6.9 cm;
  // 0.3 / 1 px / 0.6: 42 points/kf, 186 keypoints, median 1.8 cm, p90 9.3 cm (RMS 15 cm);
  // no sigma filter (2 px): 82 points/kf, 330 keypoints, median 3.7 cm, p90 34 cm.
  // The default is the last, chosen by what the maps do for one-image localization (`vloc
  // localize-image`, night / dusk / season / fog, every 5th frame, within 0.25 m and 2 deg):
  //   0.3 / 1 px:     cold start 72.5 / 95 / 92.5 / 95 %, prediction 1 m / 5 deg off 87.5 / 92.5 / 100 / 70 %
  //   0.5 / 2 px:     cold start 85 / 97.5 / 92.5 / 97.5 %, prediction 87.5 / 97.5 / 97.5 / 90 %
  //   none / 2 px:    cold start 95 / 100 / 100 / 92.5 %,   prediction 87.5 / 100 / 100 / 87.5 %
  // The localizer's robust solve and inlier tests absorb the tail of bad points; with fewer
  // points it starves at night and in fog.
  double max_position_sigma_m = 0.0;  // 0: no sigma filter
  double max_reprojection_error_px = 2.0;
  float subpixel_min_score = 0.6F;
  float subpixel_min_stddev = 2.0F;
  Status Validate() const;
};

}  // namespace vloc
