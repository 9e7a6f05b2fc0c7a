#include "amflat/report/svg_plot.hpp"

#include "amflat/io/text_file.hpp"
#include "svg_format.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <system_error>

namespace amflat {
namespace {

using svg::attr;
using svg::display_length;
using svg::line;
using svg::px;
using svg::strip_trailing_zeros;
using svg::text;
using svg::to_chars_string;
using svg::xml_escape;

const char* const kReferenceGrey = "#777777";

// Layout, px. The margins hold the tick labels, axis labels and the panel title.
constexpr double kFigureTitleHeight = 32.0;
constexpr double kMarginLeft = 72.0, kMarginRight = 16.0, kMarginTop = 28.0, kMarginBottom = 44.0;
constexpr double kMinPanelWidth = 160.0, kMinPanelHeight = 120.0, kMaxPanelSize = 100000.0;
constexpr double kTickLength = 4.0;
constexpr double kLegendFontSize = 11.0, kLegendRowHeight = 16.0, kLegendSampleLength = 22.0;

// Beyond this the range arithmetic (hi - lo) could overflow.
constexpr double kMaxMagnitude = 1e300;

// ---- numbers --------------------------------------------------------------------------------

// The power of ten of |value| (the epsilon absorbs log10(1e-3) = -2.9999999999999996).
int decade_of(double value) { return static_cast<int>(std::floor(std::log10(std::abs(value)) + 1e-9)); }

// Labels of one linear axis in one notation: fixed while the largest tick is of moderate size
// (0.001, 1200), scientific otherwise (2.5e-05); digits down to the tick step, no further.
std::vector<std::string> linear_tick_labels(const std::vector<double>& ticks, double step) {
  double largest = 0.0;
  for (const double t : ticks) largest = std::max(largest, std::abs(t));
  const bool fixed = largest >= 1e-4 && largest < 1e6;
  std::vector<std::string> labels;
  for (const double t : ticks) {
    if (t == 0.0) {
      labels.push_back("0");
    } else if (fixed) {
      labels.push_back(strip_trailing_zeros(to_chars_string(t, std::chars_format::fixed, std::max(0, -decade_of(step)))));
    } else {
      const int digits = std::max(0, decade_of(t) - decade_of(step));
      labels.push_back(strip_trailing_zeros(to_chars_string(t, std::chars_format::scientific, digits)));
    }
  }
  return labels;
}

std::string power_of_ten_label(long long exponent) {
  const double value = std::pow(10.0, static_cast<double>(exponent));
  if (exponent >= -4 && exponent < 6)
    return to_chars_string(value, std::chars_format::fixed, static_cast<int>(std::max(0LL, -exponent)));
  return to_chars_string(value, std::chars_format::scientific, 0);
}

long long floor_div(long long a, long long b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }
long long ceil_div(long long a, long long b) { return -floor_div(-a, b); }

// ---- axes -----------------------------------------------------------------------------------

struct Axis {
  bool log = false;
  double lo = 0.0, hi = 1.0;        // in axis units: the value, or its log10 on a log axis
  std::vector<double> ticks;        // axis units
  std::vector<std::string> labels;
  std::vector<double> minor_ticks;  // axis units; log axes only (2..9 within each decade)

