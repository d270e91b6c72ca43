#include "vloc/viz/plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vloc::viz {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFontScale = 0.5;
constexpr double kLabelFontScale = 0.6;
constexpr double kTitleFontScale = 0.75;
constexpr int kShift = 4;  // fractional bits of sub-pixel line coordinates
constexpr double kSubpixel = 1 << kShift;

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kGrid(225, 225, 225);
const cv::Scalar kFrame(90, 90, 90);

cv::Scalar ToScalar(const Color& color) { return cv::Scalar(color.b, color.g, color.r); }

struct Range {
  double low = std::numeric_limits<double>::infinity();
  double high = -std::numeric_limits<double>::infinity();

  void Add(double v) {
    low = std::min(low, v);
    high = std::max(high, v);
  }
  bool valid() const { return low <= high; }
  double size() const { return high - low; }
  double centre() const { return 0.5 * (low + high); }
};

// Data range padded by 5 %, never empty.
Range Padded(Range range) {
  if (range.size() <= 0.0) {
    const double half = std::max(std::abs(range.low) * 0.05, 1e-6);
    return {range.low - half, range.high + half};
  }
  const double pad = 0.05 * range.size();
  return {range.low - pad, range.high + pad};
}

// Maps data coordinates to pixels of the plot area.
struct Frame {
  cv::Rect area;
  Range x;
  Range y;

  double PixelX(double v) const { return area.x + (v - x.low) / x.size() * area.width; }
  double PixelY(double v) const { return area.y + area.height - (v - y.low) / y.size() * area.height; }
  cv::Point Fixed(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::lround(PixelX(p.x()) * kSubpixel)),
            static_cast<int>(std::lround(PixelY(p.y()) * kSubpixel))};
  }
};

std::string FormatTick(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::abs(value) < step * 1e-6) value = 0.0;  // no "-0.00"
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  return text;
}

void PutText(cv::Mat& image, const std::string& text, cv::Point anchor, double scale,
             double align_x, double align_y, int thickness = 1) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, thickness, &baseline);
  const cv::Point origin(anchor.x - static_cast<int>(align_x * size.width),
                         anchor.y + static_cast<int>((1.0 - align_y) * size.height));
  cv::putText(image, text, origin, kFont, scale, kBlack, thickness, cv::LINE_AA);
}

void DrawVerticalText(cv::Mat& image, const std::string& text, cv::Point centre, double scale) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat label(size.height + baseline + 4, size.width + 4, CV_8UC3, kWhite);
  cv::putText(label, text, cv::Point(2, size.height + 2), kFont, scale, kBlack, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  const cv::Rect target(centre.x - rotated.cols / 2, centre.y - rotated.rows / 2, rotated.cols,
                        rotated.rows);
  const cv::Rect clipped = target & cv::Rect(0, 0, image.cols, image.rows);
  if (clipped.area() == 0) return;
  rotated(cv::Rect(clipped.x - target.x, clipped.y - target.y, clipped.width, clipped.height))
      .copyTo(image(clipped));
}

void DrawSegment(cv::Mat& image, cv::Point a, cv::Point b, const Series& series,
                 double* dash_phase_px) {
  const cv::Scalar color = ToScalar(series.color);
  if (series.style == LineStyle::kNone) return;
  if (series.style == LineStyle::kSolid) {
    cv::line(image, a, b, color, series.thickness_px, cv::LINE_AA, kShift);
    return;
  }
  constexpr double kOn = 12.0;
  constexpr double kPeriod = 20.0;
  const Eigen::Vector2d pa(a.x / kSubpixel, a.y / kSubpixel);
  const Eigen::Vector2d pb(b.x / kSubpixel, b.y / kSubpixel);
  const double length = (pb - pa).norm();
  double s = 0.0;
  while (s < length) {
    const double phase = std::fmod(*dash_phase_px + s, kPeriod);
    const double run = phase < kOn ? std::min(kOn - phase, length - s)
                                   : std::min(kPeriod - phase, length - s);
    if (phase < kOn) {
      const Eigen::Vector2d p0 = pa + (pb - pa) * (s / length);
      const Eigen::Vector2d p1 = pa + (pb - pa) * ((s + run) / length);
      cv::line(image, cv::Point(std::lround(p0.x() * kSubpixel), std::lround(p0.y() * kSubpixel)),
               cv::Point(std::lround(p1.x() * kSubpixel), std::lround(p1.y() * kSubpixel)), color,
               series.thickness_px, cv::LINE_AA, kShift);
    }
    s += std::max(run, 1e-3);
  }
  *dash_phase_px += length;
}

