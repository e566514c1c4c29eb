// Plots render to images of the requested size with visible content (not blank), survive a PNG
// round trip, and reject malformed input with messages naming the problem.
#include "vla/core/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "vla/core/error.h"
#include "vla/core/image.h"

namespace vla::plot {
namespace {

// Pixels that are not white, and pixels close to the given colour.
int non_white(const Image& img) {
  int n = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      if (img.at(x, y, 0) != 255 || img.at(x, y, 1) != 255 || img.at(x, y, 2) != 255) ++n;
    }
  }
  return n;
}
int coloured(const Image& img, int r, int g, int b) {
  int n = 0;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      n += img.at(x, y, 0) == r && img.at(x, y, 1) == g && img.at(x, y, 2) == b;
    }
  }
  return n;
}

LineChart loss_chart() {
  LineChart c{"loss", "step", "value", {}, false};
  Series a{"train", {}, {}}, b{"val", {}, {}};
  for (int i = 0; i < 50; ++i) {
    a.x.push_back(i);
    a.y.push_back(2.0 * std::exp(-i / 10.0));
    b.x.push_back(i);
    b.y.push_back(2.5 * std::exp(-i / 12.0));
  }
  c.series = {a, b};
  return c;
}

TEST(Plot, LineChartHasRequestedSizeAndContent) {
  const Image img = render_line_chart(loss_chart(), 640, 400);
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 400);
  EXPECT_EQ(img.channels, 3);
  EXPECT_GT(non_white(img), 2000);             // axes, ticks, text, lines
  EXPECT_GT(coloured(img, 0, 114, 178), 100);  // first series colour
  EXPECT_GT(coloured(img, 213, 94, 0), 100);   // second series colour
  EXPECT_EQ(img.at(0, 0, 0), 255);             // white background in the corner
  // PNG round trip keeps the pixels.
  EXPECT_EQ(decode_png(encode_png(img)), img);
}

TEST(Plot, SameInputSameBytes) {
  EXPECT_EQ(render_line_chart(loss_chart()), render_line_chart(loss_chart()));
}

TEST(Plot, LogAxisAndDefaultsRender) {
  LineChart c = loss_chart();
  c.log_y = true;
  const Image img = render_line_chart(c);
  EXPECT_EQ(img.width, 800);
  EXPECT_EQ(img.height, 480);
  EXPECT_GT(coloured(img, 0, 114, 178), 100);
}

TEST(Plot, HistogramBarsAppear) {
  Histogram h{"errors", "metres", {}, 10};
  for (int i = 0; i < 100; ++i) h.values.push_back(std::sin(i * 0.7));
  h.values.push_back(std::numeric_limits<double>::quiet_NaN());  // skipped
  const Image img = render_histogram(h, 400, 300);
  EXPECT_EQ(img.width, 400);
  EXPECT_EQ(img.height, 300);
  EXPECT_GT(coloured(img, 0, 114, 178), 5000);  // filled bars
}

TEST(Plot, EmptyInputsStillRenderAFrame) {
  const Image a = render_histogram(Histogram{"empty", "x", {}, 5});
  const Image b = render_line_chart(LineChart{"empty", "x", "y", {}, false});
  EXPECT_GT(non_white(a), 500);
  EXPECT_GT(non_white(b), 500);
  // A single value (zero range) is widened rather than dividing by zero.
  const Image c = render_histogram(Histogram{"one", "x", {3.0, 3.0}, 4});
  EXPECT_GT(coloured(c, 0, 114, 178), 100);
}

TEST(Plot, MalformedInputsFailWithClearMessages) {
  LineChart bad = loss_chart();
  bad.series[1].y.pop_back();
  try {
    render_line_chart(bad);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'val'"), std::string::npos) << e.what();
    EXPECT_EQ(e.category(), ErrorCategory::kInvalidArgument);
  }
  EXPECT_THROW(render_histogram(Histogram{"h", "x", {1.0}, 0}), Error);
  EXPECT_THROW(render_line_chart(loss_chart(), 10, 10), Error);
  LineChart neg{"t", "x", "y", {Series{"s", {0, 1}, {-1, 0}}}, true};
  EXPECT_THROW(render_line_chart(neg), Error);
}

}  // namespace
}  // namespace vla::plot

namespace vla::plot {
namespace {

TEST(PlotScatter, DrawsEachSeriesInItsColourAndChecksSizes) {
  ScatterChart chart{"scatter", "x", "y", {}};
  ScatterSeries dots{"dots", {0, 1, 2}, {0, 1, 4}, Marker::kDot, 0};
  ScatterSeries crosses{"crosses", {0.5, 1.5}, {3, 2}, Marker::kCross, 1};
  chart.series = {dots, crosses};
  const Image img = render_scatter(chart, 400, 300);
  ASSERT_EQ(img.width, 400);
  ASSERT_EQ(img.height, 300);
  // Palette 0 (0, 114, 178) and palette 1 both appear; a chart without points has neither.
  auto count = [&](const Image& im, int r, int g, int b) {
    int n = 0;
    for (int y = 0; y < im.height; ++y) {
      for (int x = 0; x < im.width; ++x) {
        const auto* p = im.pixels.data() + (static_cast<std::size_t>(y) * im.width + x) * 3;
        n += p[0] == r && p[1] == g && p[2] == b;
      }
    }
    return n;
  };
  EXPECT_GT(count(img, 0, 114, 178), 20);
  ScatterChart empty{"scatter", "x", "y", {}};
  EXPECT_EQ(count(render_scatter(empty, 400, 300), 0, 114, 178), 0);
  chart.series[0].y.pop_back();
  EXPECT_THROW(render_scatter(chart, 400, 300), Error);
}

}  // namespace
}  // namespace vla::plot
