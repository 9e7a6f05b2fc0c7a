#include "amflat/report/scene_view.hpp"

#include "amflat/collision/triangle_mesh.hpp"

#include "amflat/io/text_file.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rotation.hpp"
#include "map_footprint.hpp"
#include "svg_format.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace amflat {
namespace {

using svg::attr;
using svg::line;
using svg::px;
using svg::text;


constexpr int kRimPoints = 64;  // per round rim or end circle; a multiple of 4 (the axis ends are samples)
constexpr double kPi = 3.14159265358979323846;

// Layout, px.
constexpr double kMinWidth = 400.0;
constexpr double kTitleHeight = 34.0;
constexpr double kMarginLeft = 58.0, kMarginRight = 18.0, kMarginTop = 28.0, kMarginBottom = 46.0;
constexpr double kMaxAspect = 1.2;     // plot height at most this times the plot width
constexpr double kMinGridPx = 40.0;    // grid lines at least this far apart
constexpr double kTickLength = 4.0;

void check_view(int view) {
  if (view != kTopView && view != kSideView)
    throw std::invalid_argument("scene view: view must be kTopView (0) or kSideView (1), got " + std::to_string(view));
}

// View coordinates of a point in W.
Eigen::Vector2d project(const Eigen::Vector3d& w, int view) {
  return view == kTopView ? Eigen::Vector2d(w.x(), w.y()) : Eigen::Vector2d(w.x(), w.z());
}

// Unit vector from the scene towards the viewer.
Eigen::Vector3d towards_viewer(int view) {
  return view == kTopView ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(0.0, -1.0, 0.0);
}

double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain: counter-clockwise, without repeated or collinear points (up to a
// tolerance relative to the points' extent, so that rounding does not leave slivers).
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (points.size() < 3) return points;
  double extent = 0.0;
  for (const Eigen::Vector2d& p : points) extent = std::max(extent, (p - points.front()).lpNorm<Eigen::Infinity>());
  const double eps = 1e-12 * extent * extent;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= eps) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= eps) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);  // the last point is the first
  return hull;
}

// Any unit vector perpendicular to the unit vector a.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& a) {
  const Eigen::Vector3d helper = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return a.cross(helper).normalized();
}

// Hull of circles of `radius` about the 2-D centres, each sampled at kRimPoints points starting
// along `axis` (so the points along the axis, and across it, are exact).
Silhouette circles_hull(const std::vector<Eigen::Vector2d>& centres, double radius) {
  Eigen::Vector2d axis = centres.back() - centres.front();
  axis = axis.norm() > 1e-12 ? Eigen::Vector2d(axis.normalized()) : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d normal(-axis.y(), axis.x());
  std::vector<Eigen::Vector2d> points;
  for (const Eigen::Vector2d& c : centres)
    for (int k = 0; k < kRimPoints; ++k) {
      const double theta = 2.0 * kPi * k / kRimPoints;
      points.push_back(c + radius * (std::cos(theta) * axis + std::sin(theta) * normal));
    }
  Silhouette s;
  s.polygon = convex_hull(std::move(points));
  return s;
}

// ---- layout ---------------------------------------------------------------------------------

struct Bounds2 {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity());
  void add(const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void add(const Silhouette& s) {
    if (s.circle) {
      add(s.centre - Eigen::Vector2d::Constant(s.radius));
      add(s.centre + Eigen::Vector2d::Constant(s.radius));
    }
    for (const Eigen::Vector2d& p : s.polygon) add(p);
  }
  // The part of the silhouette's bounding box within [within_lo, within_hi], if any.
  void add_within(const Silhouette& s, const Eigen::Vector2d& within_lo, const Eigen::Vector2d& within_hi) {
    Bounds2 own;
    own.add(s);
    const Eigen::Vector2d l = own.lo.cwiseMax(within_lo), h = own.hi.cwiseMin(within_hi);
    if ((l.array() <= h.array()).all()) {
      add(l);
      add(h);
    }
  }
};