  // 0 at lo, 1 at hi.
  double fraction(double axis_units) const { return (axis_units - lo) / (hi - lo); }
  double fraction_of_value(double value) const { return fraction(log ? std::log10(value) : value); }
};

// The smallest step 1, 2 or 5 x 10^k that covers [lo, hi] with at most `intervals` whole steps.
double nice_step(double lo, double hi, int intervals) {
  const double base = std::pow(10.0, std::floor(std::log10((hi - lo) / intervals)));
  double step = base;
  for (const double multiple : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0}) {
    step = multiple * base;
    if (std::ceil(hi / step - 1e-9) - std::floor(lo / step + 1e-9) <= intervals) break;
  }
  return step;
}

Axis linear_axis(double lo, double hi, int intervals) {
  if (!(lo <= hi)) {  // no data: an empty unit axis
    lo = 0.0;
    hi = 1.0;
  }
  if (hi - lo <= 1e-9 * std::max(std::abs(lo), std::abs(hi))) {
    // Constant data (to rounding): a band of +-10 % around it, or +-1 around zero.
    const double centre = 0.5 * (lo + hi);
    const double pad = std::abs(centre) < 1e-290 ? 1.0 : 0.1 * std::abs(centre);
    lo = centre - pad;
    hi = centre + pad;
  }
  const double step = nice_step(lo, hi, intervals);
  const auto k0 = static_cast<long long>(std::floor(lo / step + 1e-9));
  const auto k1 = std::max(k0 + 1, static_cast<long long>(std::ceil(hi / step - 1e-9)));
  Axis axis;
  axis.lo = static_cast<double>(k0) * step;
  axis.hi = static_cast<double>(k1) * step;
  // Ticks as integer multiples of the step, so that 0 is exactly 0 and errors do not accumulate.
  for (long long k = k0; k <= k1; ++k) axis.ticks.push_back(static_cast<double>(k) * step);
  axis.labels = linear_tick_labels(axis.ticks, step);
  return axis;
}

// Whole decades around [lo, hi] (both > 0), labelled every 1, 2, 5, ... decades.
Axis log_axis(double lo, double hi, int intervals) {
  if (!(lo <= hi)) {  // no data: one decade
    lo = 1.0;
    hi = 10.0;
  }
  auto e0 = static_cast<long long>(std::floor(std::log10(lo) + 1e-9));
  auto e1 = static_cast<long long>(std::ceil(std::log10(hi) - 1e-9));
  if (e1 <= e0) {  // a single power of ten: centre it
    --e0;
    ++e1;
  }
  long long every = 1;
  for (const long long multiple : {1, 2, 5, 10, 20, 50, 100}) {
    every = multiple;
    if (ceil_div(e1, every) - floor_div(e0, every) <= intervals) break;
  }
  e0 = floor_div(e0, every) * every;
  e1 = ceil_div(e1, every) * every;
  Axis axis;
  axis.log = true;
  axis.lo = static_cast<double>(e0);
  axis.hi = static_cast<double>(e1);
  for (long long e = e0; e <= e1; e += every) {
    axis.ticks.push_back(static_cast<double>(e));
    axis.labels.push_back(power_of_ten_label(e));
    if (every == 1 && e < e1)
      for (int m = 2; m <= 9; ++m) axis.minor_ticks.push_back(static_cast<double>(e) + std::log10(m));
  }
  return axis;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return lo > hi; }
};

bool drawable_value(double v, bool log) {
  return std::isfinite(v) && std::abs(v) <= kMaxMagnitude && (!log || v > 0.0);
}

// Indices of the points that can be drawn at all.
std::vector<std::size_t> drawable_points(const PlotSeries& series, bool log_y) {
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < series.x.size(); ++i)
    if (drawable_value(series.x[i], false) && drawable_value(series.y[i], log_y)) indices.push_back(i);
  return indices;
}

// ---- geometry -------------------------------------------------------------------------------

struct Box {  // a rectangle in figure px (y grows downwards)
  double x, y, w, h;
  double right() const { return x + w; }
  double bottom() const { return y + h; }
};

struct Frame {
  Box box;
  Axis x_axis, y_axis;
  double x_px(double axis_units) const { return box.x + x_axis.fraction(axis_units) * box.w; }
  double y_px(double axis_units) const { return box.bottom() - y_axis.fraction(axis_units) * box.h; }
  double x_px_of_value(double value) const { return box.x + x_axis.fraction_of_value(value) * box.w; }
  double y_px_of_value(double value) const { return box.bottom() - y_axis.fraction_of_value(value) * box.h; }
};

