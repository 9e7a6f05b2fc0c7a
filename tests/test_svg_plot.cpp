// SVG plots: parsed back with an XML parser and checked for structure, the data-to-pixel
// transform, 1-2-5 and decade ticks, downsampling that keeps extremes, escaping and atomic writes.
#include "amflat/report/svg_plot.hpp"

#include "temp_files.hpp"
#include "xml_test_helpers.hpp"

#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>
#include <sys/stat.h>

namespace amflat {
namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;
using amflat::testing::class_of;
using amflat::testing::find_all;
using amflat::testing::find_one;
using amflat::testing::parse;

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
constexpr double kPixelTolerance = 0.005 + 1e-9;  // coordinates are rounded to 0.01 px

std::string temp_path(const std::string& name) { return std::string(AMFLAT_BINARY_DIR) + "/test_svg_plot_" + name; }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

bool exists(const std::string& path) { return std::ifstream(path).good(); }

std::string attr(const XMLElement* e, const char* name) {
  const char* value = e->Attribute(name);
  return value ? value : "";
}

double number(const XMLElement* e, const char* name) {
  const char* value = e->Attribute(name);
  EXPECT_NE(value, nullptr) << "missing attribute " << name;
  return value ? std::strtod(value, nullptr) : kNaN;
}

struct Point {
  double x, y;
};

std::vector<Point> polyline_points(const XMLElement* polyline) {
  std::vector<Point> points;
  std::stringstream stream(attr(polyline, "points"));
  std::string pair;
  while (stream >> pair) {
    const auto comma = pair.find(',');
    points.push_back({std::strtod(pair.substr(0, comma).c_str(), nullptr),
                      std::strtod(pair.substr(comma + 1).c_str(), nullptr)});
  }
  return points;
}

struct Box {
  double x, y, w, h;
};

// The plot area of a panel, read from its clip rectangle.
Box plot_box(const XMLElement* panel) {
  const XMLElement* rect = find_one(find_one(panel, "clipPath"), "rect");
  return {number(rect, "x"), number(rect, "y"), number(rect, "width"), number(rect, "height")};
}

struct Tick {
  std::string label;
  double value;
  double position;  // px along the axis: x for the x axis, y for the y axis
};

std::vector<Tick> ticks(const XMLElement* panel, const std::string& axis) {
  std::vector<Tick> result;
  const XMLElement* labels = find_one(find_one(panel, "g", "axis " + axis), "g", "tick-labels");
  for (const XMLElement* t : find_all(labels, "text")) {
    const std::string label = t->GetText() ? t->GetText() : "";
    result.push_back({label, std::strtod(label.c_str(), nullptr), number(t, axis == "x" ? "x" : "y")});
  }
  return result;
}

std::vector<const XMLElement*> panels(const XMLDocument& doc) { return find_all(doc.RootElement(), "g", "panel"); }

PlotSeries series(const std::string& label, std::vector<double> x, std::vector<double> y) {
  PlotSeries s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

Figure one_panel(PlotPanel panel) {
  Figure figure;
  figure.panels.push_back(std::move(panel));
  return figure;
}

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> v(n);
  for (int i = 0; i < n; ++i) v[i] = a + (b - a) * i / (n - 1);
  return v;
}

// Expected pixel of a value on a linear axis spanning [lo, hi] over [start, start + length].
double x_pixel(double value, double lo, double hi, const Box& b) { return b.x + (value - lo) / (hi - lo) * b.w; }
double y_pixel(double value, double lo, double hi, const Box& b) { return b.y + b.h - (value - lo) / (hi - lo) * b.h; }

// Checks that tick values are consecutive integer multiples of a 1, 2 or 5 x 10^k step that
// cover [data_lo, data_hi]; returns the step.
double expect_125_ticks(const std::vector<Tick>& t, double data_lo, double data_hi) {
  EXPECT_GE(t.size(), 3u);
  if (t.size() < 2) return kNaN;
  const double step = t[1].value - t[0].value;
  EXPECT_GT(step, 0.0);
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  EXPECT_TRUE(std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 || std::abs(mantissa - 5) < 1e-6)
      << "step " << step;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double k = t[i].value / step;
    EXPECT_NEAR(k, std::round(k), 1e-6) << t[i].label;
    if (i > 0) {
      EXPECT_NEAR(t[i].value - t[i - 1].value, step, 1e-6 * step) << t[i].label;
    }
  }
  const double slack = 1e-9 * std::max(std::abs(data_lo), std::abs(data_hi));
  EXPECT_LE(t.front().value, data_lo + slack);
  EXPECT_GE(t.back().value, data_hi - slack);
  // Covering, not swamping: the data spans more than a third of the axis.
  EXPECT_GT(data_hi - data_lo, (t.back().value - t.front().value) / 3);
  return step;
}