// One robot as drawn: its silhouettes in both views.
struct RobotDrawing {
  Silhouette base[2];
  std::vector<Silhouette> links[2];
  std::string label, color;
  double opacity = 1.0;
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
};

RobotDrawing draw_robot(const Scene& scene, const Model& model, const RobotConfiguration& x, const std::string& what) {
  if (x.q.size() != model.dof())
    throw std::invalid_argument("render_scene_svg: " + what + " has " + std::to_string(x.q.size()) +
                                " joint angles, the arm has " + std::to_string(model.dof()));
  if (!x.p_WB.allFinite() || !x.R_WB.allFinite() || !x.q.allFinite())
    throw std::invalid_argument("render_scene_svg: " + what + " is not finite");
  RobotDrawing d;
  d.p_WB = x.p_WB;
  const std::vector<LinkCapsule> capsules = link_capsules(model, x);
  for (int view = 0; view < 2; ++view) {
    d.base[view] = project_silhouette(scene.robot.base.collision, x.R_WB, x.p_WB, view);
    for (const LinkCapsule& c : capsules) d.links[view].push_back(project_capsule(c, view));
  }
  return d;
}

std::vector<RobotDrawing> robot_drawings(const Scene& scene, const SceneViewOptions& o) {
  if (!o.robot_labels.empty() && o.robot_labels.size() != o.robots.size())
    throw std::invalid_argument("render_scene_svg: " + std::to_string(o.robot_labels.size()) + " robot labels for " +
                                std::to_string(o.robots.size()) + " robots");
  if (!o.robot_colors.empty() && o.robot_colors.size() != o.robots.size())
    throw std::invalid_argument("render_scene_svg: " + std::to_string(o.robot_colors.size()) + " robot colours for " +
                                std::to_string(o.robots.size()) + " robots");
  if (!(o.robot_opacity >= 0.0 && o.robot_opacity <= 1.0))
    throw std::invalid_argument("render_scene_svg: robot_opacity must be in [0, 1]");
  const Model model = make_model(scene);
  std::vector<RobotDrawing> drawings;
  for (std::size_t i = 0; i < o.robots.size(); ++i) {
    RobotDrawing d = draw_robot(scene, model, o.robots[i], "robot " + std::to_string(i));
    d.label = o.robot_labels.empty() ? "" : o.robot_labels[i];
    d.color = o.robot_colors.empty() ? svg::palette_color(i) : o.robot_colors[i];
    d.opacity = o.robot_opacity;
    drawings.push_back(std::move(d));
  }
  if (o.draw_task_points) {
    std::vector<std::pair<const TaskPoint*, std::string>> points = {{&scene.task.start, "start"}};
    for (std::size_t v = 0; v < scene.task.via.size(); ++v) points.push_back({&scene.task.via[v], "via " + std::to_string(v)});
    points.push_back({&scene.task.goal, "goal"});
    for (std::size_t i = 0; i < points.size(); ++i) {
      const TaskPoint& t = *points[i].first;
      RobotDrawing d = draw_robot(scene, model, hover_configuration(t.xyz_W, t.yaw, t.q), "task point " + points[i].second);
      d.label = points[i].second;
      d.color = svg::palette_color(i);
      drawings.push_back(std::move(d));
    }
  }
  return drawings;
}

// The smallest 1, 2 or 5 x 10^n m that is at least kMinGridPx at `scale` px/m.
double grid_step(double scale) {
  const double least = kMinGridPx / scale;
  const double base = std::pow(10.0, std::floor(std::log10(least)));
  for (const double m : {1.0, 2.0, 5.0, 10.0})
    if (m * base >= least * (1 - 1e-9)) return m * base;
  return 10.0 * base;
}