// Positions (into `drawable`) of the points to draw: all of them, or, beyond `limit`, the first,
// the last and each bucket's lowest and highest point, so that peaks and spikes survive.
std::vector<std::size_t> kept_positions(const std::vector<std::size_t>& drawable, const std::vector<double>& y,
                                        int limit) {
  const std::size_t n = drawable.size();
  std::vector<std::size_t> kept;
  if (limit <= 0 || n <= static_cast<std::size_t>(limit)) {
    for (std::size_t p = 0; p < n; ++p) kept.push_back(p);
    return kept;
  }
  const std::size_t buckets = (static_cast<std::size_t>(std::max(limit, 4)) - 2) / 2;
  kept.push_back(0);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t begin = b * n / buckets, end = (b + 1) * n / buckets;
    std::size_t low = begin, high = begin;
    for (std::size_t p = begin; p < end; ++p) {
      if (y[drawable[p]] < y[drawable[low]]) low = p;
      if (y[drawable[p]] > y[drawable[high]]) high = p;
    }
    kept.push_back(std::min(low, high));
    kept.push_back(std::max(low, high));
  }
  kept.push_back(n - 1);
  kept.erase(std::unique(kept.begin(), kept.end()), kept.end());  // already sorted
  return kept;
}

// ---- SVG ------------------------------------------------------------------------------------

std::string clip_id(const Box& box) { return svg::clip_id(box.x, box.y, box.w, box.h); }

std::string series_color(const PlotSeries& series, std::size_t index) {
  return series.color.empty() ? svg::palette_color(index) : series.color;
}

std::string series_label(const PlotSeries& series, std::size_t index) {
  return series.label.empty() ? "series " + std::to_string(index + 1) : series.label;
}

const char* const kDash = " stroke-dasharray=\"6 4\"";

void append_grid(std::string& out, const Frame& f) {
  out += "<g class=\"grid\" stroke=\"#e3e3e3\">\n";
  for (const double t : f.x_axis.ticks) line(out, f.x_px(t), f.box.y, f.x_px(t), f.box.bottom(), "");
  for (const double t : f.y_axis.ticks) line(out, f.box.x, f.y_px(t), f.box.right(), f.y_px(t), "");
  out += "</g>\n";
}

void append_axes(std::string& out, const Frame& f) {
  const Box& b = f.box;
  out += "<g class=\"axis x\">\n<g class=\"ticks\" stroke=\"#333333\">\n";
  for (const double t : f.x_axis.ticks) line(out, f.x_px(t), b.bottom(), f.x_px(t), b.bottom() + kTickLength, "");
  out += "</g>\n<g class=\"tick-labels\" font-size=\"11\" fill=\"#333333\" text-anchor=\"middle\">\n";
  for (std::size_t i = 0; i < f.x_axis.ticks.size(); ++i)
    text(out, f.x_px(f.x_axis.ticks[i]), b.bottom() + kTickLength + 12, f.x_axis.labels[i], "");
  out += "</g>\n</g>\n<g class=\"axis y\">\n<g class=\"ticks\" stroke=\"#333333\">\n";
  for (const double t : f.y_axis.ticks) line(out, b.x - kTickLength, f.y_px(t), b.x, f.y_px(t), "");
  for (const double t : f.y_axis.minor_ticks) line(out, b.x - kTickLength / 2, f.y_px(t), b.x, f.y_px(t), "");
  out += "</g>\n<g class=\"tick-labels\" font-size=\"11\" fill=\"#333333\" text-anchor=\"end\">\n";
  for (std::size_t i = 0; i < f.y_axis.ticks.size(); ++i)  // dy centres the digits on the tick
    text(out, b.x - kTickLength - 3, f.y_px(f.y_axis.ticks[i]), f.y_axis.labels[i], " dy=\"0.32em\"");
  out += "</g>\n</g>\n";
}

