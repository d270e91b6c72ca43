#pragma once

// A one-line progress bar on a terminal stream ("[=====>    ] 120/400 30 fps eta 9 s"). It draws
// only when the stream is a terminal, so logs and CI output stay clean; a final summary line is
// always printed by Finish().

#include <cstdio>
#include <string>

#include "vloc/util/timer.h"

namespace vloc {

class ProgressBar {
 public:
  ProgressBar(std::string label, long long total, std::FILE* stream = stderr);
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  ~ProgressBar();

  // Sets the number of items done; redraws at most ten times a second.
  void Update(long long done);
  void Finish();

 private:
  void Draw(bool final_line);

  std::string label_;
  long long total_;
  long long done_ = 0;
  std::FILE* stream_;
  bool interactive_;
  bool finished_ = false;
  Stopwatch clock_;
  double last_draw_ms_ = -1e9;
};

}  // namespace vloc
