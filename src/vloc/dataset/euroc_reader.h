#pragma once

// Reader for the EuRoC MAV dataset in its ASL folder layout:
//   DIR/mav0/cam0/{data.csv, sensor.yaml, data/<ts_ns>.png}, the same for cam1 (optional),
//   DIR/mav0/state_groundtruth_estimate0/data.csv (optional) or DIR/groundtruth*.csv (optional).
// DIR may also be the mav0 folder itself.
//
// Calibration: sensor.yaml gives T_BS = body_from_sensor (4x4, row-major), the resolution,
// intrinsics [fu, fv, cu, cv] and a distortion model ("radial-tangential" -> radtan,
// "equidistant" -> kannala_brandt, "none" -> pinhole).
//
// Stereo (cam0 and cam1 present): right_from_left = inverse(T_BS_cam1) * T_BS_cam0, and the
// images LoadFrame returns are RECTIFIED with StereoRectifier; the Sequence's camera is the
// rectified pinhole, and cam = rectified left (cam_from_raw_left = rectified_from_left). Frames are
// the timestamps present in both data.csv files. Without cam1 the sequence is mono with the raw
// cam0 model.
//
// Ground truth, converted to world_from_cam of the sequence's camera:
//  - state_groundtruth_estimate0/data.csv: "ts_ns, p_RS_R, q_RS (w,x,y,z), ..." is
//    world_from_body; world_from_cam = world_from_body * body_from_cam0 *
//    inverse(cam_from_raw_left).
//  - else a file DIR/groundtruth*.csv beside mav0 in the same CSV layout but already in
//    LEFT-CAMERA form, world_from_cam0 (as groundtruth_left_cam_V101.csv of the shared data);
//    world_from_cam = world_from_cam0 * inverse(cam_from_raw_left). With several such files the
//    first in name order is used.
//
// Failures: missing folders/files (NotFound), malformed data.csv or ground-truth lines ("file:line:
// problem"), a sensor.yaml with missing keys or an invalid camera (InvalidArgument naming the
// file).

#include <string>

#include "vloc/dataset/sequence.h"

namespace vloc {

// True when `dir` looks like an EuRoC ASL folder (has mav0/cam0/data.csv or cam0/data.csv).
bool LooksLikeEuroc(const std::string& dir);

Result<Sequence> ReadEurocSequence(const std::string& dir);

}  // namespace vloc