SceneViewLayout make_layout(const Scene& scene, const SceneViewOptions& o, const std::vector<RobotDrawing>& robots) {
  if (!(o.width >= kMinWidth && o.width <= 1e5))
    throw std::invalid_argument("render_scene_svg: width must be in [400, 100000] px, got " + px(o.width));
  const double reach = robot_reach(scene, make_model(scene));
  const Eigen::Vector3d reach_lo = scene.world.bounds_min.array() - reach;
  const Eigen::Vector3d reach_hi = scene.world.bounds_max.array() + reach;
  Bounds2 b[2];
  for (int view = 0; view < 2; ++view) {
    b[view].add(project(scene.world.bounds_min, view));
    b[view].add(project(scene.world.bounds_max, view));
    for (const Obstacle& ob : scene.world.obstacles)
      b[view].add_within(project_silhouette(ob.shape, ob.placement, view), project(reach_lo, view), project(reach_hi, view));
    for (const RobotDrawing& r : robots) {
      b[view].add(r.base[view]);
      for (const Silhouette& s : r.links[view]) b[view].add(s);
    }
    for (const std::vector<Eigen::Vector3d>* path : {&o.base_path, &o.tool_path})
      for (const Eigen::Vector3d& p : *path) {
        if (!p.allFinite())
          throw std::invalid_argument(std::string("render_scene_svg: a ") + (path == &o.base_path ? "base" : "tool") +
                                      " path point is not finite");
        b[view].add(project(p, view));
      }
  }
  // u (x) is shared by both views.
  Eigen::Vector2d lo[2], hi[2];
  for (int view = 0; view < 2; ++view) {
    lo[view] = b[view].lo;
    hi[view] = b[view].hi;
    lo[view].x() = std::min(b[0].lo.x(), b[1].lo.x());
    hi[view].x() = std::max(b[0].hi.x(), b[1].hi.x());
  }
  double largest = 0.0;
  for (int view = 0; view < 2; ++view) largest = std::max(largest, (hi[view] - lo[view]).maxCoeff());
  const double pad = std::max(0.03 * largest, 1e-3);
  for (int view = 0; view < 2; ++view) {
    lo[view].array() -= pad;
    hi[view].array() += pad;
  }
  const double cell_width = o.width / 2;
  const double plot_width = cell_width - kMarginLeft - kMarginRight;
  const double u_range = hi[0].x() - lo[0].x();
  const double v_range = std::max(hi[0].y() - lo[0].y(), hi[1].y() - lo[1].y());
  const double scale = std::min(plot_width / u_range, kMaxAspect * plot_width / v_range);
  // A tall scene leaves room across: centre the x range in the plot width.
  const double widen = 0.5 * (plot_width / scale - u_range);
  SceneViewLayout layout;
  layout.grid_step = grid_step(scale);
  double plot_height = 0.0;
  for (int view = 0; view < 2; ++view) plot_height = std::max(plot_height, scale * (hi[view].y() - lo[view].y()));
  for (int view = 0; view < 2; ++view) {
    SceneViewTransform& t = layout.views[view];
    t.scale = scale;
    t.min = Eigen::Vector2d(lo[view].x() - widen, lo[view].y());
    t.max = Eigen::Vector2d(hi[view].x() + widen, hi[view].y());
    t.origin_px = Eigen::Vector2d(view * cell_width + kMarginLeft,
                                  kTitleHeight + kMarginTop + scale * (t.max.y() - t.min.y()));
  }
  layout.width = o.width;
  layout.height = kTitleHeight + kMarginTop + plot_height + kMarginBottom;
  return layout;
}

// ---- SVG ------------------------------------------------------------------------------------

std::string points_attr(const std::vector<Eigen::Vector2d>& uv, const SceneViewTransform& t) {
  std::string out = " points=\"";
  for (std::size_t i = 0; i < uv.size(); ++i) {
    const Eigen::Vector2d p = t.to_px(uv[i]);
    out += (i == 0 ? "" : " ") + px(p.x()) + "," + px(p.y());
  }
  return out + "\"";
}