void append_labels(std::string& out, const Frame& f, const PlotPanel& panel, double cell_x, double cell_y) {
  const Box& b = f.box;
  if (!panel.title.empty())
    text(out, b.x, cell_y + 18, panel.title, " class=\"panel-title\" font-size=\"13\" font-weight=\"bold\" fill=\"#111111\"");
  if (!panel.x_label.empty())
    text(out, b.x + b.w / 2, b.bottom() + 34, panel.x_label,
         " class=\"axis-label x\" font-size=\"12\" fill=\"#222222\" text-anchor=\"middle\"");
  if (!panel.y_label.empty()) {
    const double x = cell_x + 13, y = b.y + b.h / 2;
    text(out, x, y, panel.y_label,
         " class=\"axis-label y\" font-size=\"12\" fill=\"#222222\" text-anchor=\"middle\" transform=\"rotate(-90 " + px(x) +
             " " + px(y) + ")\"");
  }
}

struct Pixel {
  double x, y;
};
using Run = std::vector<Pixel>;  // points drawn as one polyline (or a dot when alone)

// The series in pixels, split where the kept points skip an undrawable one (they may skip
// drawable ones: downsampling).
std::vector<Run> pixel_runs(const Frame& f, const PlotSeries& s, const std::vector<std::size_t>& drawable,
                            int max_points) {
  const std::vector<std::size_t> kept = kept_positions(drawable, s.y, max_points);
  std::vector<Run> runs;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    if (k == 0 || drawable[kept[k]] - drawable[kept[k - 1]] != kept[k] - kept[k - 1]) runs.emplace_back();
    const std::size_t i = drawable[kept[k]];
    runs.back().push_back({f.x_px_of_value(s.x[i]), f.y_px_of_value(s.y[i])});
  }
  return runs;
}

void append_series(std::string& out, const PlotSeries& s, const std::string& color, const std::vector<Run>& runs) {
  out += "<g class=\"series\"" + attr("stroke", color) + " stroke-width=\"1.5\" stroke-linejoin=\"round\" fill=\"none\"" +
         (s.dashed ? kDash : "") + ">\n";
  for (const Run& run : runs) {
    if (run.size() == 1) {
      out += "<circle cx=\"" + px(run[0].x) + "\" cy=\"" + px(run[0].y) + "\" r=\"2\"" + attr("fill", color) +
             " stroke=\"none\"/>\n";
      continue;
    }
    out += "<polyline points=\"";
    for (std::size_t k = 0; k < run.size(); ++k) out += (k == 0 ? "" : " ") + px(run[k].x) + "," + px(run[k].y);
    out += "\"/>\n";
  }
  out += "</g>\n";
}

struct ShownReference {
  const ReferenceLine* line;
  double y;         // px
  double baseline;  // px, of the label
  Box label_box;    // estimated extent of the label
};

// Lines outside the axis range (possible with include_in_range = false) are left out, labels too.
std::vector<ShownReference> shown_references(const Frame& f, const std::vector<ReferenceLine>& lines) {
  std::vector<ShownReference> shown;
  for (const ReferenceLine& r : lines) {
    if (!drawable_value(r.y, f.y_axis.log)) continue;
    const double u = f.y_axis.fraction_of_value(r.y);
    if (u < -1e-9 || u > 1 + 1e-9) continue;
    const double y = f.y_px_of_value(r.y);
    const double baseline = y - 14 < f.box.y ? y + 12 : y - 4;  // below the line when it hugs the top
    const double width = 0.6 * 10 * static_cast<double>(display_length(r.label));
    shown.push_back({&r, y, baseline, {f.box.right() - 4 - width, baseline - 9, width, 11}});
  }
  return shown;
}

std::string reference_color(const ReferenceLine& r) { return r.color.empty() ? kReferenceGrey : r.color; }

void append_reference_lines(std::string& out, const Frame& f, const std::vector<ShownReference>& shown,
                            const std::string& clip) {
  if (shown.empty()) return;
  out += "<g class=\"reference-lines\" clip-path=\"url(#" + clip + ")\" stroke-width=\"1\" stroke-dasharray=\"4 3\">\n";
  for (const ShownReference& r : shown) line(out, f.box.x, r.y, f.box.right(), r.y, attr("stroke", reference_color(*r.line)));
  out += "</g>\n<g class=\"reference-labels\" font-size=\"10\" text-anchor=\"end\">\n";
  for (const ShownReference& r : shown)
    if (!r.line->label.empty())
      text(out, f.box.right() - 4, r.baseline, r.line->label, attr("fill", reference_color(*r.line)));
  out += "</g>\n";
}

