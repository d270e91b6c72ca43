#include "vloc/util/progress.h"

#include <unistd.h>

#include <algorithm>
#include <utility>

namespace vloc {

ProgressBar::ProgressBar(std::string label, long long total, std::FILE* stream)
    : label_(std::move(label)),
      total_(std::max(0LL, total)),
      stream_(stream),
      interactive_(isatty(fileno(stream)) != 0) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(long long done) {
  done_ = std::min(done, total_);
  const double now = clock_.ElapsedMs();
  if (interactive_ && now - last_draw_ms_ >= 100.0) {
    last_draw_ms_ = now;
    Draw(false);
  }
}

void ProgressBar::Finish() {
  if (finished_) return;
  finished_ = true;
  Draw(true);
}

void ProgressBar::Draw(bool final_line) {
  constexpr int kWidth = 30;
  const double fraction = total_ > 0 ? static_cast<double>(done_) / static_cast<double>(total_) : 1;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<size_t>(kWidth), ' ');
  for (int i = 0; i < filled; ++i) bar[static_cast<size_t>(i)] = '=';
  if (filled < kWidth) bar[static_cast<size_t>(filled)] = '>';
  const double seconds = clock_.ElapsedMs() / 1000.0;
  const double rate = seconds > 0 ? static_cast<double>(done_) / seconds : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done_) / rate : 0.0;
  if (final_line) {
    std::fprintf(stream_, "%s%s: %lld/%lld in %.1f s (%.1f/s)\n", interactive_ ? "\r\033[K" : "",
                 label_.c_str(), done_, total_, seconds, rate);
  } else {
    std::fprintf(stream_, "\r%s [%s] %lld/%lld %.1f/s eta %.0f s\033[K", label_.c_str(),
                 bar.c_str(), done_, total_, rate, eta);
  }
  std::fflush(stream_);
}

}  // namespace vloc
