// Line charts and histograms drawn straight into pixels: a 5x7 bitmap font, Bresenham lines,
// "nice" tick steps (1, 2, 5 x 10^k). No font files or plotting library, so core stays
// dependency-free and the same inputs give the same bytes.
#include "vla/core/plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "vla/core/error.h"

namespace vla::plot {
namespace {

// 5x7 glyphs for ASCII 32..126; each row's low 5 bits, most significant = leftmost pixel.
constexpr int kGlyphW = 5;
constexpr int kGlyphH = 7;
constexpr std::uint8_t kGlyphs[95][kGlyphH] = {
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00},  // ' '
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04},  // '!'
    {0x0A, 0x0A, 0x00, 0x00, 0x00, 0x00, 0x00},  // '"'
    {0x0A, 0x1F, 0x0A, 0x0A, 0x1F, 0x0A, 0x00},  // '#'
    {0x04, 0x0F, 0x14, 0x0E, 0x05, 0x1E, 0x04},  // '$'
    {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03},  // '%'
    {0x0C, 0x12, 0x14, 0x08, 0x15, 0x12, 0x0D},  // '&'
    {0x04, 0x04, 0x00, 0x00, 0x00, 0x00, 0x00},  // '\''
    {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02},  // '('
    {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08},  // ')'
    {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00},  // '*'
    {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00},  // '+'
    {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08},  // ','
    {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00},  // '-'
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C},  // '.'
    {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00},  // '/'
    {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E},  // '0'
    {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E},  // '1'
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F},  // '2'
    {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E},  // '3'
    {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02},  // '4'
    {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E},  // '5'
    {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E},  // '6'
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08},  // '7'
    {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E},  // '8'
    {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C},  // '9'
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00},  // ':'
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08},  // ';'
    {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02},  // '<'
    {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00},  // '='
    {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08},  // '>'
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04},  // '?'
    {0x0E, 0x11, 0x01, 0x0D, 0x15, 0x15, 0x0E},  // '@'
    {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11},  // 'A'
    {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E},  // 'B'
    {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E},  // 'C'
    {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C},  // 'D'
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F},  // 'E'
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10},  // 'F'
    {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F},  // 'G'
    {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11},  // 'H'
    {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E},  // 'I'
    {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C},  // 'J'
    {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11},  // 'K'
    {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F},  // 'L'
    {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11},  // 'M'
    {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11},  // 'N'
    {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E},  // 'O'
    {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10},  // 'P'
    {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D},  // 'Q'
    {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11},  // 'R'
    {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E},  // 'S'
    {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04},  // 'T'
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E},  // 'U'
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04},  // 'V'
    {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A},  // 'W'
    {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11},  // 'X'
    {0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04},  // 'Y'
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F},  // 'Z'
    {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E},  // '['
    {0x00, 0x10, 0x08, 0x04, 0x02, 0x01, 0x00},  // '\\'
    {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E},  // ']'
    {0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00},  // '^'
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F},  // '_'
    {0x08, 0x04, 0x00, 0x00, 0x00, 0x00, 0x00},  // '`'
    {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F},  // 'a'
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E},  // 'b'
    {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E},  // 'c'
    {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F},  // 'd'
    {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E},  // 'e'
    {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08},  // 'f'
    {0x00, 0x0F, 0x11, 0x11, 0x0F, 0x01, 0x0E},  // 'g'
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11},  // 'h'
    {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E},  // 'i'
    {0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0C},  // 'j'
    {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12},  // 'k'
    {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E},  // 'l'
    {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11},  // 'm'
    {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11},  // 'n'
    {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E},  // 'o'
    {0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10},  // 'p'
    {0x00, 0x00, 0x0D, 0x13, 0x0F, 0x01, 0x01},  // 'q'
    {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10},  // 'r'
    {0x00, 0x00, 0x0E, 0x10, 0x0E, 0x01, 0x1E},  // 's'
    {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06},  // 't'
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D},  // 'u'
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04},  // 'v'
    {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A},  // 'w'
    {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11},  // 'x'
    {0x00, 0x00, 0x11, 0x11, 0x0F, 0x01, 0x0E},  // 'y'
    {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F},  // 'z'
    {0x02, 0x04, 0x04, 0x08, 0x04, 0x04, 0x02},  // '{'
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04},  // '|'
    {0x08, 0x04, 0x04, 0x02, 0x04, 0x04, 0x08},  // '}'
    {0x00, 0x00, 0x08, 0x15, 0x02, 0x00, 0x00},  // '~'
};