struct ShownMarker {
  const XMarker* marker;
  double x;       // px
  Box label_box;  // estimated extent of the label
};

// Markers outside the x axis (or not finite) are left out. Labels hang right of the line at the
// top, or left of it when they would leave the plot area.
std::vector<ShownMarker> shown_markers(const Frame& f, const std::vector<XMarker>& markers) {
  std::vector<ShownMarker> shown;
  for (const XMarker& m : markers) {
    if (!drawable_value(m.x, false)) continue;
    const double u = f.x_axis.fraction_of_value(m.x);
    if (u < -1e-9 || u > 1 + 1e-9) continue;
    const double x = f.x_px_of_value(m.x);
    const double width = 0.6 * 10 * static_cast<double>(display_length(m.label));
    const double left = x + 3 + width > f.box.right() ? x - 3 - width : x + 3;
    shown.push_back({&m, x, {left, f.box.y + 2, width, 11}});
  }
  return shown;
}

std::string marker_color(const XMarker& m) { return m.color.empty() ? "#444444" : m.color; }

void append_markers(std::string& out, const Frame& f, const std::vector<ShownMarker>& shown) {
  if (shown.empty()) return;
  out += "<g class=\"x-markers\" stroke-width=\"1\" stroke-dasharray=\"2 3\">\n";
  for (const ShownMarker& m : shown) line(out, m.x, f.box.y, m.x, f.box.bottom(), attr("stroke", marker_color(*m.marker)));
  out += "</g>\n<g class=\"x-marker-labels\" font-size=\"10\">\n";
  for (const ShownMarker& m : shown)
    text(out, m.label_box.x, m.label_box.bottom() - 2, m.marker->label, attr("fill", marker_color(*m.marker)));
  out += "</g>\n";
}

// Liang-Barsky: whether the segment a-b (a point when a == b) meets the box.
bool segment_meets(const Box& b, Pixel a, Pixel c) {
  const double dx = c.x - a.x, dy = c.y - a.y;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a.x - b.x, b.right() - a.x, a.y - b.y, b.bottom() - a.y};
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

bool boxes_meet(const Box& a, const Box& b) {
  return a.x <= b.right() && b.x <= a.right() && a.y <= b.bottom() && b.y <= a.bottom();
}

// How much a legend at `box` would hide: data segments under it, and reference labels (worse).
double legend_cost(const Box& box, const std::vector<std::vector<Run>>& runs, const std::vector<ShownReference>& refs,
                   const std::vector<ShownMarker>& markers) {
  double cost = 0.0;
  for (const ShownMarker& m : markers) {
    cost += segment_meets(box, {m.x, box.y - 1e9}, {m.x, box.y + 1e9});
    if (!m.marker->label.empty() && boxes_meet(box, m.label_box)) cost += 1000.0;
  }
  for (const std::vector<Run>& series : runs)
    for (const Run& run : series)
      for (std::size_t k = 0; k < run.size(); ++k) cost += segment_meets(box, run[k == 0 ? 0 : k - 1], run[k]);
  for (const ShownReference& r : refs) {
    cost += segment_meets(box, {box.x - 1e9, r.y}, {box.x + 1e9, r.y});
    if (!r.line->label.empty() && boxes_meet(box, r.label_box)) cost += 1000.0;
  }
  return cost;
}

