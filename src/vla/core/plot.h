// Plots: line charts and histograms rendered to an RGB vla::Image, torch-free.
//
// Contract: render_* always returns a width x height, 3-channel image (white background, axes,
// ticks labelled with numbers, a legend when there are labelled series, the title on top), drawn
// with a built-in bitmap font so no font file is needed. Non-finite samples are skipped; a
// chart with no finite data still renders its frame and title. Throws vla::Error
// (kInvalidArgument) when width/height are outside 64x48 .. 8192x8192, bins is outside
// 1..10000, a series has x.size() != y.size(), or log_y is set and finite points exist but no y
// value is positive.
// Write the result with write_png() from vla/core/image.h.
#pragma once

#include <string>
#include <vector>

#include "vla/core/image.h"

namespace vla::plot {

struct Series {
  std::string label;
  std::vector<double> x, y;
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  bool log_y = false;  // non-positive y values are skipped on a log axis
};

// RGB image with axes, ticks with numbers, legend, title (built-in bitmap font).
Image render_line_chart(const LineChart& chart, int width = 800, int height = 480);

struct Histogram {
  std::string title, x_label;
  std::vector<double> values;
  int bins = 20;
};

// Bars of equal width over [min, max] of the finite values; the y axis counts samples.
Image render_histogram(const Histogram& hist, int width = 800, int height = 480);

enum class Marker { kDot, kCross };

struct ScatterSeries {
  std::string label;  // empty: not in the legend
  std::vector<double> x, y;
  Marker marker = Marker::kDot;
  int colour = -1;  // palette index; -1 = the series' index (so two series can share a colour)
};

struct ScatterChart {
  std::string title, x_label, y_label;
  std::vector<ScatterSeries> series;
};

// Points (dots or crosses) on linear axes, legend for labelled series.
Image render_scatter(const ScatterChart& chart, int width = 800, int height = 600);

}  // namespace vla::plot