TEST(SvgPlot, StandaloneWellFormedDocumentWithGridLayout) {
  Figure figure;
  figure.title = "Tracking";
  figure.columns = 2;
  for (int i = 0; i < 3; ++i) {
    PlotPanel panel;
    panel.title = "panel " + std::to_string(i);
    panel.series.push_back(series("e", {0, 1, 2}, {0, 1, 0}));
    figure.panels.push_back(panel);
  }
  const std::string svg = render_svg(figure);
  const auto doc = parse(svg);
  const XMLElement* root = doc->RootElement();
  ASSERT_NE(root, nullptr);
  EXPECT_STREQ(root->Name(), "svg");
  EXPECT_EQ(attr(root, "xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_EQ(attr(root, "version"), "1.1");
  // Two columns of 520 px; a 32 px title and two rows of 220 px.
  EXPECT_EQ(attr(root, "width"), "1040");
  EXPECT_EQ(attr(root, "height"), "472");
  EXPECT_EQ(attr(root, "viewBox"), "0 0 1040 472");
  EXPECT_EQ(svg.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>", 0), 0u);
  // Nothing external: the namespace is the only URL, no scripts, images or style sheets.
  EXPECT_EQ(svg.find("http"), svg.rfind("http"));
  for (const char* tag : {"<script", "<image", "<style", "<use", "href", "@import"})
    EXPECT_EQ(svg.find(tag), std::string::npos) << tag;

  const auto p = panels(*doc);
  ASSERT_EQ(p.size(), 3u);
  const Box third = plot_box(p[2]);  // row 2, column 1: margins 72 left, 28 top
  EXPECT_DOUBLE_EQ(third.x, 72);
  EXPECT_DOUBLE_EQ(third.y, 32 + 220 + 28);
  EXPECT_DOUBLE_EQ(third.w, 520 - 72 - 16);
  EXPECT_DOUBLE_EQ(third.h, 220 - 28 - 44);
  EXPECT_DOUBLE_EQ(plot_box(p[1]).x, 520 + 72);
  EXPECT_EQ(find_one(p[1], "text", "panel-title")->GetText(), std::string("panel 1"));
  EXPECT_EQ(find_one(root, "text", "figure-title")->GetText(), std::string("Tracking"));

  // A figure without panels is still a document.
  EXPECT_STREQ(parse(render_svg(Figure{}))->RootElement()->Name(), "svg");

  // Each panel clips its data to its own plot area.
  std::vector<std::string> ids;
  for (const XMLElement* panel : p) {
    const std::string id = attr(find_one(panel, "clipPath"), "id");
    EXPECT_EQ(attr(find_one(panel, "g", "data"), "clip-path"), "url(#" + id + ")");
    EXPECT_EQ(std::count(ids.begin(), ids.end(), id), 0) << id;
    ids.push_back(id);
  }
}

TEST(SvgPlot, OnePolylineAndOneLegendEntryPerSeries) {
  PlotPanel panel;
  const std::vector<double> t = linspace(0, 2, 21);
  for (int k = 0; k < 3; ++k) {
    std::vector<double> y;
    for (const double ti : t) y.push_back(std::sin(ti + k));
    panel.series.push_back(series("joint " + std::to_string(k + 1), t, y));
  }
  panel.series[2].color = "rebeccapurple";
  panel.series[1].dashed = true;
  const auto doc = parse(render_svg(one_panel(panel)));
  const XMLElement* p = panels(*doc).at(0);
  const auto groups = find_all(p, "g", "series");
  const auto entries = find_all(p, "g", "legend-entry");
  ASSERT_EQ(groups.size(), 3u);
  ASSERT_EQ(find_all(p, "polyline").size(), 3u);
  ASSERT_EQ(entries.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(find_all(groups[k], "polyline").size(), 1u);
    EXPECT_EQ(polyline_points(find_one(groups[k], "polyline")).size(), t.size());
    EXPECT_EQ(find_one(entries[k], "text")->GetText(), "joint " + std::to_string(k + 1));
    // The legend sample has the series' colour and dash.
    const XMLElement* sample = find_one(entries[k], "line");
    EXPECT_EQ(attr(sample, "stroke"), attr(groups[k], "stroke"));
    EXPECT_EQ(attr(sample, "stroke-dasharray").empty(), k != 1);
    EXPECT_EQ(attr(groups[k], "stroke-dasharray").empty(), k != 1);
  }
  EXPECT_EQ(attr(groups[0], "stroke"), "#0072B2");  // Okabe-Ito, in order
  EXPECT_EQ(attr(groups[1], "stroke"), "#D55E00");
  EXPECT_EQ(attr(groups[2], "stroke"), "rebeccapurple");
}

// Whether the polyline passes through the rectangle, sampling each segment finely.
bool crosses(const std::vector<Point>& points, const Box& r) {
  for (std::size_t i = 1; i < points.size(); ++i)
    for (int k = 0; k <= 100; ++k) {
      const double x = points[i - 1].x + (points[i].x - points[i - 1].x) * k / 100.0;
      const double y = points[i - 1].y + (points[i].y - points[i - 1].y) * k / 100.0;
      if (x >= r.x && x <= r.x + r.w && y >= r.y && y <= r.y + r.h) return true;
    }
  return false;
}

TEST(SvgPlot, LegendGoesToTheCornerThatHidesNoData) {
  for (const bool rising : {true, false}) {
    PlotPanel panel;
    const std::vector<double> x = linspace(0, 1, 101);
    std::vector<double> y;
    for (const double xi : x) y.push_back(rising ? xi : 1 - xi);
    panel.series.push_back(series(rising ? "rising" : "falling", x, y));
    const auto doc = parse(render_svg(one_panel(panel)));
    const XMLElement* p = panels(*doc).at(0);
    const Box b = plot_box(p);
    const XMLElement* rect = find_one(find_one(p, "g", "legend"), "rect");
    const Box legend{number(rect, "x"), number(rect, "y"), number(rect, "width"), number(rect, "height")};
    SCOPED_TRACE(rising ? "rising" : "falling");
    // A rising line passes the top right corner: the legend moves to the top left.
    EXPECT_NEAR(legend.y, b.y + 6, kPixelTolerance);
    if (rising) {
      EXPECT_NEAR(legend.x, b.x + 6, kPixelTolerance);
    } else {
      EXPECT_NEAR(legend.x + legend.w, b.x + b.w - 6, kPixelTolerance);
    }
    EXPECT_FALSE(crosses(polyline_points(find_one(p, "polyline")), legend));
  }
}

TEST(SvgPlot, UnitSeriesMapsOntoThePlotArea) {
  PlotPanel panel;
  const std::vector<double> x = linspace(0, 1, 13);  // twelfths: pixel positions with long fractions
  panel.series.push_back(series("y = x", x, x));
  const std::string svg = render_svg(one_panel(panel));
  const auto doc = parse(svg);
  const XMLElement* p = panels(*doc).at(0);
  const Box b = plot_box(p);
  // [0, 1] is already a whole-tick range: the axes are exactly [0, 1].
  const auto xt = ticks(p, "x"), yt = ticks(p, "y");
  ASSERT_FALSE(xt.empty());
  ASSERT_FALSE(yt.empty());
  EXPECT_EQ(xt.front().label, "0");
  EXPECT_EQ(xt.back().label, "1");
  EXPECT_EQ(yt.front().label, "0");
  EXPECT_EQ(yt.back().label, "1");
  const auto points = polyline_points(find_one(p, "polyline"));
  ASSERT_EQ(points.size(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_NEAR(points[i].x, b.x + x[i] * b.w, kPixelTolerance) << i;
    EXPECT_NEAR(points[i].y, b.y + b.h - x[i] * b.h, kPixelTolerance) << i;
  }
  // Tick labels sit at their values.
  for (const Tick& t : xt) EXPECT_NEAR(t.position, b.x + t.value * b.w, kPixelTolerance) << t.label;
  for (const Tick& t : yt) EXPECT_NEAR(t.position, b.y + b.h - t.value * b.h, kPixelTolerance) << t.label;
  // Coordinates carry at most two decimals.
  const std::string raw = attr(find_one(p, "polyline"), "points");
  std::size_t decimals = 0, most = 0;
  bool after_point = false;
  for (const char c : raw) {
    if (c == '.') after_point = true, decimals = 0;
    else if (std::isdigit(static_cast<unsigned char>(c)) && after_point) most = std::max(most, ++decimals);
    else after_point = false;
  }
  EXPECT_LE(most, 2u);
}

TEST(SvgPlot, ShiftedSeriesMapsThroughTheTickedRange) {
  PlotPanel panel;
  const std::vector<double> x = linspace(-3, 17, 41);
  std::vector<double> y;
  for (const double xi : x) y.push_back(-0.004 * xi + 0.02);
  panel.series.push_back(series("line", x, y));
  const auto doc = parse(render_svg(one_panel(panel)));
  const XMLElement* p = panels(*doc).at(0);
  const Box b = plot_box(p);
  const auto xt = ticks(p, "x"), yt = ticks(p, "y");
  expect_125_ticks(xt, -3, 17);
  expect_125_ticks(yt, -0.048, 0.032);
  // The axis ends are the outer ticks, and they sit on the plot area's edges.
  EXPECT_NEAR(xt.front().position, b.x, kPixelTolerance);
  EXPECT_NEAR(xt.back().position, b.x + b.w, kPixelTolerance);
  EXPECT_NEAR(yt.front().position, b.y + b.h, kPixelTolerance);
  EXPECT_NEAR(yt.back().position, b.y, kPixelTolerance);
  const auto points = polyline_points(find_one(p, "polyline"));
  ASSERT_EQ(points.size(), x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_NEAR(points[i].x, x_pixel(x[i], xt.front().value, xt.back().value, b), kPixelTolerance) << i;
    EXPECT_NEAR(points[i].y, y_pixel(y[i], yt.front().value, yt.back().value, b), kPixelTolerance) << i;
  }
}

TEST(SvgPlot, TicksAreOneTwoFiveMultiplesCoveringTheData) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double scale = std::pow(10.0, -8 + 16 * unit(rng));
    const double lo = (unit(rng) - 0.5) * 4 * scale;
    const double hi = lo + (0.01 + unit(rng)) * scale;
    PlotPanel panel;
    panel.series.push_back(series("s", {lo, 0.5 * (lo + hi), hi}, {hi, lo, 0.5 * (lo + hi)}));
    const auto doc = parse(render_svg(one_panel(panel)));
    const XMLElement* p = panels(*doc).at(0);
    SCOPED_TRACE("range [" + std::to_string(lo) + ", " + std::to_string(hi) + "] scale " + std::to_string(scale));
    expect_125_ticks(ticks(p, "x"), lo, hi);
    expect_125_ticks(ticks(p, "y"), lo, hi);
  }
}

TEST(SvgPlot, CompactTickLabels) {
  const auto labels = [](const std::vector<Tick>& t) {
    std::vector<std::string> out;
    for (const Tick& tick : t) out.push_back(tick.label);
    return out;
  };
  PlotPanel panel;
  panel.series.push_back(series("s", {0, 1200}, {0, 0.001}));
  auto doc = parse(render_svg(one_panel(panel)));
  EXPECT_EQ(labels(ticks(panels(*doc).at(0), "x")),
            (std::vector<std::string>{"0", "200", "400", "600", "800", "1000", "1200"}));
  EXPECT_EQ(labels(ticks(panels(*doc).at(0), "y")),
            (std::vector<std::string>{"0", "0.0002", "0.0004", "0.0006", "0.0008", "0.001"}));
  panel.series[0].y = {0, 2.5e-5};
  doc = parse(render_svg(one_panel(panel)));
  EXPECT_EQ(labels(ticks(panels(*doc).at(0), "y")),
            (std::vector<std::string>{"0", "5e-06", "1e-05", "1.5e-05", "2e-05", "2.5e-05"}));
  panel.series[0].y = {-3e6, 1e6};
  doc = parse(render_svg(one_panel(panel)));
  EXPECT_EQ(labels(ticks(panels(*doc).at(0), "y")),
            (std::vector<std::string>{"-3e+06", "-2e+06", "-1e+06", "0", "1e+06"}));
}

TEST(SvgPlot, ConstantDataGetsABandAroundIt) {
  for (const double c : {5.0, 0.0, -2e-7}) {
    PlotPanel panel;
    panel.series.push_back(series("c", {0, 1, 2, 3}, {c, c, c, c}));
    const auto doc = parse(render_svg(one_panel(panel)));
    const XMLElement* p = panels(*doc).at(0);
    const Box b = plot_box(p);
    const auto yt = ticks(p, "y");
    SCOPED_TRACE("constant " + std::to_string(c));
    ASSERT_GE(yt.size(), 3u);
    EXPECT_LT(yt.front().value, c);
    EXPECT_GT(yt.back().value, c);
    const auto points = polyline_points(find_one(p, "polyline"));
    ASSERT_EQ(points.size(), 4u);
    for (const Point& q : points) {
      EXPECT_DOUBLE_EQ(q.y, points[0].y);
      EXPECT_NEAR(q.y, y_pixel(c, yt.front().value, yt.back().value, b), kPixelTolerance);
      // Well inside the plot area, not on its edge.
      EXPECT_GT(q.y, b.y + 0.2 * b.h);
      EXPECT_LT(q.y, b.y + 0.8 * b.h);
    }
  }
}

TEST(SvgPlot, PanelsWithoutFiniteDataShowAnEmptyAxis) {
  Figure figure;
  figure.panels.push_back(PlotPanel{});  // no series at all
  PlotPanel nan_panel;
  nan_panel.series.push_back(series("missing", {0, 1, 2}, {kNaN, kNaN, kInf}));
  figure.panels.push_back(nan_panel);
  PlotPanel empty_series;
  empty_series.series.push_back(series("empty", {}, {}));
  empty_series.log_y = true;
  figure.panels.push_back(empty_series);
  PlotPanel non_positive_log;
  non_positive_log.series.push_back(series("zero", {0, 1}, {0, -1}));
  non_positive_log.log_y = true;
  figure.panels.push_back(non_positive_log);
  const std::string svg = render_svg(figure);
  const auto doc = parse(svg);
  const auto p = panels(*doc);
  ASSERT_EQ(p.size(), 4u);
  for (const XMLElement* panel : p) {
    EXPECT_EQ(find_one(panel, "text", "no-data")->GetText(), std::string("no data"));
    EXPECT_TRUE(find_all(panel, "polyline").empty());
    EXPECT_TRUE(find_all(panel, "circle").empty());
    EXPECT_GE(ticks(panel, "x").size(), 2u);
    EXPECT_GE(ticks(panel, "y").size(), 2u);
  }
  EXPECT_EQ(find_all(p[1], "g", "legend-entry").size(), 1u);  // the series is still named
  EXPECT_TRUE(find_all(p[0], "g", "legend").empty());
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  // A panel with data has no note.
  PlotPanel data;
  data.series.push_back(series("d", {0, 1}, {0, 1}));
  EXPECT_TRUE(find_all(panels(*parse(render_svg(one_panel(data)))).at(0), "text", "no-data").empty());
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

TEST(SvgPlot, NonFinitePointsBreakTheLineAndAreNeverWritten) {
  std::vector<double> x = linspace(0, 11, 12), y = linspace(1, 2, 12);
  y[1] = kNaN;    // leaves point 0 alone: drawn as a dot
  y[4] = kInf;    // runs 2-3 and 5-7
  x[8] = -kInf;   // and 9-11
  PlotPanel panel;
  panel.series.push_back(series("gappy", x, y));
  panel.series.push_back(series("huge", {0, 1, 2, 3}, {1, 1e308, 2, 3}));  // treated like non-finite
  panel.reference_lines.push_back({kNaN, "undrawable line", "", true});
  const std::string svg = render_svg(one_panel(panel));
  const std::string text = lower(svg);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
  EXPECT_EQ(text.find("undrawable line"), std::string::npos);
  const auto doc = parse(svg);
  const XMLElement* p = panels(*doc).at(0);
  const auto groups = find_all(p, "g", "series");
  ASSERT_EQ(groups.size(), 2u);
  const auto lines = find_all(groups[0], "polyline");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(polyline_points(lines[0]).size(), 2u);
  EXPECT_EQ(polyline_points(lines[1]).size(), 3u);
  EXPECT_EQ(polyline_points(lines[2]).size(), 3u);
  const auto dots = find_all(groups[0], "circle");
  ASSERT_EQ(dots.size(), 1u);
  const Box b = plot_box(p);
  const auto xt = ticks(p, "x"), yt = ticks(p, "y");
  EXPECT_NEAR(number(dots[0], "cx"), x_pixel(0, xt.front().value, xt.back().value, b), kPixelTolerance);
  EXPECT_NEAR(number(dots[0], "cy"), y_pixel(1, yt.front().value, yt.back().value, b), kPixelTolerance);
  // 1e308 neither enters the range nor is drawn: the y axis stays small.
  EXPECT_LE(yt.back().value, 5.0);
  EXPECT_EQ(find_all(groups[1], "polyline").size(), 1u);
  EXPECT_EQ(find_all(groups[1], "circle").size(), 1u);
  for (const XMLElement* line : lines)
    for (const Point& q : polyline_points(line)) EXPECT_TRUE(std::isfinite(q.x) && std::isfinite(q.y));
}

TEST(SvgPlot, DownsamplingKeepsTheExtremesUnderTheLimit) {
  const int n = 100000;
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = 0.001 * i;
    y[i] = std::sin(0.01 * i) + 0.1 * std::sin(1.3 * i);
  }
  const int peak = 54321, trough = 77777;
  y[peak] = 50.0;  // single-sample spikes that plain decimation would drop
  y[trough] = -40.0;
  PlotPanel panel;
  panel.series.push_back(series("s", x, y));
  Figure figure = one_panel(panel);
  figure.max_points_per_series = 2000;
  const auto doc = parse(render_svg(figure));
  const XMLElement* p = panels(*doc).at(0);
  const Box b = plot_box(p);
  const auto xt = ticks(p, "x"), yt = ticks(p, "y");
  const auto points = polyline_points(find_one(p, "polyline"));
  EXPECT_LE(points.size(), 2000u);
  EXPECT_GE(points.size(), 1000u);
  const auto top = std::min_element(points.begin(), points.end(), [](Point a, Point c) { return a.y < c.y; });
  const auto bottom = std::max_element(points.begin(), points.end(), [](Point a, Point c) { return a.y < c.y; });
  EXPECT_NEAR(top->y, y_pixel(50.0, yt.front().value, yt.back().value, b), kPixelTolerance);
  EXPECT_NEAR(top->x, x_pixel(x[peak], xt.front().value, xt.back().value, b), kPixelTolerance);
  EXPECT_NEAR(bottom->y, y_pixel(-40.0, yt.front().value, yt.back().value, b), kPixelTolerance);
  EXPECT_NEAR(bottom->x, x_pixel(x[trough], xt.front().value, xt.back().value, b), kPixelTolerance);
  // The ends survive, and the points stay in time order.
  EXPECT_NEAR(points.front().x, x_pixel(x.front(), xt.front().value, xt.back().value, b), kPixelTolerance);
  EXPECT_NEAR(points.back().x, x_pixel(x.back(), xt.front().value, xt.back().value, b), kPixelTolerance);
  for (std::size_t i = 1; i < points.size(); ++i) EXPECT_LE(points[i - 1].x, points[i].x);

  // A gap survives thinning, and both sides together stay under the limit.
  for (int i = 30000; i < 30010; ++i) figure.panels[0].series[0].y[i] = kNaN;
  const auto gapped_doc = parse(render_svg(figure));
  const auto gapped = find_all(panels(*gapped_doc).at(0), "polyline");
  ASSERT_EQ(gapped.size(), 2u);
  EXPECT_LE(polyline_points(gapped[0]).size() + polyline_points(gapped[1]).size(), 2000u);

  // No limit: every point.
  figure.max_points_per_series = 0;
  figure.panels[0].series[0].y = y;
  EXPECT_EQ(polyline_points(find_one(panels(*parse(render_svg(figure))).at(0), "polyline")).size(), std::size_t(n));
}

TEST(SvgPlot, LogAxisTicksArePowersOfTen) {
  std::vector<double> x = linspace(0, 10, 48), y;
  for (std::size_t i = 0; i < x.size(); ++i) y.push_back(std::pow(10.0, -3 + 4.7 * static_cast<double>(i) / 47));
  y[10] = 0.0;  // not drawable on a log axis: breaks the line
  y[30] = -1.0;
  PlotPanel panel;
  panel.log_y = true;
  panel.series.push_back(series("error", x, y));
  const auto doc = parse(render_svg(one_panel(panel)));
  const XMLElement* p = panels(*doc).at(0);
  const Box b = plot_box(p);
  const auto yt = ticks(p, "y");
  ASSERT_GE(yt.size(), 3u);
  for (std::size_t i = 0; i < yt.size(); ++i) {
    const double e = std::log10(yt[i].value);
    EXPECT_NEAR(e, std::round(e), 1e-9) << yt[i].label;
    if (i > 0) {
      EXPECT_NEAR(e - std::log10(yt[i - 1].value), std::log10(yt[1].value / yt[0].value), 1e-9);
    }
  }
  EXPECT_LE(yt.front().value, 1e-3 * (1 + 1e-9));
  EXPECT_GE(yt.back().value, std::pow(10.0, 1.7));
  EXPECT_EQ(yt.front().label, "0.001");
  EXPECT_EQ(yt.back().label, "100");
  const auto lines = find_all(p, "polyline");
  ASSERT_EQ(lines.size(), 3u);
  // Points map linearly in log10.
  const double e0 = std::log10(yt.front().value), e1 = std::log10(yt.back().value);
  const auto first = polyline_points(lines[0]);
  ASSERT_EQ(first.size(), 10u);
  for (std::size_t i = 0; i < first.size(); ++i)
    EXPECT_NEAR(first[i].y, y_pixel(std::log10(y[i]), e0, e1, b), kPixelTolerance) << i;
  EXPECT_EQ(find_all(find_one(p, "g", "axis y"), "line").size(), yt.size() + 8 * (yt.size() - 1));  // minor ticks 2..9

  // Fifteen decades: labels every few decades, still powers of ten.
  panel.series[0].y = {1e-12, 1e3};
  panel.series[0].x = {0, 1};
  const auto wide = ticks(panels(*parse(render_svg(one_panel(panel)))).at(0), "y");
  ASSERT_GE(wide.size(), 3u);
  EXPECT_LE(wide.size(), 7u);
  for (const Tick& t : wide) EXPECT_NEAR(std::log10(t.value), std::round(std::log10(t.value)), 1e-9) << t.label;
  EXPECT_LE(wide.front().value, 1e-12);
  EXPECT_GE(wide.back().value, 1e3);
}

TEST(SvgPlot, ReferenceLinesAreDrawnAndLabelled) {
  PlotPanel panel;
  panel.series.push_back(series("thrust", {0, 1, 2}, {0.2, 0.9, 0.5}));
  panel.reference_lines.push_back({2.0, "max thrust", "", true});
  panel.reference_lines.push_back({-50.0, "far away", "red", false});  // outside the data: left out
  panel.reference_lines.push_back({0.5, "inside", "#123456", false});
  const auto doc = parse(render_svg(one_panel(panel)));
  const XMLElement* p = panels(*doc).at(0);
  const Box b = plot_box(p);
  const auto yt = ticks(p, "y");
  EXPECT_GE(yt.back().value, 2.0);  // the limit is in view
  const auto lines = find_all(find_one(p, "g", "reference-lines"), "line");
  ASSERT_EQ(lines.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const double value = i == 0 ? 2.0 : 0.5;
    EXPECT_NEAR(number(lines[i], "y1"), y_pixel(value, yt.front().value, yt.back().value, b), kPixelTolerance);
    EXPECT_EQ(attr(lines[i], "y1"), attr(lines[i], "y2"));
    EXPECT_NEAR(number(lines[i], "x1"), b.x, kPixelTolerance);
    EXPECT_NEAR(number(lines[i], "x2"), b.x + b.w, kPixelTolerance);
  }
  EXPECT_EQ(attr(lines[0], "stroke"), "#777777");
  EXPECT_EQ(attr(lines[1], "stroke"), "#123456");
  const auto labels = find_all(find_one(p, "g", "reference-labels"), "text");
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels[0]->GetText(), std::string("max thrust"));
  EXPECT_EQ(labels[1]->GetText(), std::string("inside"));
  EXPECT_EQ(attr(find_one(p, "g", "reference-lines"), "clip-path"), attr(find_one(p, "g", "data"), "clip-path"));
}

// Events (a grasp, a release) are vertical lines at their x on every panel, labelled, and do not
// widen the axis; one outside the axis is left out.
TEST(SvgPlot, XMarkersAreVerticalLinesAtTheirXOnEveryPanel) {
  Figure figure;
  for (int i = 0; i < 2; ++i) {
    PlotPanel panel;
    panel.series.push_back(series("y", {0, 1, 2, 3, 4}, {0, 1, 0, 1, static_cast<double>(i)}));
    figure.panels.push_back(panel);
  }
  figure.x_markers = {{1.25, "grasp 0.5 kg", ""}, {3.5, "release", "#123456"}, {9.0, "later", ""}, {kNaN, "nan", ""}};
  const auto doc = parse(render_svg(figure));
  ASSERT_EQ(panels(*doc).size(), 2u);
  for (const XMLElement* p : panels(*doc)) {
    const Box b = plot_box(p);
    const auto xt = ticks(p, "x");
    EXPECT_EQ(xt.back().value, 4.0);  // the marker at 9 widens nothing
    const auto lines = find_all(find_one(p, "g", "x-markers"), "line");
    ASSERT_EQ(lines.size(), 2u);
    for (int i = 0; i < 2; ++i) {
      const double x = i == 0 ? 1.25 : 3.5;
      EXPECT_NEAR(number(lines[i], "x1"), b.x + (x - xt.front().value) / (xt.back().value - xt.front().value) * b.w,
                  kPixelTolerance);
      EXPECT_EQ(attr(lines[i], "x1"), attr(lines[i], "x2"));
      EXPECT_NEAR(number(lines[i], "y1"), b.y, kPixelTolerance);
      EXPECT_NEAR(number(lines[i], "y2"), b.y + b.h, kPixelTolerance);
    }
    EXPECT_EQ(attr(lines[0], "stroke"), "#444444");
    EXPECT_EQ(attr(lines[1], "stroke"), "#123456");
    const auto labels = find_all(find_one(p, "g", "x-marker-labels"), "text");
    ASSERT_EQ(labels.size(), 2u);
    EXPECT_EQ(labels[0]->GetText(), std::string("grasp 0.5 kg"));
    EXPECT_EQ(labels[1]->GetText(), std::string("release"));
    // Each label beside its line, inside the plot area.
    for (int i = 0; i < 2; ++i) {
      EXPECT_LT(std::abs(number(labels[i], "x") - number(lines[i], "x1")), 80.0);
      EXPECT_GE(number(labels[i], "x"), b.x);
      EXPECT_LE(number(labels[i], "x"), b.x + b.w);
    }
  }
  // Without markers, no marker group.
  figure.x_markers.clear();
  EXPECT_TRUE(find_all(parse(render_svg(figure))->RootElement(), "g", "x-markers").empty());
}

TEST(SvgPlot, TextAndAttributesAreEscaped) {
  const std::string nasty = "a<b & \"c\" 'd'";
  Figure figure;
  figure.title = nasty;
  PlotPanel panel;
  panel.title = nasty;
  panel.x_label = nasty;
  panel.y_label = nasty;
  panel.series.push_back(series(nasty, {0, 1}, {0, 1}));
  panel.series[0].color = "red\" onload=\"alert(1)";
  panel.series.push_back(series("bad \x01 bytes \xFF\xC0", {0, 1}, {1, 0}));  // control char, invalid UTF-8
  panel.reference_lines.push_back({0.5, nasty, "", true});
  figure.panels.push_back(panel);
  const std::string svg = render_svg(figure);
  EXPECT_EQ(svg.find("a<b"), std::string::npos);
  EXPECT_EQ(svg.find("onload=\""), std::string::npos);
  EXPECT_NE(svg.find("a&lt;b &amp; &quot;c&quot; &apos;d&apos;"), std::string::npos);
  const auto doc = parse(svg);
  const XMLElement* root = doc->RootElement();
  EXPECT_EQ(find_one(root, "title")->GetText(), nasty);
  EXPECT_EQ(find_one(root, "text", "figure-title")->GetText(), nasty);
  const XMLElement* p = panels(*doc).at(0);
  EXPECT_EQ(find_one(p, "text", "panel-title")->GetText(), nasty);
  EXPECT_EQ(find_one(p, "text", "axis-label x")->GetText(), nasty);
  EXPECT_EQ(find_one(p, "text", "axis-label y")->GetText(), nasty);
  EXPECT_EQ(find_one(find_all(p, "g", "legend-entry").at(0), "text")->GetText(), nasty);
  EXPECT_EQ(find_one(find_one(p, "g", "reference-labels"), "text")->GetText(), nasty);
  EXPECT_EQ(attr(find_all(p, "g", "series").at(0), "stroke"), "red\" onload=\"alert(1)");  // one attribute value
  EXPECT_EQ(find_one(find_all(p, "g", "legend-entry").at(1), "text")->GetText(),
            std::string("bad \xEF\xBF\xBD bytes \xEF\xBF\xBD\xEF\xBF\xBD"));
}

TEST(SvgPlot, OutputIsDeterministic) {
  PlotPanel panel;
  panel.series.push_back(series("a", linspace(0, 1, 5000), linspace(3, -2, 5000)));
  panel.series.push_back(series("", {0, 0.5, kNaN, 1}, {1, 2, 3, 4}));
  Figure figure = one_panel(panel);
  figure.panels.push_back(panel);
  figure.panels.back().log_y = true;
  figure.max_points_per_series = 500;
  const std::string first = render_svg(figure);
  EXPECT_EQ(render_svg(figure), first);
  const Figure copy = figure;
  EXPECT_EQ(render_svg(copy), first);
  EXPECT_NE(first.find(">series 2</text>"), std::string::npos);  // the unnamed series
}

TEST(SvgPlot, InvalidFiguresAreRejected) {
  const auto message = [](const Figure& f) {
    try {
      render_svg(f);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  PlotPanel panel;
  panel.series.push_back(series("mismatch", {0, 1, 2}, {0, 1}));
  EXPECT_NE(message(one_panel(panel)).find("'mismatch'"), std::string::npos);
  Figure f;
  f.columns = 0;
  EXPECT_NE(message(f).find("columns"), std::string::npos);
  f.columns = 1;
  f.panel_width = kNaN;
  EXPECT_NE(message(f).find("panel size"), std::string::npos);
  f.panel_width = 100;
  EXPECT_NE(message(f).find("panel size"), std::string::npos);
}

TEST(SvgPlot, WriteSvgReplacesTheFileAtomically) {
  const std::string path = temp_path("plot.svg");
  std::ofstream(path) << std::string(100000, 'x');  // an older, longer file
  PlotPanel panel;
  panel.series.push_back(series("s", {0, 1}, {0, 1}));
  const Figure figure = one_panel(panel);
  write_svg(path, figure);
  EXPECT_EQ(read_text(path), render_svg(figure));
  EXPECT_EQ(amflat::testing::temporary_files_of(path), "");

  // An invalid figure fails before touching the file.
  Figure invalid = figure;
  invalid.columns = 0;
  EXPECT_THROW(write_svg(path, invalid), std::invalid_argument);
  EXPECT_EQ(read_text(path), render_svg(figure));
  EXPECT_EQ(amflat::testing::temporary_files_of(path), "");
  std::remove(path.c_str());
}

TEST(SvgPlot, WriteSvgFailuresNameThePathAndLeaveNoTemporaryFile) {
  const auto message = [](const std::string& path, const Figure& f) {
    try {
      write_svg(path, f);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const Figure figure = one_panel(PlotPanel{});
  const std::string missing_dir = temp_path("no_such_dir") + "/plot.svg";
  const std::string error = message(missing_dir, figure);
  EXPECT_NE(error.find(missing_dir), std::string::npos) << error;
  EXPECT_FALSE(exists(missing_dir));

  // The target is a directory: refused before any temporary file, the directory untouched.
  const std::string dir = temp_path("a_directory.svg");
  ::mkdir(dir.c_str(), 0755);
  const std::string rename_error = message(dir, figure);
  EXPECT_NE(rename_error.find(dir + ": is a directory"), std::string::npos) << rename_error;
  EXPECT_EQ(amflat::testing::temporary_files_of(dir), "");
  struct stat info {};
  EXPECT_EQ(::stat(dir.c_str(), &info), 0);
  EXPECT_TRUE(S_ISDIR(info.st_mode));
  ::rmdir(dir.c_str());
}

}  // namespace
}  // namespace amflat