// In the corner of the plot area that hides the least (top right, top left, bottom right,
// bottom left on ties); the width is estimated from the label lengths (no font metrics).
void append_legend(std::string& out, const Frame& f, const std::vector<PlotSeries>& series,
                   const std::vector<std::vector<Run>>& runs, const std::vector<ShownReference>& refs,
                   const std::vector<ShownMarker>& markers) {
  if (series.empty()) return;
  std::size_t longest = 0;
  for (std::size_t i = 0; i < series.size(); ++i) longest = std::max(longest, display_length(series_label(series[i], i)));
  const double width = 8 + kLegendSampleLength + 6 + 0.6 * kLegendFontSize * static_cast<double>(longest) + 8;
  const double height = 6 + kLegendRowHeight * static_cast<double>(series.size());
  const double right = std::max(f.box.x, f.box.right() - 6 - width), left = f.box.x + 6;
  const double top = f.box.y + 6, bottom = std::max(f.box.y, f.box.bottom() - 6 - height);
  Box best{right, top, width, height};
  double best_cost = legend_cost(best, runs, refs, markers);
  for (const Box candidate :
       {Box{left, top, width, height}, Box{right, bottom, width, height}, Box{left, bottom, width, height}}) {
    const double cost = legend_cost(candidate, runs, refs, markers);
    if (cost < best_cost) {
      best = candidate;
      best_cost = cost;
    }
  }
  out += "<g class=\"legend\" font-size=\"11\">\n<rect x=\"" + px(best.x) + "\" y=\"" + px(best.y) + "\" width=\"" +
         px(width) + "\" height=\"" + px(height) + "\" fill=\"#ffffff\" fill-opacity=\"0.85\" stroke=\"#cccccc\"/>\n";
  for (std::size_t i = 0; i < series.size(); ++i) {
    const double y = best.y + 3 + kLegendRowHeight * (static_cast<double>(i) + 0.5);
    out += "<g class=\"legend-entry\">\n";
    line(out, best.x + 8, y, best.x + 8 + kLegendSampleLength, y,
         attr("stroke", series_color(series[i], i)) + " stroke-width=\"2\"" + (series[i].dashed ? kDash : ""));
    text(out, best.x + 8 + kLegendSampleLength + 6, y, series_label(series[i], i), " dy=\"0.32em\" fill=\"#222222\"");
    out += "</g>\n";
  }
  out += "</g>\n";
}

void append_panel(std::string& out, const Figure& figure, const PlotPanel& panel, double cell_x, double cell_y) {
  Frame f;
  f.box = {cell_x + kMarginLeft, cell_y + kMarginTop, figure.panel_width - kMarginLeft - kMarginRight,
           figure.panel_height - kMarginTop - kMarginBottom};
  std::vector<std::vector<std::size_t>> drawable;
  Range xr, yr;
  for (const PlotSeries& s : panel.series) {
    drawable.push_back(drawable_points(s, panel.log_y));
    for (const std::size_t i : drawable.back()) {
      xr.add(s.x[i]);
      yr.add(s.y[i]);
    }
  }
  const bool has_data = !xr.empty();
  for (const ReferenceLine& r : panel.reference_lines)
    if (r.include_in_range && drawable_value(r.y, panel.log_y)) yr.add(r.y);
  // About one x tick per 70 px and one y tick per 28 px keeps the labels apart.
  const int x_intervals = std::max(2, static_cast<int>(f.box.w / 70));
  const int y_intervals = std::max(2, static_cast<int>(f.box.h / 28));
  f.x_axis = linear_axis(xr.lo, xr.hi, x_intervals);
  f.y_axis = panel.log_y ? log_axis(yr.lo, yr.hi, y_intervals) : linear_axis(yr.lo, yr.hi, y_intervals);

  std::vector<std::vector<Run>> runs;
  for (std::size_t i = 0; i < panel.series.size(); ++i)
    runs.push_back(pixel_runs(f, panel.series[i], drawable[i], figure.max_points_per_series));
  const std::vector<ShownReference> refs = shown_references(f, panel.reference_lines);
  const std::vector<ShownMarker> markers = shown_markers(f, figure.x_markers);

  const std::string clip = clip_id(f.box);
  out += "<g class=\"panel\">\n<defs><clipPath" + attr("id", clip) + "><rect x=\"" + px(f.box.x) + "\" y=\"" +
         px(f.box.y) + "\" width=\"" + px(f.box.w) + "\" height=\"" + px(f.box.h) + "\"/></clipPath></defs>\n";
  append_grid(out, f);
  append_reference_lines(out, f, refs, clip);
  append_markers(out, f, markers);
  out += "<g class=\"data\" clip-path=\"url(#" + clip + ")\">\n";
  for (std::size_t i = 0; i < panel.series.size(); ++i)
    append_series(out, panel.series[i], series_color(panel.series[i], i), runs[i]);
  out += "</g>\n<rect class=\"frame\" x=\"" + px(f.box.x) + "\" y=\"" + px(f.box.y) + "\" width=\"" + px(f.box.w) +
         "\" height=\"" + px(f.box.h) + "\" fill=\"none\" stroke=\"#333333\"/>\n";
  append_axes(out, f);
  append_labels(out, f, panel, cell_x, cell_y);
  append_legend(out, f, panel.series, runs, refs, markers);
  if (!has_data)
    text(out, f.box.x + f.box.w / 2, f.box.y + f.box.h / 2, "no data",
         " class=\"no-data\" font-size=\"12\" fill=\"#888888\" text-anchor=\"middle\"");
  out += "</g>\n";
}