void append_silhouette(std::string& out, const Silhouette& s, const SceneViewTransform& t, const std::string& cls,
                       const std::string& extra = "") {
  if (s.circle) {
    const Eigen::Vector2d c = t.to_px(s.centre);
    out += "<circle" + attr("class", cls) + " cx=\"" + px(c.x()) + "\" cy=\"" + px(c.y()) + "\" r=\"" +
           px(t.scale * s.radius) + "\"" + extra + "/>\n";
  } else {
    out += "<polygon" + attr("class", cls) + points_attr(s.polygon, t) + extra + "/>\n";
  }
}

// The maps' occupied voxels, projected: the footprint, as merged rectangles, of those in the slab
// the base origin flies in (its bounds along the view's depth axis).
void append_map_voxels(std::string& out, const Scene& scene, int view, const SceneViewTransform& t, const std::string& clip) {
  if (scene.world.maps.empty()) return;
  const int depth = view == kTopView ? 2 : 1;
  const double depth_min = scene.world.bounds_min[depth], depth_max = scene.world.bounds_max[depth];
  out += "<g class=\"map-voxels\" clip-path=\"url(#" + clip + ")\" fill=\"#5a6e8c\" fill-opacity=\"0.55\" stroke=\"none\">\n";
  for (const auto& map : scene.world.maps)
    for (const Eigen::Vector4d& r : detail::map_footprint(*map, view, depth_min, depth_max)) {
      const Eigen::Vector2d a = t.to_px({r[0], r[3]}), b = t.to_px({r[2], r[1]});
      out += "<rect x=\"" + px(a.x()) + "\" y=\"" + px(a.y()) + "\" width=\"" + px(b.x() - a.x()) + "\" height=\"" +
             px(b.y() - a.y()) + "\"/>\n";
    }
  out += "</g>\n";
}

std::string tick_label(double value, double step) {
  if (std::abs(value) < 1e-9 * step) return "0";
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
  return svg::strip_trailing_zeros(svg::to_chars_string(value, std::chars_format::fixed, decimals));
}

// Multiples of `step` in [lo, hi].
std::vector<double> grid_values(double lo, double hi, double step) {
  std::vector<double> values;
  const auto k0 = static_cast<long long>(std::ceil(lo / step - 1e-9));
  const auto k1 = static_cast<long long>(std::floor(hi / step + 1e-9));
  for (long long k = k0; k <= k1; ++k) values.push_back(static_cast<double>(k) * step);
  return values;
}

