// Line plots as standalone SVG 1.1 documents (no scripts, fonts or external resources), for the
// tracking plots in the README and the HTML reports: one or more panels of time series with
// 1-2-5 ticks, grid, legend and horizontal reference lines such as actuator limits.
// The output is deterministic (same figure, same bytes) so that generated plots can be committed
// and diffed; it does not depend on the C locale.
#pragma once

#include <string>
#include <vector>

namespace amflat {

struct PlotSeries {
  std::string label;          // legend text; empty = "series N"
  std::vector<double> x, y;   // same length; non-finite points break the line (never written as NaN)
  std::string color;          // CSS color; empty = from a colour-blind-safe palette by index
  bool dashed = false;
};

struct ReferenceLine {        // e.g. an actuator limit drawn as a horizontal line
  double y = 0.0;
  std::string label;
  std::string color;          // empty = grey
  bool include_in_range = true;  // false: drawn only when it falls inside the data's y range
};

struct XMarker {              // an event at one x (e.g. a grasp at t = 2.1 s): a vertical line with a label
  double x = 0.0;
  std::string label;
  std::string color;          // empty = dark grey
};

struct PlotPanel {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  std::vector<ReferenceLine> reference_lines;
  bool log_y = false;         // log10 axis; non-positive values are skipped (they break the line)
};

struct Figure {
  std::string title;
  std::vector<PlotPanel> panels;
  int columns = 1;                 // panels laid out row-major in this many columns
  double panel_width = 520.0, panel_height = 220.0;  // px
  int max_points_per_series = 2000;  // downsample beyond this, keeping each bucket's min and max so peaks survive; <= 0: never
  // Drawn on every panel whose x axis holds them (the events of a time figure); they do not
  // widen the axes.
  std::vector<XMarker> x_markers;
};

// The figure as an SVG document. Axes are fitted to each panel's finite data (and to its
// reference lines with include_in_range), extended to whole ticks; a panel without finite data
// shows an empty axis with a "no data" note. Values of magnitude above 1e300 are treated like
// non-finite ones (the axis arithmetic would overflow). Each panel's legend goes to the corner of
// its plot area that hides the fewest line segments, avoiding reference-line and marker labels
// first. The x markers of a panel are the <line> elements of its group of class "x-markers",
// their labels the <text> elements of its group of class "x-marker-labels", in the figure's order.
// Throws std::invalid_argument for a series whose x and y differ in length, columns < 1, or a
// panel size outside [160, 100000] x [120, 100000] px.
std::string render_svg(const Figure& figure);

// Writes atomically (temporary file then rename); throws std::runtime_error naming the path on failure.
void write_svg(const std::string& path, const Figure& figure);

}  // namespace amflat