// A filled circle with a dark rim, visible on top of its own line.
void DrawStartMarker(cv::Mat& image, cv::Point centre_fixed, const Color& color) {
  cv::circle(image, centre_fixed, static_cast<int>(7 * kSubpixel), kBlack, cv::FILLED, cv::LINE_AA,
             kShift);
  cv::circle(image, centre_fixed, static_cast<int>(5 * kSubpixel), ToScalar(color), cv::FILLED,
             cv::LINE_AA, kShift);
}

void DrawDot(cv::Mat& image, cv::Point centre_fixed, int radius_px, const Color& color) {
  cv::circle(image, centre_fixed, static_cast<int>(radius_px * kSubpixel), ToScalar(color),
             cv::FILLED, cv::LINE_AA, kShift);
}

void DrawSeries(cv::Mat& image, const Frame& frame, const Series& series) {
  if (series.dot_radius_px > 0) {
    for (const Eigen::Vector2d& p : series.points) {
      if (p.allFinite()) DrawDot(image, frame.Fixed(p), series.dot_radius_px, series.color);
    }
  }
  double dash_phase = 0.0;
  const Eigen::Vector2d* previous = nullptr;
  for (const Eigen::Vector2d& p : series.points) {
    if (!p.allFinite()) {
      previous = nullptr;
      continue;
    }
    if (previous != nullptr) DrawSegment(image, frame.Fixed(*previous), frame.Fixed(p), series, &dash_phase);
    previous = &p;
  }
  if (series.mark_start) {
    for (const Eigen::Vector2d& p : series.points) {
      if (!p.allFinite()) continue;
      DrawStartMarker(image, frame.Fixed(p), series.color);
      break;
    }
  }
}

// The legend goes into the corner of the plot area that covers the fewest data points.
void DrawLegend(cv::Mat& image, const Frame& frame, const std::vector<Series>& series) {
  std::vector<const Series*> entries;
  int text_width = 0;
  int text_height = 0;
  for (const Series& s : series) {
    if (s.label.empty()) continue;
    entries.push_back(&s);
    int baseline = 0;
    const cv::Size size = cv::getTextSize(s.label, kFont, kLabelFontScale, 1, &baseline);
    text_width = std::max(text_width, size.width);
    text_height = std::max(text_height, size.height);
  }
  if (entries.empty()) return;
  const int row = text_height + 12;
  const cv::Size box(text_width + 70, static_cast<int>(entries.size()) * row + 12);
  const int inset = 12;
  const cv::Rect& a = frame.area;
  const std::array<cv::Rect, 4> corners = {
      cv::Rect(a.x + a.width - box.width - inset, a.y + inset, box.width, box.height),
      cv::Rect(a.x + inset, a.y + inset, box.width, box.height),
      cv::Rect(a.x + a.width - box.width - inset, a.y + a.height - box.height - inset, box.width,
               box.height),
      cv::Rect(a.x + inset, a.y + a.height - box.height - inset, box.width, box.height)};
  size_t best = 0;
  long best_count = std::numeric_limits<long>::max();
  for (size_t c = 0; c < corners.size(); ++c) {
    long count = 0;
    for (const Series& s : series) {
      for (const Eigen::Vector2d& p : s.points) {
        if (p.allFinite() && corners[c].contains(cv::Point(static_cast<int>(frame.PixelX(p.x())),
                                                           static_cast<int>(frame.PixelY(p.y()))))) {
          ++count;
        }
      }
    }
    if (count < best_count) {
      best_count = count;
      best = c;
    }
  }
  const cv::Rect& r = corners[best];
  cv::rectangle(image, r, kWhite, cv::FILLED);
  cv::rectangle(image, r, kFrame, 1);
  for (size_t k = 0; k < entries.size(); ++k) {
    const int y = r.y + 6 + static_cast<int>(k) * row + row / 2;
    Series sample = *entries[k];
    sample.thickness_px = std::max(2, sample.thickness_px);
    double phase = 0.0;
    DrawSegment(image, cv::Point((r.x + 10) << kShift, y << kShift),
                cv::Point((r.x + 50) << kShift, y << kShift), sample, &phase);
    if (sample.dot_radius_px > 0) {
      // Dots as small as a map's are hard to see in the legend; the sample shows them larger.
      for (const int x : {r.x + 18, r.x + 30, r.x + 42}) {
        DrawDot(image, cv::Point(x << kShift, y << kShift), std::max(3, sample.dot_radius_px),
                sample.color);
      }
    }
    if (sample.mark_start) DrawStartMarker(image, cv::Point((r.x + 30) << kShift, y << kShift), sample.color);
    PutText(image, entries[k]->label, cv::Point(r.x + 60, y), kLabelFontScale, 0.0, 0.5);
  }
}

}  // namespace