struct Rgb {
  std::uint8_t r, g, b;
};
constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kGrid{225, 225, 225};
constexpr Rgb kAxis{60, 60, 60};
// Distinguishable on white and for common colour-vision deficiencies (Okabe-Ito order).
constexpr std::array<Rgb, 8> kPalette = {{{0, 114, 178},
                                          {213, 94, 0},
                                          {0, 158, 115},
                                          {204, 121, 167},
                                          {230, 159, 0},
                                          {86, 180, 233},
                                          {120, 120, 120},
                                          {240, 228, 66}}};

class Canvas {
 public:
  Canvas(int width, int height) : image_(width, height, 3) {
    std::fill(image_.pixels.begin(), image_.pixels.end(), std::uint8_t{255});
  }
  int width() const { return image_.width; }
  int height() const { return image_.height; }
  Image take() { return std::move(image_); }

  void set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= image_.width || y >= image_.height) return;
    std::uint8_t* p = &image_.at(x, y, 0);
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  void fill_rect(int x0, int y0, int x1, int y1, Rgb c) {  // inclusive corners
    if (x0 > x1) std::swap(x0, x1);
    if (y0 > y1) std::swap(y0, y1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) set(x, y, c);
    }
  }
  void rect_outline(int x0, int y0, int x1, int y1, Rgb c) {
    fill_rect(x0, y0, x1, y0, c);
    fill_rect(x0, y1, x1, y1, c);
    fill_rect(x0, y0, x0, y1, c);
    fill_rect(x1, y0, x1, y1, c);
  }
  // Bresenham; `thick` widens the pen to a square of that side.
  void line(int x0, int y0, int x1, int y1, Rgb c, int thick = 1) {
    const int dx = std::abs(x1 - x0), sx = x0 < x1 ? 1 : -1;
    const int dy = -std::abs(y1 - y0), sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    const int lo = -(thick - 1) / 2, hi = thick / 2;
    for (;;) {
      fill_rect(x0 + lo, y0 + lo, x0 + hi, y0 + hi, c);
      if (x0 == x1 && y0 == y1) break;
      const int e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        x0 += sx;
      }
      if (e2 <= dx) {
        err += dx;
        y0 += sy;
      }
    }
  }

  static int text_width(const std::string& text, int scale) {
    return text.empty() ? 0 : static_cast<int>(text.size()) * (kGlyphW + 1) * scale - scale;
  }
  static int text_height(int scale) { return kGlyphH * scale; }

  // Top-left anchored; characters outside ASCII 32..126 draw as '?'. `vertical` rotates the
  // text 90 degrees counter-clockwise (reads bottom to top), for the y-axis label.
  void text(int x, int y, const std::string& s, Rgb c, int scale, bool vertical = false) {
    int pen = 0;
    for (char ch : s) {
      int code = static_cast<unsigned char>(ch);
      if (code < 32 || code > 126) code = '?';
      const std::uint8_t* glyph = kGlyphs[code - 32];
      for (int row = 0; row < kGlyphH; ++row) {
        for (int col = 0; col < kGlyphW; ++col) {
          if ((glyph[row] >> (kGlyphW - 1 - col) & 1) == 0) continue;
          for (int sy = 0; sy < scale; ++sy) {
            for (int sx = 0; sx < scale; ++sx) {
              const int gx = pen + col * scale + sx, gy = row * scale + sy;
              if (vertical) {
                set(x + gy, y - gx, c);
              } else {
                set(x + gx, y + gy, c);
              }
            }
          }
        }
      }
      pen += (kGlyphW + 1) * scale;
    }
  }

 private:
  Image image_;
};

