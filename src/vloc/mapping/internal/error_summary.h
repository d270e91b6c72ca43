#pragma once

// RMS, median and 90th percentile of a list of point errors, as the mapping measurement tools
// (synth_map_accuracy.cc, map_diagnose.cc) print them. Percentiles are the sorted values at
// n / 2 and 9n / 10; all zero for an empty list.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace vloc::internal {

struct ErrorSummary {
  size_t n = 0;
  double rms = 0, median = 0, p90 = 0;
};

inline ErrorSummary SummarizeErrors(std::vector<double> errors) {
  ErrorSummary s;
  s.n = errors.size();
  if (errors.empty()) return s;
  std::sort(errors.begin(), errors.end());
  double sum = 0;
  for (const double e : errors) sum += e * e;
  s.rms = std::sqrt(sum / errors.size());
  s.median = errors[errors.size() / 2];
  s.p90 = errors[errors.size() * 9 / 10];
  return s;
}

}  // namespace vloc::internal
