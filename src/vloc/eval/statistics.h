#pragma once

// Summary statistics of a list of errors, defined as evo's `PE.get_all_statistics` computes them
// with numpy:
//   rmse   = sqrt(mean(e^2))        mean = mean(e)          median = np.median(e) (the mean of
//   the two middle values for an even count)   std = np.std(e), i.e. population std (ddof = 0):
//   sqrt(mean((e - mean)^2))        min, max                sse = sum(e^2)
// plus the number of errors. Sums are accumulated pairwise (as numpy does), so the values agree
// with evo to a few ulps.

#include <cstddef>
#include <vector>

namespace vloc {

struct ErrorStatistics {
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;
  double std = 0.0;
  double min = 0.0;
  double max = 0.0;
  double sse = 0.0;
  size_t count = 0;
};

// Precondition: `errors` is not empty (checked).
ErrorStatistics ComputeErrorStatistics(const std::vector<double>& errors);

}  // namespace vloc