// Up to 4 significant digits, trailing zeros dropped; exponent form only for extreme values.
std::string format_tick(double v, double step) {
  if (std::abs(v) < std::abs(step) * 1e-9) v = 0.0;
  char buf[32];
  const double a = std::abs(v);
  if (a != 0.0 && (a >= 1e6 || a < 1e-3)) {
    std::snprintf(buf, sizeof(buf), "%.3g", v);
  } else {
    const int decimals =
        step > 0 ? std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 6) : 3;
    std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  }
  return buf;
}

// A 1/2/5 x 10^k step giving about `target` intervals over [lo, hi].
double nice_step(double lo, double hi, int target) {
  const double raw = (hi - lo) / std::max(1, target);
  if (!(raw > 0) || !std::isfinite(raw)) return 1.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double nice = f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0;
  return nice * mag;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool valid() const { return lo <= hi; }
  // Empty → [0, 1]; a single value → widened so it sits mid-axis.
  void finalize() {
    if (!valid()) {
      lo = 0.0;
      hi = 1.0;
    } else if (hi - lo <= std::abs(hi) * 1e-12) {
      const double pad = lo == 0.0 ? 0.5 : std::abs(lo) * 0.1;
      lo -= pad;
      hi += pad;
    }
  }
};

struct Tick {
  double value;  // in axis units (log10 for a log axis)
  std::string label;
};

std::vector<Tick> linear_ticks(Range& r, int target, bool expand) {
  const double step = nice_step(r.lo, r.hi, target);
  if (expand) {
    r.lo = std::floor(r.lo / step + 1e-9) * step;
    r.hi = std::ceil(r.hi / step - 1e-9) * step;
  }
  std::vector<Tick> ticks;
  for (double t = std::ceil(r.lo / step - 1e-9) * step; t <= r.hi + step * 1e-9; t += step) {
    ticks.push_back({t, format_tick(t, step)});
    if (ticks.size() > 64) break;
  }
  return ticks;
}

// Ticks at whole powers of ten of a log10 axis (thinned to at most ~8 labels).
std::vector<Tick> log_ticks(Range& r) {
  r.lo = std::floor(r.lo);
  r.hi = std::max(r.lo + 1.0, std::ceil(r.hi));
  const int decades = static_cast<int>(r.hi - r.lo);
  const int every = std::max(1, (decades + 7) / 8);
  std::vector<Tick> ticks;
  for (int e = static_cast<int>(r.lo); e <= static_cast<int>(r.hi); e += every) {
    char buf[32];
    if (e >= -3 && e <= 5) {
      std::snprintf(buf, sizeof(buf), "%g", std::pow(10.0, e));
    } else {
      std::snprintf(buf, sizeof(buf), "1e%d", e);
    }
    ticks.push_back({static_cast<double>(e), buf});
  }
  return ticks;
}

void check_size(int width, int height, const char* what) {
  if (width < 64 || height < 48 || width > 8192 || height > 8192) {
    throw_invalid_argument(std::string(what) + ": image size " + std::to_string(width) + "x" +
                           std::to_string(height) + " is outside 64x48 .. 8192x8192");
  }
}

// The frame shared by both chart kinds: title, axis labels, grid, ticks. Returns the plot area.
struct Frame {
  int x0, y0, x1, y1;  // plot area, inclusive pixel bounds (y0 top)
  Range xr, yr;
  int px(double x) const {
    return x0 + static_cast<int>(std::lround((x - xr.lo) / (xr.hi - xr.lo) * (x1 - x0)));
  }
  int py(double y) const {
    return y1 - static_cast<int>(std::lround((y - yr.lo) / (yr.hi - yr.lo) * (y1 - y0)));
  }
};

