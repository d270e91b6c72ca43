#pragma once

// Line and scatter plots written as PNG images, for a person to look at (trajectory top views,
// map points, errors over time). The header is free of OpenCV types; OpenCV draws the image
// inside.
//
// A plot has a frame with "nice" ticks (1, 2 or 5 times a power of ten) and a light grid, labels
// on both axes, a title and a legend with one entry per labelled series. With `equal_aspect` one
// data unit spans as many pixels on x as on y, so a top view shows true shapes and the ticks work
// as a scale bar.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "vloc/util/status.h"

namespace vloc::viz {

struct Color {
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;
};

// kNone draws no line: with dot_radius_px > 0, a scatter plot.
enum class LineStyle { kSolid, kDashed, kNone };

// Series are drawn in order, so later ones lie on top (a scatter of map points goes first).
struct Series {
  std::string label;                    // empty: not listed in the legend
  std::vector<Eigen::Vector2d> points;  // data units; non-finite points break the line
  Color color;
  int thickness_px = 2;
  LineStyle style = LineStyle::kSolid;
  int dot_radius_px = 0;    // > 0: a filled dot of this radius at every finite point
  bool mark_start = false;  // a filled, dark-rimmed circle at the first point (and in the legend)
};

struct PlotOptions {
  std::string title;
  std::string x_label;
  std::string y_label;
  int width_px = 1200;
  int height_px = 900;
  bool equal_aspect = false;  // same pixels per data unit on both axes
  bool y_from_zero = false;   // the y range includes 0 (error plots)

  // InvalidArgument unless 200 <= width_px, height_px <= 8000.
  Status Validate() const;
};

// Draws the series and writes `path` (PNG). InvalidArgument when the options are invalid or no
// series has a finite point, or when `path` cannot be written as a PNG (naming it).
Status WriteLinePlotPng(const std::string& path, const std::vector<Series>& series,
                        const PlotOptions& options);

// Tick positions covering [low, high] with about `target_count` steps of 1, 2 or 5 times a power
// of ten; exposed for tests. Precondition: low < high, target_count >= 1.
std::vector<double> NiceTicks(double low, double high, int target_count, double* step);

}  // namespace vloc::viz