Status PlotOptions::Validate() const {
  if (width_px < 200 || height_px < 200 || width_px > 8000 || height_px > 8000) {
    return InvalidArgument("plot: image size must be within 200..8000 pixels");
  }
  return Status::Ok();
}

std::vector<double> NiceTicks(double low, double high, int target_count, double* step) {
  VLOC_CHECK(low < high && target_count >= 1) << "NiceTicks needs a non-empty range";
  const double raw = (high - low) / target_count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double nice = 10.0 * magnitude;
  for (const double factor : {1.0, 2.0, 5.0}) {
    if (factor * magnitude >= raw) {
      nice = factor * magnitude;
      break;
    }
  }
  *step = nice;
  std::vector<double> ticks;
  for (double k = std::ceil(low / nice - 1e-9); k * nice <= high + nice * 1e-9; k += 1.0) {
    ticks.push_back(k * nice);
  }
  return ticks;
}

Status WriteLinePlotPng(const std::string& path, const std::vector<Series>& series,
                        const PlotOptions& options) {
  VLOC_RETURN_IF_ERROR(options.Validate());
  Range x_data;
  Range y_data;
  for (const Series& s : series) {
    for (const Eigen::Vector2d& p : s.points) {
      if (!p.allFinite()) continue;
      x_data.Add(p.x());
      y_data.Add(p.y());
    }
  }
  if (!x_data.valid()) return InvalidArgument("plot " + path + ": no finite point to draw");
  if (options.y_from_zero) y_data.Add(0.0);

  Frame frame;
  frame.area = cv::Rect(100, 64, options.width_px - 130, options.height_px - 64 - 84);
  frame.x = Padded(x_data);
  frame.y = Padded(y_data);
  if (options.y_from_zero && y_data.low >= 0.0) frame.y.low = 0.0;
  if (options.equal_aspect) {
    const double units_per_px = std::max(frame.x.size() / frame.area.width,
                                         frame.y.size() / frame.area.height);
    const double half_x = 0.5 * units_per_px * frame.area.width;
    const double half_y = 0.5 * units_per_px * frame.area.height;
    frame.x = {frame.x.centre() - half_x, frame.x.centre() + half_x};
    frame.y = {frame.y.centre() - half_y, frame.y.centre() + half_y};
  }

  cv::Mat image(options.height_px, options.width_px, CV_8UC3, kWhite);
  double x_step = 0.0;
  double y_step = 0.0;
  const std::vector<double> x_ticks =
      NiceTicks(frame.x.low, frame.x.high, std::max(2, frame.area.width / 110), &x_step);
  const std::vector<double> y_ticks =
      NiceTicks(frame.y.low, frame.y.high, std::max(2, frame.area.height / 80), &y_step);
  const cv::Rect& a = frame.area;
  for (const double t : x_ticks) {
    const int px = static_cast<int>(std::lround(frame.PixelX(t)));
    if (px < a.x || px > a.x + a.width) continue;
    cv::line(image, {px, a.y}, {px, a.y + a.height}, kGrid, 1);
    cv::line(image, {px, a.y + a.height}, {px, a.y + a.height + 6}, kFrame, 1);
    PutText(image, FormatTick(t, x_step), {px, a.y + a.height + 10}, kTickFontScale, 0.5, 0.0);
  }
  for (const double t : y_ticks) {
    const int py = static_cast<int>(std::lround(frame.PixelY(t)));
    if (py < a.y || py > a.y + a.height) continue;
    cv::line(image, {a.x, py}, {a.x + a.width, py}, kGrid, 1);
    cv::line(image, {a.x - 6, py}, {a.x, py}, kFrame, 1);
    PutText(image, FormatTick(t, y_step), {a.x - 10, py}, kTickFontScale, 1.0, 0.5);
  }

  // Series are clipped to the plot area, then the frame, legend and labels go on top.
  cv::Mat area_view = image(a);
  cv::Mat canvas = image.clone();
  for (const Series& s : series) DrawSeries(canvas, frame, s);
  canvas(a).copyTo(area_view);
  cv::rectangle(image, a, kFrame, 1);
  DrawLegend(image, frame, series);

  PutText(image, options.title, {options.width_px / 2, 22}, kTitleFontScale, 0.5, 0.0, 2);
  PutText(image, options.x_label, {a.x + a.width / 2, options.height_px - 30}, kLabelFontScale,
          0.5, 0.0);
  DrawVerticalText(image, options.y_label, {24, a.y + a.height / 2}, kLabelFontScale);

  // OpenCV throws for an unknown extension and returns false for an unwritable folder.
  bool written = false;
  try {
    written = cv::imwrite(path, image);
  } catch (const cv::Exception&) {
    written = false;
  }
  if (!written) return InvalidArgument("plot: cannot write " + path + " as a PNG image");
  return Status::Ok();
}

}  // namespace vloc::viz