Frame draw_frame(Canvas& c, const std::string& title, const std::string& x_label,
                 const std::string& y_label, Range xr, Range yr, bool log_y, bool expand_x,
                 bool expand_y, bool integer_y) {
  const int s = c.width() >= 640 && c.height() >= 360 ? 2 : 1;  // text scale
  const int th = Canvas::text_height(s);
  xr.finalize();
  yr.finalize();
  const int target_x = std::max(2, c.width() / (90 * s));
  const int target_y = std::max(2, c.height() / (60 * s));
  std::vector<Tick> xt = linear_ticks(xr, target_x, expand_x);
  std::vector<Tick> yt;
  if (log_y) {
    yt = log_ticks(yr);
  } else {
    if (integer_y) yr.hi = std::max(yr.hi, yr.lo + 1.0);
    yt = linear_ticks(yr, target_y, expand_y);
    if (integer_y) {
      // Counts: drop fractional ticks.
      std::vector<Tick> whole;
      for (const Tick& t : yt) {
        if (std::abs(t.value - std::round(t.value)) < 1e-9) whole.push_back(t);
      }
      yt = whole;
    }
  }
  int y_tick_w = 0;
  for (const Tick& t : yt) y_tick_w = std::max(y_tick_w, Canvas::text_width(t.label, s));

  Frame f;
  f.xr = xr;
  f.yr = yr;
  const int pad = 6 * s;
  f.x0 = pad + (y_label.empty() ? 0 : th + pad) + y_tick_w + 4 * s;
  f.x1 = c.width() - 1 - 10 * s;
  f.y0 = pad + (title.empty() ? 0 : th + pad);
  f.y1 = c.height() - 1 - (pad + th + 4 * s + (x_label.empty() ? 0 : th + pad));
  if (f.x1 - f.x0 < 16 || f.y1 - f.y0 < 16) {
    // Tiny images: drop the margins rather than fail.
    f.x0 = 2;
    f.y0 = 2;
    f.x1 = c.width() - 3;
    f.y1 = c.height() - 3;
  }

  for (const Tick& t : xt) {
    const int x = f.px(t.value);
    c.line(x, f.y0, x, f.y1, kGrid);
    c.line(x, f.y1, x, f.y1 + 3 * s, kAxis);
    const int w = Canvas::text_width(t.label, s);
    c.text(std::clamp(x - w / 2, 0, c.width() - w), f.y1 + 5 * s, t.label, kBlack, s);
  }
  for (const Tick& t : yt) {
    const int y = f.py(t.value);
    c.line(f.x0, y, f.x1, y, kGrid);
    c.line(f.x0 - 3 * s, y, f.x0, y, kAxis);
    const int w = Canvas::text_width(t.label, s);
    c.text(f.x0 - 5 * s - w, y - th / 2, t.label, kBlack, s);
  }
  c.rect_outline(f.x0, f.y0, f.x1, f.y1, kAxis);
  if (!title.empty()) {
    const int w = Canvas::text_width(title, s);
    c.text(std::max(0, (c.width() - w) / 2), pad, title, kBlack, s);
  }
  if (!x_label.empty()) {
    const int w = Canvas::text_width(x_label, s);
    c.text(std::max(0, (f.x0 + f.x1 - w) / 2), c.height() - pad - th, x_label, kBlack, s);
  }
  if (!y_label.empty()) {
    const int w = Canvas::text_width(y_label, s);
    c.text(pad, std::min(c.height() - 1, (f.y0 + f.y1 + w) / 2), y_label, kBlack, s, true);
  }
  return f;
}

// Clips the segment to the plot area (Liang-Barsky) so lines never paint over the margins.
bool clip(double& x0, double& y0, double& x1, double& y1, const Frame& f) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = x1 - x0, dy = y1 - y0;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {x0 - f.x0, f.x1 - x0, y0 - f.y0, f.y1 - y0};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0) {
      if (q[i] < 0) return false;
    } else {
      const double t = q[i] / p[i];
      if (p[i] < 0) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
    }
  }
  if (t0 > t1) return false;
  const double nx0 = x0 + t0 * dx, ny0 = y0 + t0 * dy;
  x1 = x0 + t1 * dx;
  y1 = y0 + t1 * dy;
  x0 = nx0;
  y0 = ny0;
  return true;
}

