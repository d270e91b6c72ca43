#include "vloc/eval/statistics.h"

#include <algorithm>
#include <cmath>

#include "vloc/util/check.h"

namespace vloc {
namespace {

// Pairwise summation of values[begin, end): error growth O(log n) instead of O(n).
template <typename F>
double PairwiseSum(const std::vector<double>& values, size_t begin, size_t end, const F& term) {
  constexpr size_t kBlock = 8;
  if (end - begin <= kBlock) {
    double sum = 0.0;
    for (size_t i = begin; i < end; ++i) sum += term(values[i]);
    return sum;
  }
  const size_t middle = begin + (end - begin) / 2;
  return PairwiseSum(values, begin, middle, term) + PairwiseSum(values, middle, end, term);
}

}  // namespace

ErrorStatistics ComputeErrorStatistics(const std::vector<double>& errors) {
  VLOC_CHECK(!errors.empty()) << "statistics of an empty error list";
  const size_t n = errors.size();
  const double count = static_cast<double>(n);

  ErrorStatistics stats;
  stats.count = n;
  stats.sse = PairwiseSum(errors, 0, n, [](double e) { return e * e; });
  stats.rmse = std::sqrt(stats.sse / count);
  stats.mean = PairwiseSum(errors, 0, n, [](double e) { return e; }) / count;
  const double mean = stats.mean;
  stats.std = std::sqrt(
      PairwiseSum(errors, 0, n, [mean](double e) { return (e - mean) * (e - mean); }) / count);
  const auto [min_it, max_it] = std::minmax_element(errors.begin(), errors.end());
  stats.min = *min_it;
  stats.max = *max_it;

  std::vector<double> sorted = errors;
  const size_t half = n / 2;
  std::nth_element(sorted.begin(), sorted.begin() + half, sorted.end());
  const double upper = sorted[half];
  if (n % 2 == 1) {
    stats.median = upper;
  } else {
    const double lower = *std::max_element(sorted.begin(), sorted.begin() + half);
    stats.median = 0.5 * (lower + upper);
  }
  return stats;
}

}  // namespace vloc