void append_view(std::string& out, const Scene& scene, const SceneViewOptions& o, const SceneViewLayout& layout,
                 const std::vector<RobotDrawing>& robots, int view) {
  const SceneViewTransform& t = layout.views[view];
  const Eigen::Vector2d top_left = t.to_px(Eigen::Vector2d(t.min.x(), t.max.y()));
  const Eigen::Vector2d bottom_right = t.to_px(Eigen::Vector2d(t.max.x(), t.min.y()));
  const double left = top_left.x(), top = top_left.y(), right = bottom_right.x(), bottom = bottom_right.y();
  const std::vector<double> us = grid_values(t.min.x(), t.max.x(), layout.grid_step);
  const std::vector<double> vs = grid_values(t.min.y(), t.max.y(), layout.grid_step);

  out += std::string("<g class=\"view ") + (view == kTopView ? "top" : "side") + "\">\n";
  text(out, left, top - 10, view == kTopView ? "top (x-y, looking down -z)" : "side (x-z, looking along +y)",
       " class=\"view-title\" font-size=\"13\" font-weight=\"bold\" fill=\"#111111\"");
  out += "<g class=\"grid\" stroke=\"#e6e6e6\" stroke-width=\"1\">\n";
  for (const double u : us) line(out, t.to_px({u, 0}).x(), top, t.to_px({u, 0}).x(), bottom, "");
  for (const double v : vs) line(out, left, t.to_px({0, v}).y(), right, t.to_px({0, v}).y(), "");
  out += "</g>\n";

  // World bounds (of the base origin).
  const Eigen::Vector2d b0 = t.to_px(project(scene.world.bounds_min, view));
  const Eigen::Vector2d b1 = t.to_px(project(scene.world.bounds_max, view));
  out += "<rect class=\"bounds\" x=\"" + px(std::min(b0.x(), b1.x())) + "\" y=\"" + px(std::min(b0.y(), b1.y())) +
         "\" width=\"" + px(std::abs(b1.x() - b0.x())) + "\" height=\"" + px(std::abs(b1.y() - b0.y())) +
         "\" fill=\"none\" stroke=\"#555555\" stroke-width=\"1\" stroke-dasharray=\"6 4\"/>\n";

  // Obstacles, far to near.
  const std::vector<Obstacle>& obstacles = scene.world.obstacles;
  std::vector<double> depth(obstacles.size());
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    depth[i] = view_depth(obstacles[i].shape, rotation_from_rpy(obstacles[i].placement.rpy), obstacles[i].placement.xyz, view);
  std::vector<std::size_t> order(obstacles.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return depth[a] < depth[b]; });
  // Clipped to the plot area: a floor or wall beyond the robot's reach is cut at the frame.
  const std::string clip = svg::clip_id(left, top, right - left, bottom - top);
  out += "<defs><clipPath" + attr("id", clip) + "><rect x=\"" + px(left) + "\" y=\"" + px(top) + "\" width=\"" +
         px(right - left) + "\" height=\"" + px(bottom - top) + "\"/></clipPath></defs>\n";
  out += "<g class=\"obstacles\" clip-path=\"url(#" + clip +
         ")\" fill=\"#808080\" fill-opacity=\"0.45\" stroke=\"#404040\" stroke-width=\"1\" stroke-linejoin=\"round\">\n";
  for (const std::size_t i : order)
    append_silhouette(out, project_silhouette(obstacles[i].shape, obstacles[i].placement, view), t, "obstacle");
  out += "</g>\n";
  append_map_voxels(out, scene, view, t, clip);

  if (!o.base_path.empty()) {
    std::vector<Eigen::Vector2d> path;
    for (const Eigen::Vector3d& p : o.base_path) path.push_back(project(p, view));
    out += "<polyline class=\"base-path\"" + points_attr(path, t) +
           " fill=\"none\" stroke=\"#333333\" stroke-width=\"1.5\" stroke-linejoin=\"round\" stroke-dasharray=\"5 3\"/>\n";
  }
  if (!o.tool_path.empty()) {
    std::vector<Eigen::Vector2d> path;
    for (const Eigen::Vector3d& p : o.tool_path) path.push_back(project(p, view));
    out += "<polyline class=\"tool-path\"" + points_attr(path, t) +
           " fill=\"none\" stroke=\"#D55E00\" stroke-width=\"1.5\" stroke-linejoin=\"round\"/>\n";
  }

  out += "<g class=\"robots\" stroke-linejoin=\"round\">\n";
  for (const RobotDrawing& r : robots) {
    out += "<g class=\"robot\"" + attr("stroke", r.color) + attr("fill", r.color) +
           (r.opacity < 1.0 ? attr("opacity", px(r.opacity)) : "") +
           " stroke-width=\"1\">\n";
    append_silhouette(out, r.base[view], t, "base", " fill-opacity=\"0.3\"");
    for (const Silhouette& s : r.links[view]) append_silhouette(out, s, t, "link");
    out += "</g>\n";
  }
  out += "</g>\n<g class=\"robot-labels\" font-size=\"11\">\n";
  for (const RobotDrawing& r : robots) {
    if (r.label.empty()) continue;
    Bounds2 extent;
    extent.add(r.base[view]);
    for (const Silhouette& s : r.links[view]) extent.add(s);
    const Eigen::Vector2d anchor = t.to_px(Eigen::Vector2d(extent.hi.x(), project(r.p_WB, view).y()));
    text(out, anchor.x() + 4, anchor.y(), r.label, attr("fill", r.color) + " dy=\"0.32em\"");
  }
  out += "</g>\n";

  // Frame, ticks, labels.
  out += "<rect class=\"frame\" x=\"" + px(left) + "\" y=\"" + px(top) + "\" width=\"" + px(right - left) +
         "\" height=\"" + px(bottom - top) + "\" fill=\"none\" stroke=\"#333333\"/>\n";
  out += "<g class=\"ticks\" stroke=\"#333333\">\n";
  for (const double u : us) line(out, t.to_px({u, 0}).x(), bottom, t.to_px({u, 0}).x(), bottom + kTickLength, "");
  for (const double v : vs) line(out, left - kTickLength, t.to_px({0, v}).y(), left, t.to_px({0, v}).y(), "");
  out += "</g>\n<g class=\"tick-labels\" font-size=\"11\" fill=\"#333333\">\n";
  for (const double u : us)
    text(out, t.to_px({u, 0}).x(), bottom + kTickLength + 12, tick_label(u, layout.grid_step), " text-anchor=\"middle\"");
  for (const double v : vs)
    text(out, left - kTickLength - 3, t.to_px({0, v}).y(), tick_label(v, layout.grid_step),
         " text-anchor=\"end\" dy=\"0.32em\"");
  out += "</g>\n";
  text(out, (left + right) / 2, bottom + 36, "x [m]",
       " class=\"axis-label x\" font-size=\"12\" fill=\"#222222\" text-anchor=\"middle\"");
  const double lx = left - kMarginLeft + 13, ly = (top + bottom) / 2;
  text(out, lx, ly, view == kTopView ? "y [m]" : "z [m]",
       " class=\"axis-label y\" font-size=\"12\" fill=\"#222222\" text-anchor=\"middle\" transform=\"rotate(-90 " + px(lx) +
           " " + px(ly) + ")\"");
  out += "</g>\n";
}

}  // namespace