// Legend: top-right inside the plot area, one swatch + label per labelled entry.
void draw_legend(Canvas& c, const Frame& f, const std::vector<std::pair<std::string, Rgb>>& entries,
                 int width, int height) {
  const int s = width >= 640 && height >= 360 ? 2 : 1;
  int legend_w = 0, rows = 0;
  for (const auto& [label, col] : entries) {
    if (label.empty()) continue;
    legend_w = std::max(legend_w, Canvas::text_width(label, s));
    ++rows;
  }
  if (rows == 0) return;
  const int row_h = Canvas::text_height(s) + 4 * s;
  const int box_w = legend_w + 20 * s;
  const int bx1 = f.x1 - 4 * s, bx0 = bx1 - box_w;
  const int by0 = f.y0 + 4 * s, by1 = by0 + rows * row_h + 2 * s;
  c.fill_rect(bx0, by0, bx1, by1, kWhite);
  c.rect_outline(bx0, by0, bx1, by1, kAxis);
  int row = 0;
  for (const auto& [label, col] : entries) {
    if (label.empty()) continue;
    const int y = by0 + 3 * s + row * row_h;
    c.fill_rect(bx0 + 3 * s, y + 2 * s, bx0 + 12 * s, y + Canvas::text_height(s) - 2 * s, col);
    c.text(bx0 + 16 * s, y, label, kBlack, s);
    ++row;
  }
}

}  // namespace

Image render_line_chart(const LineChart& chart, int width, int height) {
  check_size(width, height, "render_line_chart");
  Range xr, yr;
  bool any_positive = false, any_finite = false;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    if (s.x.size() != s.y.size()) {
      throw_invalid_argument("render_line_chart: series " + std::to_string(i) + " ('" + s.label +
                             "') has " + std::to_string(s.x.size()) + " x values but " +
                             std::to_string(s.y.size()) + " y values");
    }
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      double y = s.y[k];
      if (!std::isfinite(s.x[k]) || !std::isfinite(y)) continue;
      any_finite = true;
      if (chart.log_y) {
        if (y <= 0) continue;
        any_positive = true;
        y = std::log10(y);
      }
      xr.add(s.x[k]);
      yr.add(y);
    }
  }
  if (chart.log_y && !any_positive && any_finite) {
    throw_invalid_argument("render_line_chart: log_y is set but no y value is positive");
  }
  if (chart.log_y && !any_positive) {
    // Nothing to draw: an empty decade keeps the frame meaningful.
    yr.add(0.0);
    yr.add(1.0);
  }

  Canvas c(width, height);
  Frame f = draw_frame(c, chart.title, chart.x_label, chart.y_label, xr, yr, chart.log_y, false,
                       true, false);
  const int thick = width >= 640 ? 2 : 1;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    const Rgb col = kPalette[i % kPalette.size()];
    bool have_prev = false;
    double prev_x = 0, prev_y = 0;
    std::size_t drawn = 0;
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      double y = s.y[k];
      const bool ok = std::isfinite(s.x[k]) && std::isfinite(y) && (!chart.log_y || y > 0);
      if (!ok) {
        have_prev = false;  // a gap, not a line across missing data
        continue;
      }
      if (chart.log_y) y = std::log10(y);
      const double X = f.px(s.x[k]), Y = f.py(y);
      if (have_prev) {
        double ax = prev_x, ay = prev_y, bx = X, by = Y;
        if (clip(ax, ay, bx, by, f)) {
          c.line(static_cast<int>(std::lround(ax)), static_cast<int>(std::lround(ay)),
                 static_cast<int>(std::lround(bx)), static_cast<int>(std::lround(by)), col, thick);
        }
      }
      prev_x = X;
      prev_y = Y;
      have_prev = true;
      ++drawn;
    }
    if (drawn == 1) {  // a lone point would be invisible as a line
      c.fill_rect(static_cast<int>(prev_x) - 2, static_cast<int>(prev_y) - 2,
                  static_cast<int>(prev_x) + 2, static_cast<int>(prev_y) + 2, col);
    }
  }

  std::vector<std::pair<std::string, Rgb>> legend;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    legend.emplace_back(chart.series[i].label, kPalette[i % kPalette.size()]);
  }
  draw_legend(c, f, legend, width, height);
  return c.take();
}

