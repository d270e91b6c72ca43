#pragma once

// Reading and writing trajectories (geometry/trajectory.h) in the three text formats that
// evaluation tools (evo, the TUM and KITTI scripts) use. Every pose is world_from_cam.
//
//   TUM    one pose a line: "t tx ty tz qx qy qz qw", blank-separated, t in seconds; lines
//          starting with '#' are comments.
//   EuRoC  CSV "ts_ns,px,py,pz,qw,qx,qy,qz[,more columns...]" with a '#' header line; the
//          integer nanoseconds are parsed as an integer (a trailing ".000" fraction, as some
//          EuRoC-derived files have, is accepted) and converted to seconds as
//          seconds + nanoseconds * 1e-9, so no precision is lost before the final double.
//          Extra columns (velocities, biases of state_groundtruth_estimate0) are ignored.
//   KITTI  one pose a line: 12 numbers, the row-major 3x4 matrix [R | t] of world_from_cam.
//          Timestamps come from a times file (one number of seconds a line, KITTI's times.txt)
//          when given, else they are the line indices 0, 1, 2, ..., as evo pairs KITTI files.
//
// Failures are one-line Status messages "file:line: problem": missing file (kNotFound), wrong
// field count or a field that is not a finite number (kParseError), timestamps that decrease
// (kParseError; equal neighbours are accepted, as evo does: the TUM fr2_desk ground truth has
// repeated timestamps), a quaternion or rotation that cannot be normalised (zero norm,
// kParseError), and a times file whose line count differs from the pose count (kParseError).
// Quaternions of any non-zero norm are normalised; KITTI rotations are projected onto SO(3).

#include <string>

#include "vloc/geometry/trajectory.h"
#include "vloc/util/status.h"

namespace vloc {

enum class TrajectoryFormat { kAuto, kTum, kEuroc, kKitti };

const char* TrajectoryFormatName(TrajectoryFormat format);  // "auto", "tum", "euroc", "kitti"
Result<TrajectoryFormat> ParseTrajectoryFormatName(const std::string& name);

// Format from the first non-comment line: comma-separated with >= 8 fields -> EuRoC; 12
// blank-separated fields -> KITTI; 8 -> TUM. An empty file or any other shape is a kParseError.
// (4Seasons' GNSSPoses.txt is CSV too but orders the quaternion x,y,z,w and needs a scale: read it
// through fourseasons_reader.h, not as EuRoC.)
Result<TrajectoryFormat> DetectTrajectoryFormat(const std::string& path);

// Reads `path`. `times_path` is used for KITTI only (and must be empty for the other formats).
// An empty file gives an empty trajectory.
Result<Trajectory> ReadTrajectory(const std::string& path,
                                  TrajectoryFormat format = TrajectoryFormat::kAuto,
                                  const std::string& times_path = "");

// Writes `trajectory` in `format` (not kAuto), atomically. TUM: timestamps "%.9f", translations
// and unit quaternions "%.17g" (exact round trip of doubles). EuRoC: nanoseconds rounded to the
// nearest integer, with a header line. KITTI: the 12 matrix entries "%.17g" (no timestamps; write
// them with WriteKittiTimes if needed).
Status WriteTrajectory(const std::string& path, const Trajectory& trajectory,
                       TrajectoryFormat format);

// The TUM file of WriteTrajectory a pose at a time, for a trajectory written as a run goes
// (StreamedFile): the header line, then a line per pose.
std::string TumHeader();
std::string FormatTumLine(const StampedPose& pose);

// KITTI times file: one timestamp in seconds a line ("%.9f").
Status WriteKittiTimes(const std::string& path, const Trajectory& trajectory);

}  // namespace vloc
