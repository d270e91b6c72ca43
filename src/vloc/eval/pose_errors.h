#pragma once

// Per-pair errors of a trajectory evaluation and their statistics, in both parts that evo reports
// separately: the translation part (metres, evo's PoseRelation.translation_part) and the rotation
// angle (degrees, evo's PoseRelation.rotation_angle_deg: the angle of the error rotation's
// logarithm, in [0, 180]).

#include <string>
#include <vector>

#include "vloc/eval/statistics.h"
#include "vloc/util/status.h"

namespace vloc {

// Which part of the error a caller treats as the primary one (plots, headline numbers).
enum class PoseRelation { kTranslation, kRotation };
const char* PoseRelationName(PoseRelation relation);  // "trans", "rot"
Result<PoseRelation> ParsePoseRelationName(const std::string& name);  // also "translation", "rotation"

struct PoseErrors {
  // One entry per evaluated pair, in order.
  std::vector<double> timestamps_s;  // ATE: the estimate's stamp; RPE: the stamp of the pair's end
  std::vector<double> translation_m;
  std::vector<double> rotation_deg;

  ErrorStatistics translation_stats;
  ErrorStatistics rotation_stats;

  size_t size() const { return translation_m.size(); }
  // Fills the two statistics from the error lists. Precondition: not empty.
  void Summarize();
};

}  // namespace vloc