Image render_histogram(const Histogram& hist, int width, int height) {
  check_size(width, height, "render_histogram");
  if (hist.bins < 1 || hist.bins > 10000) {
    throw_invalid_argument("render_histogram: bins must be in 1..10000, got " +
                           std::to_string(hist.bins));
  }
  Range vr;
  for (double v : hist.values) {
    if (std::isfinite(v)) vr.add(v);
  }
  vr.finalize();
  const double lo = vr.lo, hi = vr.hi, bw = (hi - lo) / hist.bins;
  std::vector<int> counts(static_cast<std::size_t>(hist.bins), 0);
  int max_count = 0;
  for (double v : hist.values) {
    if (!std::isfinite(v)) continue;
    const int b = std::clamp(static_cast<int>((v - lo) / bw), 0, hist.bins - 1);
    max_count = std::max(max_count, ++counts[static_cast<std::size_t>(b)]);
  }
  Range xr, yr;
  xr.add(lo);
  xr.add(hi);
  yr.add(0.0);
  yr.add(std::max(1.0, max_count * 1.05));
  Canvas c(width, height);
  Frame f = draw_frame(c, hist.title, hist.x_label, "count", xr, yr, false, false, true, true);
  for (int b = 0; b < hist.bins; ++b) {
    const int n = counts[static_cast<std::size_t>(b)];
    if (n == 0) continue;
    const int x0 = f.px(lo + b * bw), x1 = f.px(lo + (b + 1) * bw);
    const int y = f.py(n);
    c.fill_rect(x0 + 1, y, std::max(x0 + 1, x1 - 1), f.y1 - 1, kPalette[0]);
    c.rect_outline(x0, y, std::max(x0, x1), f.y1, kAxis);
  }
  return c.take();
}

Image render_scatter(const ScatterChart& chart, int width, int height) {
  check_size(width, height, "render_scatter");
  Range xr, yr;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const ScatterSeries& s = chart.series[i];
    if (s.x.size() != s.y.size()) {
      throw_invalid_argument("render_scatter: series " + std::to_string(i) + " ('" + s.label +
                             "') has " + std::to_string(s.x.size()) + " x values but " +
                             std::to_string(s.y.size()) + " y values");
    }
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      xr.add(s.x[k]);
      yr.add(s.y[k]);
    }
  }
  // Points on the frame's edge would be half drawn: 5 % of room on every side.
  for (Range* range : {&xr, &yr}) {
    if (!range->valid()) continue;
    const double pad = 0.05 * (range->hi - range->lo);
    range->lo -= pad;
    range->hi += pad;
  }
  Canvas c(width, height);
  Frame f =
      draw_frame(c, chart.title, chart.x_label, chart.y_label, xr, yr, false, true, true, false);
  const int r = width >= 640 ? 3 : 2;
  std::vector<std::pair<std::string, Rgb>> legend;
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const ScatterSeries& s = chart.series[i];
    const std::size_t colour = s.colour >= 0 ? static_cast<std::size_t>(s.colour) : i;
    const Rgb col = kPalette[colour % kPalette.size()];
    legend.emplace_back(s.label, col);
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      const int X = f.px(s.x[k]), Y = f.py(s.y[k]);
      if (s.marker == Marker::kCross) {
        c.line(X - r, Y - r, X + r, Y + r, col);
        c.line(X - r, Y + r, X + r, Y - r, col);
      } else {
        c.fill_rect(X - r + 1, Y - r + 1, X + r - 1, Y + r - 1, col);
      }
    }
  }
  draw_legend(c, f, legend, width, height);
  return c.take();
}

}  // namespace vla::plot
