#pragma once

// Latency samples as the commands' --stats JSON writes them: {median, p99, mean, max, count}.

#include <nlohmann/json.hpp>

#include <vector>

#include "vloc/util/timer.h"

namespace vloc::apps {

inline nlohmann::ordered_json LatencyJson(const std::vector<double>& samples) {
  const LatencySummary s = Summarize(samples);
  nlohmann::ordered_json j;
  j["median"] = s.median;
  j["p99"] = s.p99;
  j["mean"] = s.mean;
  j["max"] = s.max;
  j["count"] = s.count;
  return j;
}

}  // namespace vloc::apps