Silhouette project_silhouette(const Shape& shape, const Eigen::Matrix3d& R, const Eigen::Vector3d& p, int view) {
  check_view(view);
  Silhouette s;
  switch (shape.type) {
    case Shape::Type::Sphere:
      s.circle = true;
      s.centre = project(p, view);
      s.radius = shape.radius;
      return s;
    case Shape::Type::Box: {
      std::vector<Eigen::Vector2d> corners;
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d sign((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
        corners.push_back(project(p + R * (0.5 * shape.box_size.cwiseProduct(sign)), view));
      }
      s.polygon = convex_hull(std::move(corners));
      return s;
    }
    case Shape::Type::Cylinder: {
      // Each rim is an ellipse in the view: e1 (across the axis, in the view plane) gives its
      // major axis, e2 = a x e1 its minor axis (along the projected axis).
      const Eigen::Vector3d a = R.col(2).normalized();
      Eigen::Vector3d e1 = a.cross(towards_viewer(view));
      e1 = e1.norm() > 1e-9 ? Eigen::Vector3d(e1.normalized()) : perpendicular(a);
      const Eigen::Vector3d e2 = a.cross(e1);
      std::vector<Eigen::Vector2d> points;
      for (const double end : {-0.5, 0.5})
        for (int k = 0; k < kRimPoints; ++k) {
          const double theta = 2.0 * kPi * k / kRimPoints;
          const Eigen::Vector3d w = p + end * shape.length * a + shape.radius * (std::cos(theta) * e1 + std::sin(theta) * e2);
          points.push_back(project(w, view));
        }
      s.polygon = convex_hull(std::move(points));
      return s;
    }
    case Shape::Type::Capsule: {
      const Eigen::Vector3d a = R.col(2).normalized();
      return circles_hull({project(p - 0.5 * shape.length * a, view), project(p + 0.5 * shape.length * a, view)},
                          shape.radius);
    }
    case Shape::Type::Mesh: {  // the convex hull of the projected vertices (concave outlines are filled)
      std::vector<Eigen::Vector2d> points;
      for (const Eigen::Vector3d& v : load_triangle_mesh(shape.mesh_file, shape.mesh_scale).vertices)
        points.push_back(project(p + R * v, view));
      s.polygon = convex_hull(std::move(points));
      return s;
    }
  }
  throw std::invalid_argument("project_silhouette: unknown shape type");
}

Silhouette project_silhouette(const Shape& shape, const Placement& placement, int view) {
  return project_silhouette(shape, rotation_from_rpy(placement.rpy), placement.xyz, view);
}

Silhouette project_capsule(const LinkCapsule& capsule, int view) {
  check_view(view);
  return circles_hull({project(capsule.a_W, view), project(capsule.b_W, view)}, capsule.radius);
}

double view_depth(const Shape& shape, const Eigen::Matrix3d& R, const Eigen::Vector3d& p, int view) {
  check_view(view);
  const Eigen::Vector3d t = towards_viewer(view);
  const double centre = p.dot(t);
  const double along = std::min(1.0, std::abs(R.col(2).normalized().dot(t)));  // |cos| of the axis to the view
  switch (shape.type) {
    case Shape::Type::Sphere: return centre + shape.radius;
    case Shape::Type::Box: return centre + 0.5 * (R.transpose() * t).cwiseAbs().dot(shape.box_size);
    case Shape::Type::Cylinder:
      return centre + 0.5 * shape.length * along + shape.radius * std::sqrt(1.0 - along * along);
    case Shape::Type::Capsule: return centre + 0.5 * shape.length * along + shape.radius;
    case Shape::Type::Mesh: {
      double depth = -std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& v : load_triangle_mesh(shape.mesh_file, shape.mesh_scale).vertices)
        depth = std::max(depth, (p + R * v).dot(t));
      return depth;
    }
  }
  throw std::invalid_argument("view_depth: unknown shape type");
}

