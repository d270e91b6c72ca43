#pragma once

// Wall-clock timing and latency summaries for stats files and benchmarks.

#include <chrono>
#include <vector>

namespace vloc {

class Stopwatch {
 public:
  Stopwatch() : start_(Clock::now()) {}
  void Restart() { start_ = Clock::now(); }
  double ElapsedMs() const {
    return std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
  }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

struct LatencySummary {
  int count = 0;
  double min = 0.0;
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
  double mean = 0.0;
};

// Order statistics of `samples` (nearest-rank percentiles; median averages the middle pair).
LatencySummary Summarize(std::vector<double> samples);

}  // namespace vloc
