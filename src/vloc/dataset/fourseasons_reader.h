#pragma once

// Reader for one 4Seasons recording (Wenzel et al., GCPR 2020; 4seasons-dataset.com):
//   REC/times.txt                 "frame_id_ns timestamp_s exposure_ms" per frame
//   REC/undistorted_images/cam0/<frame_id_ns>.png, .../cam1/...   (rectified stereo, 8-bit gray)
//   REC/GNSSPoses.txt             reference poses of the keyframes (optional)
//   REC/Transformations.txt       frame transforms (needed with GNSSPoses.txt)
//   REC/calibration/ or REC/../calibration/   undistorted_calib_0.txt, undistorted_calib_1.txt,
//                                 undistorted_calib_stereo.txt
// REC may also be a folder holding exactly one recording_* folder.
//
// Calibration: undistorted_calib_N.txt is "Pinhole fx fy cx cy 0 0 0 0", then the input size, a
// crop mode and the OUTPUT size "w h" (the size of the undistorted images). The stereo file is the
// 4x4 right_from_left (= cam1_from_cam0, the same matrix as T_cam1_cam0 of camchain.yaml in its
// distorted form): identity rotation and translation (-baseline, 0, 0), baseline ~0.30 m.
//
// Frame conventions (derived from the files and checked against the recording's own NMEA fixes,
// see fourseasons_reader_test.cc):
//  - A GNSSPoses.txt row "ns, tx,ty,tz, qx,qy,qz,qw, scale, fusion_quality, v3" is
//    w_from_cam0 (camera-to-world of the left camera, the DSO/"camToWorld" convention of the
//    KeyFrame files) in the visual world frame w, translation in VIO units: the metric pose is
//    (R, scale * t). Evidence: the camera's z axis is horizontal and consecutive keyframes move
//    along +z of the camera; scale * path length matches the NMEA path length (2120 m vs 2119 m).
//  - Transformations.txt holds transform_S_AS (a small rotation, zero translation), TS_cam_imu
//    (cam_from_imu, equal to camchain's T_cam_imu), transform_w_gpsw (w_from_gpsw),
//    transform_gps_imu, transform_e_gpsw (ecef_from_gpsw, gpsw = the scene's East-North-Up frame)
//    and the GNSS scale, each "tx,ty,tz,qx,qy,qz,qw".
//  - reference_poses() are gpsw_from_cam0 = inverse(w_from_gpsw) * S_AS * (R, scale * t): metric,
//    z up, East-North-Up. ecef_from_gpsw * gpsw_from_cam0 agrees with the NMEA fixes to 0.2 m RMS
//    horizontally (the same chain as kapture's 4Seasons importer); adding the camera-IMU lever arm
//    makes it worse (0.4 m), so the rows are camera poses, not IMU poses.
//
// Images are not needed to open a recording: a metadata-only folder (no undistorted_images) gives
// a Sequence whose frames point at the absent files (LoadFrame then returns NotFound) and a
// warning in info().warnings.

#include <string>

#include "vloc/dataset/sequence.h"

namespace vloc {

struct FourSeasonsTransformations {
  Rigid3d s_from_as;       // transform_S_AS
  Rigid3d cam_from_imu;    // TS_cam_imu
  Rigid3d w_from_gpsw;     // transform_w_gpsw
  Rigid3d gps_from_imu;    // transform_gps_imu
  Rigid3d ecef_from_gpsw;  // transform_e_gpsw
  double gnss_scale = 1.0;
};

Result<FourSeasonsTransformations> ReadFourSeasonsTransformations(const std::string& path);

// times.txt plus GNSSPoses.txt or undistorted_images/.
bool LooksLikeFourSeasons(const std::string& dir);

Result<Sequence> ReadFourSeasonsSequence(const std::string& dir);

}  // namespace vloc