Eigen::Vector2d SceneViewTransform::to_px(const Eigen::Vector2d& uv) const {
  return {origin_px.x() + scale * (uv.x() - min.x()), origin_px.y() - scale * (uv.y() - min.y())};
}

Eigen::Vector2d SceneViewTransform::to_metres(const Eigen::Vector2d& xy_px) const {
  return {min.x() + (xy_px.x() - origin_px.x()) / scale, min.y() - (xy_px.y() - origin_px.y()) / scale};
}

SceneViewLayout scene_view_layout(const Scene& scene, const SceneViewOptions& options) {
  return make_layout(scene, options, robot_drawings(scene, options));
}

std::string render_scene_svg(const Scene& scene, const SceneViewOptions& options) {
  const std::vector<RobotDrawing> robots = robot_drawings(scene, options);
  const SceneViewLayout layout = make_layout(scene, options, robots);
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + px(layout.width) + "\" height=\"" +
         px(layout.height) + "\" viewBox=\"0 0 " + px(layout.width) + " " + px(layout.height) +
         "\" font-family=\"sans-serif\">\n";
  out += "<title>" + svg::xml_escape(scene.name) + "</title>\n";
  out += "<rect class=\"background\" width=\"" + px(layout.width) + "\" height=\"" + px(layout.height) +
         "\" fill=\"#ffffff\"/>\n";
  text(out, layout.width / 2, 22, scene.name,
       " class=\"figure-title\" font-size=\"15\" font-weight=\"bold\" fill=\"#111111\" text-anchor=\"middle\"");
  for (int view = 0; view < 2; ++view) append_view(out, scene, options, layout, robots, view);
  out += "</svg>\n";
  return out;
}

void write_scene_svg(const std::string& path, const Scene& scene, const SceneViewOptions& options) {
  write_text_file(path, render_scene_svg(scene, options));  // rendered first: an error never touches the file
}

}  // namespace amflat
