// A scene drawn as a standalone SVG 1.1 document (no scripts, fonts or external resources), for
// the pictures in scenes/README.md and the HTML reports: two orthographic views side by side,
//   top  (x right, y up; looking down -z) and
//   side (x right, z up; looking along +y),
// at one scale (px per m, equal on both axes and in both views). Each view shows a grid with
// labelled ticks (m), the world bounds (of the base origin) as a dashed rectangle, the obstacles
// as their exact silhouettes (convex hulls; round rims sampled), filled semi-transparent grey and
// drawn far to near, the base path, and robots: the base's collision shape at its pose and one
// capsule per link. The output is deterministic (same scene and options, same bytes) and does not
// depend on the C locale.
#pragma once

#include "amflat/collision/collision_checker.hpp"
#include "amflat/scene/scene.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace amflat {

struct SceneViewOptions {
  double width = 1100.0;                    // px, both views together; at least 400
  std::vector<RobotConfiguration> robots;   // drawn as base outline + link capsules, before the task points
  std::vector<std::string> robot_labels;    // optional, same size or empty ("start", "via 0", "goal")
  std::vector<std::string> robot_colors;    // optional CSS colours, same size or empty (= palette by index)
  double robot_opacity = 1.0;               // of `robots` (e.g. 0.35 for waypoints); task points are opaque
  std::vector<Eigen::Vector3d> base_path;   // polyline of base positions, drawn in both views
  std::vector<Eigen::Vector3d> tool_path;   // polyline of tool points (tool_point), drawn in both views
  bool draw_task_points = true;             // the scene's start, via points and goal as robots, labelled
};

// The views. A view coordinate pair (u, v) in m is (x, y) in the top view and (x, z) in the side view.
constexpr int kTopView = 0;
constexpr int kSideView = 1;

// A shape's outline in one view, in view coordinates (m).
struct Silhouette {
  bool circle = false;                              // a sphere: `centre`, `radius`
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;
  std::vector<Eigen::Vector2d> polygon;             // otherwise: a convex polygon, counter-clockwise
};

// The exact silhouette of a shape placed at p, R (box: hull of the 8 corners; cylinder: hull of
// the two rims, each sampled at 64 points including the ends of the rim's projected major and
// minor axes; capsule: hull of the two end circles, 64 points each, including the points along
// the projected axis; sphere: a circle). The polygons are inscribed in the true outline: round
// parts are at most r (1 - cos(pi/64)) ~ 0.0012 r inside. Throws std::invalid_argument for a view
// other than kTopView or kSideView.
Silhouette project_silhouette(const Shape& shape, const Eigen::Matrix3d& R, const Eigen::Vector3d& p, int view);
Silhouette project_silhouette(const Shape& shape, const Placement& placement, int view);
// A link capsule (segment a-b swept by a sphere of `radius`): the hull of its two end circles.
Silhouette project_capsule(const LinkCapsule& capsule, int view);

// How far a placed shape reaches towards the viewer of a view (top: its highest z; side: minus
// its lowest y). Obstacles are drawn in ascending order of this value, far ones first.
double view_depth(const Shape& shape, const Eigen::Matrix3d& R, const Eigen::Vector3d& p, int view);

// Metres to px of one view: x_px = origin_px.x + scale (u - u_min), y_px = origin_px.y - scale (v - v_min).
struct SceneViewTransform {
  double scale = 1.0;                                  // px per m
  Eigen::Vector2d min = Eigen::Vector2d::Zero();       // (u_min, v_min), m: the lower left corner of the plot area
  Eigen::Vector2d max = Eigen::Vector2d::Zero();       // (u_max, v_max), m
  Eigen::Vector2d origin_px = Eigen::Vector2d::Zero();  // px of (u_min, v_min)

  Eigen::Vector2d to_px(const Eigen::Vector2d& uv) const;
  Eigen::Vector2d to_metres(const Eigen::Vector2d& xy_px) const;
};

struct SceneViewLayout {
  double width = 0.0, height = 0.0;  // px, the whole document
  SceneViewTransform views[2];       // [kTopView], [kSideView]
  double grid_step = 1.0;            // m: 1, 2 or 5 x 10^n, the smallest giving at least 40 px
};

// The layout render_scene_svg uses: the plot areas fit the world bounds, the robots, the base
// and tool paths, and the obstacles as far as the robot can reach them (their extent within the
// bounds grown by robot_reach), with a small margin: a large floor or wall does not shrink the
// scene to a corner. Obstacles are clipped to the plot areas. Throws as render_scene_svg does.
SceneViewLayout scene_view_layout(const Scene& scene, const SceneViewOptions& options = {});

// The scene as an SVG document titled with the scene's name. Inside each view's group
// (class "view top" / "view side"), the obstacles are the children of the group of class
// "obstacles" (one <polygon> or <circle> each), the base path is the <polyline> of class
// "base-path", the tool path that of class "tool-path", and each robot is a group of class "robot" holding a "base" and one "link" per link.
// Throws std::invalid_argument for a width below 400 px or non-finite, robot_labels or
// robot_colors of the wrong size, a robot whose q does not have the arm's k entries, or a
// non-finite robot position or path point (base or tool).
std::string render_scene_svg(const Scene& scene, const SceneViewOptions& options = {});

// Writes atomically (temporary file then rename); throws std::runtime_error naming the path on failure.
void write_scene_svg(const std::string& path, const Scene& scene, const SceneViewOptions& options = {});

}  // namespace amflat