void validate(const Figure& figure) {
  if (figure.columns < 1)
    throw std::invalid_argument("render_svg: columns must be at least 1, got " + std::to_string(figure.columns));
  const auto in_range = [](double v, double min) { return v >= min && v <= kMaxPanelSize; };  // false for NaN
  if (!in_range(figure.panel_width, kMinPanelWidth) || !in_range(figure.panel_height, kMinPanelHeight))
    throw std::invalid_argument("render_svg: panel size " + px(figure.panel_width) + " x " + px(figure.panel_height) +
                                " px is outside [160, 100000] x [120, 100000]");
  for (const PlotPanel& panel : figure.panels)
    for (const PlotSeries& s : panel.series)
      if (s.x.size() != s.y.size())
        throw std::invalid_argument("render_svg: panel '" + panel.title + "', series '" + s.label + "': x has " +
                                    std::to_string(s.x.size()) + " points, y has " + std::to_string(s.y.size()));
}

}  // namespace

std::string render_svg(const Figure& figure) {
  validate(figure);
  const std::size_t n = figure.panels.size();
  const std::size_t columns = std::min(static_cast<std::size_t>(figure.columns), std::max<std::size_t>(n, 1));
  const std::size_t rows = std::max<std::size_t>(1, (n + columns - 1) / columns);
  const double top = figure.title.empty() ? 0.0 : kFigureTitleHeight;
  const double width = static_cast<double>(columns) * figure.panel_width;
  const double height = top + static_cast<double>(rows) * figure.panel_height;
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + px(width) + "\" height=\"" + px(height) +
         "\" viewBox=\"0 0 " + px(width) + " " + px(height) + "\" font-family=\"sans-serif\">\n";
  if (!figure.title.empty()) out += "<title>" + xml_escape(figure.title) + "</title>\n";
  // An opaque background: viewers in dark mode would otherwise show dark text on a dark page.
  out += "<rect class=\"background\" width=\"" + px(width) + "\" height=\"" + px(height) + "\" fill=\"#ffffff\"/>\n";
  if (!figure.title.empty())
    text(out, width / 2, 22, figure.title,
         " class=\"figure-title\" font-size=\"15\" font-weight=\"bold\" fill=\"#111111\" text-anchor=\"middle\"");
  for (std::size_t i = 0; i < n; ++i)
    append_panel(out, figure, figure.panels[i], static_cast<double>(i % columns) * figure.panel_width,
                 top + static_cast<double>(i / columns) * figure.panel_height);
  out += "</svg>\n";
  return out;
}

void write_svg(const std::string& path, const Figure& figure) {
  write_text_file(path, render_svg(figure));  // rendered first: an invalid figure never touches the file
}

}  // namespace amflat
