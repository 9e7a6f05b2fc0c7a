// Scene pictures: the silhouettes against hand-computed outlines and against the exact support
// function of each shape for axes in any direction, and the SVG parsed back with an XML parser,
// its pixels converted back to metres through the layout, checked for obstacle counts and depth
// order, a box's corners, the arm's link capsules, the base path, labels and determinism.
#include "amflat/report/scene_view.hpp"

#include "amflat/model/model.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/scene/scene_loader.hpp"

#include "xml_test_helpers.hpp"

#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <sstream>
#include <stdexcept>

namespace amflat {
namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;
using amflat::testing::class_of;
using amflat::testing::find_all;
using amflat::testing::find_one;
using amflat::testing::parse;

constexpr double kPi = 3.14159265358979323846;
// Round rims are sampled at 64 points: the inscribed polygon is at most r (1 - cos(pi/64)) inside.
const double kSampling = 1.0 - std::cos(kPi / 64);

Scene paper_scene() { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml"); }

Shape box(double sx, double sy, double sz) {
  Shape s;
  s.type = Shape::Type::Box;
  s.box_size = Eigen::Vector3d(sx, sy, sz);
  return s;
}

Shape round_shape(Shape::Type type, double radius, double length) {
  Shape s;
  s.type = type;
  s.radius = radius;
  s.length = length;
  return s;
}

Placement placement(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy = Eigen::Vector3d::Zero()) {
  Placement p;
  p.xyz = xyz;
  p.rpy = rpy;
  return p;
}

// ---- polygon helpers ------------------------------------------------------------------------

double signed_area(const std::vector<Eigen::Vector2d>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % poly.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

double support(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& d) {
  double h = -1e300;
  for (const Eigen::Vector2d& p : poly) h = std::max(h, p.dot(d));
  return h;
}

// Whether the polygon is convex and counter-clockwise (every turn strictly left).
bool convex_ccw(const std::vector<Eigen::Vector2d>& poly) {
  if (poly.size() < 3) return false;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[(i + 1) % poly.size()] - poly[i];
    const Eigen::Vector2d b = poly[(i + 2) % poly.size()] - poly[(i + 1) % poly.size()];
    if (a.x() * b.y() - a.y() * b.x() <= 0.0) return false;
  }
  return true;
}

// The polygon's vertices match `expected` (in any cyclic order) within tol.
void expect_same_vertices(const std::vector<Eigen::Vector2d>& poly, const std::vector<Eigen::Vector2d>& expected,
                          double tol) {
  ASSERT_EQ(poly.size(), expected.size());
  for (const Eigen::Vector2d& e : expected) {
    double best = 1e300;
    for (const Eigen::Vector2d& p : poly) best = std::min(best, (p - e).norm());
    EXPECT_LT(best, tol) << "no vertex near (" << e.x() << ", " << e.y() << ")";
  }
}

// The view's 2-D direction d as a world vector (top: (dx, dy, 0); side: (dx, 0, dy)).
Eigen::Vector3d world_direction(const Eigen::Vector2d& d, int view) {
  return view == kTopView ? Eigen::Vector3d(d.x(), d.y(), 0.0) : Eigen::Vector3d(d.x(), 0.0, d.y());
}

// The exact support function of the projected shape in the unit view direction d.
double exact_support(const Shape& s, const Eigen::Matrix3d& R, const Eigen::Vector3d& p, const Eigen::Vector2d& d,
                     int view) {
  const Eigen::Vector3d D = world_direction(d, view);
  const double along = std::abs(R.col(2).dot(D));
  switch (s.type) {
    case Shape::Type::Box: return p.dot(D) + 0.5 * (R.transpose() * D).cwiseAbs().dot(s.box_size);
    case Shape::Type::Sphere: return p.dot(D) + s.radius;
    case Shape::Type::Cylinder:
      return p.dot(D) + 0.5 * s.length * along + s.radius * std::sqrt(std::max(0.0, 1.0 - along * along));
    case Shape::Type::Capsule: return p.dot(D) + 0.5 * s.length * along + s.radius;
    case Shape::Type::Mesh: break;  // meshes are checked against their vertices (test_collision)
  }
  return 0.0;
}

// ---- silhouettes ----------------------------------------------------------------------------

TEST(Silhouette, AxisAlignedBoxProjectsToItsFaces) {
  const Shape b = box(1.0, 2.0, 3.0);
  const Placement at = placement({2.0, -1.0, 1.5});
  const Silhouette top = project_silhouette(b, at, kTopView);
  ASSERT_FALSE(top.circle);
  expect_same_vertices(top.polygon, {{1.5, -2.0}, {2.5, -2.0}, {2.5, 0.0}, {1.5, 0.0}}, 1e-12);
  EXPECT_TRUE(convex_ccw(top.polygon));
  EXPECT_NEAR(signed_area(top.polygon), 2.0, 1e-12);
  const Silhouette side = project_silhouette(b, at, kSideView);
  expect_same_vertices(side.polygon, {{1.5, 0.0}, {2.5, 0.0}, {2.5, 3.0}, {1.5, 3.0}}, 1e-12);
  EXPECT_NEAR(signed_area(side.polygon), 3.0, 1e-12);
}

TEST(Silhouette, BoxYawedBy45DegreesIsADiamondFromAboveAndWiderFromTheSide) {
  const Shape b = box(1.0, 1.0, 2.0);
  const Placement at = placement({2.0, 0.0, 1.0}, {0.0, 0.0, kPi / 4});
  const double h = std::sqrt(0.5);  // half diagonal of the unit square
  const Silhouette top = project_silhouette(b, at, kTopView);
  expect_same_vertices(top.polygon, {{2.0 - h, 0.0}, {2.0, -h}, {2.0 + h, 0.0}, {2.0, h}}, 1e-12);
  EXPECT_TRUE(convex_ccw(top.polygon));
  EXPECT_NEAR(signed_area(top.polygon), 1.0, 1e-12);
  const Silhouette side = project_silhouette(b, at, kSideView);
  expect_same_vertices(side.polygon, {{2.0 - h, 0.0}, {2.0 + h, 0.0}, {2.0 + h, 2.0}, {2.0 - h, 2.0}}, 1e-12);
}

TEST(Silhouette, RotatedBoxHullIsMadeOfItsProjectedCorners) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  const Shape b = box(0.7, 1.3, 0.4);
  for (int trial = 0; trial < 50; ++trial) {
    const Placement at = placement({0.3, -0.2, 1.1}, {angle(rng), angle(rng) / 2, angle(rng)});
    const Eigen::Matrix3d R = rotation_from_rpy(at.rpy);
    for (int view = 0; view < 2; ++view) {
      const Silhouette s = project_silhouette(b, at, view);
      ASSERT_TRUE(convex_ccw(s.polygon));
      // A generic rotation shows three faces: a hexagon.
      EXPECT_EQ(s.polygon.size(), 6u) << "trial " << trial << ", view " << view;
      for (int k = 0; k < 16; ++k) {
        const Eigen::Vector2d d(std::cos(2 * kPi * k / 16), std::sin(2 * kPi * k / 16));
        EXPECT_NEAR(support(s.polygon, d), exact_support(b, R, at.xyz, d, view), 1e-12);
      }
    }
  }
}

TEST(Silhouette, SphereIsACircle) {
  const Silhouette top = project_silhouette(round_shape(Shape::Type::Sphere, 0.5, 0.0), placement({0, 2, 1.5}), kTopView);
  ASSERT_TRUE(top.circle);
  EXPECT_EQ(top.centre, Eigen::Vector2d(0.0, 2.0));
  EXPECT_EQ(top.radius, 0.5);
  const Silhouette side = project_silhouette(round_shape(Shape::Type::Sphere, 0.5, 0.0), placement({0, 2, 1.5}), kSideView);
  ASSERT_TRUE(side.circle);
  EXPECT_EQ(side.centre, Eigen::Vector2d(0.0, 1.5));
}

TEST(Silhouette, HorizontalCylinderIsARectangleFromAboveAndADiscFromTheSide) {
  // Rolled by pi/2: the axis lies along -y, the viewing direction of the side view.
  const double r = 0.2, L = 3.0;
  const Shape c = round_shape(Shape::Type::Cylinder, r, L);
  const Placement at = placement({-2.0, 0.0, 1.5}, {kPi / 2, 0.0, 0.0});
  const Silhouette top = project_silhouette(c, at, kTopView);
  ASSERT_FALSE(top.circle);
  expect_same_vertices(top.polygon, {{-2.2, -1.5}, {-1.8, -1.5}, {-1.8, 1.5}, {-2.2, 1.5}}, 1e-9);
  EXPECT_NEAR(signed_area(top.polygon), 2 * r * L, 1e-9);

  const Silhouette side = project_silhouette(c, at, kSideView);
  ASSERT_FALSE(side.circle);
  ASSERT_TRUE(convex_ccw(side.polygon));
  EXPECT_GE(side.polygon.size(), 32u);
  for (const Eigen::Vector2d& v : side.polygon) EXPECT_NEAR((v - Eigen::Vector2d(-2.0, 1.5)).norm(), r, 1e-9);
  for (const Eigen::Vector2d& d : {Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1)}) {
    const double width = support(side.polygon, d) + support(side.polygon, -d);
    EXPECT_LE(width, 2 * r + 1e-9);
    EXPECT_GE(width, 2 * r * (1 - kSampling) - 1e-9);
  }
  EXPECT_NEAR(signed_area(side.polygon), kPi * r * r, kPi * r * r * 0.002);
}

TEST(Silhouette, RoundShapesMatchTheExactSupportForAnyAxis) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  const Eigen::Vector3d p(0.4, -1.0, 2.0);
  for (const Shape::Type type : {Shape::Type::Cylinder, Shape::Type::Capsule}) {
    const Shape s = round_shape(type, 0.3, 1.1);
    for (int trial = 0; trial < 40; ++trial) {
      const Eigen::Matrix3d R = rotation_from_rpy(Eigen::Vector3d(angle(rng), angle(rng) / 2, angle(rng)));
      for (int view = 0; view < 2; ++view) {
        const Silhouette sil = project_silhouette(s, R, p, view);
        ASSERT_TRUE(convex_ccw(sil.polygon));
        for (int k = 0; k < 72; ++k) {
          const Eigen::Vector2d d(std::cos(2 * kPi * k / 72), std::sin(2 * kPi * k / 72));
          const double h = exact_support(s, R, p, d, view), got = support(sil.polygon, d);
          EXPECT_LE(got, h + 1e-12);                 // inscribed
          EXPECT_GE(got, h - s.radius * kSampling - 1e-12);  // and no further in than the sampling
        }
      }
    }
  }
}

TEST(Silhouette, CapsuleExtentAlongItsAxisIsLengthPlusTwoRadii) {
  const double r = 0.1, L = 1.0;
  const Shape c = round_shape(Shape::Type::Capsule, r, L);
  // Axis in the x-y plane at 30 degrees from x: pitch pi/2 takes z to x, then yaw.
  const double yaw = kPi / 6;
  const Placement at = placement({0.0, -2.0, 1.0}, {0.0, kPi / 2, yaw});
  const Eigen::Vector2d axis(std::cos(yaw), std::sin(yaw)), across(-std::sin(yaw), std::cos(yaw));
  const Silhouette top = project_silhouette(c, at, kTopView);
  const double centre_along = Eigen::Vector2d(0.0, -2.0).dot(axis), centre_across = Eigen::Vector2d(0.0, -2.0).dot(across);
  EXPECT_NEAR(support(top.polygon, axis) + support(top.polygon, -axis), L + 2 * r, 1e-12);
  EXPECT_NEAR(support(top.polygon, axis), centre_along + L / 2 + r, 1e-12);
  EXPECT_NEAR(support(top.polygon, across) + support(top.polygon, -across), 2 * r, 1e-12);
  EXPECT_NEAR(support(top.polygon, across), centre_across + r, 1e-12);
  // From the side the axis is foreshortened to L cos(yaw).
  const Silhouette side = project_silhouette(c, at, kSideView);
  const Eigen::Vector2d x(1, 0), z(0, 1);
  EXPECT_NEAR(support(side.polygon, x) + support(side.polygon, -x), L * std::cos(yaw) + 2 * r, 1e-12);
  EXPECT_NEAR(support(side.polygon, z) + support(side.polygon, -z), 2 * r, 1e-12);
  // A vertical capsule seen from above is one circle.
  const Silhouette end_on = project_silhouette(c, placement({1.0, 1.0, 1.0}), kTopView);
  for (const Eigen::Vector2d& v : end_on.polygon) EXPECT_NEAR((v - Eigen::Vector2d(1.0, 1.0)).norm(), r, 1e-12);
}

TEST(Silhouette, DepthOrdersByHighestZFromAboveAndNearestYFromTheSide) {
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  EXPECT_DOUBLE_EQ(view_depth(box(1, 1, 2), I, {2, 0, 1}, kTopView), 2.0);
  EXPECT_DOUBLE_EQ(view_depth(box(1, 1, 2), I, {2, 0, 1}, kSideView), 0.5);  // nearest y = -0.5
  EXPECT_DOUBLE_EQ(view_depth(round_shape(Shape::Type::Sphere, 0.5, 0), I, {0, 2, 1.5}, kTopView), 2.0);
  EXPECT_DOUBLE_EQ(view_depth(round_shape(Shape::Type::Sphere, 0.5, 0), I, {0, 2, 1.5}, kSideView), -1.5);
  EXPECT_DOUBLE_EQ(view_depth(round_shape(Shape::Type::Cylinder, 0.2, 3), I, {-2, 0, 1.5}, kTopView), 3.0);
  EXPECT_DOUBLE_EQ(view_depth(round_shape(Shape::Type::Capsule, 0.1, 1), I, {0, -2, 1}, kTopView), 1.6);
  // A cylinder lying along x: its rim reaches r above the axis.
  const Eigen::Matrix3d along_x = rotation_from_rpy(Eigen::Vector3d(0, kPi / 2, 0));
  EXPECT_NEAR(view_depth(round_shape(Shape::Type::Cylinder, 0.2, 3), along_x, {0, 0, 1}, kTopView), 1.2, 1e-12);
  EXPECT_THROW(project_silhouette(box(1, 1, 1), placement({0, 0, 0}), 2), std::invalid_argument);
}

// ---- SVG ------------------------------------------------------------------------------------

std::vector<const XMLElement*> children(const XMLElement* e) {
  std::vector<const XMLElement*> out;
  for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) out.push_back(c);
  return out;
}

double number(const XMLElement* e, const char* name) {
  const char* value = e->Attribute(name);
  if (!value) throw std::runtime_error(std::string("missing attribute ") + name);
  return std::strtod(value, nullptr);
}

const XMLElement* view_group(const XMLDocument& doc, int view) {
  return find_one(doc.RootElement(), "g", view == kTopView ? "view top" : "view side");
}

// The points of a <polygon> or <polyline>, converted to metres.
std::vector<Eigen::Vector2d> points_in_metres(const XMLElement* e, const SceneViewTransform& t) {
  std::vector<Eigen::Vector2d> points;
  const char* attr = e->Attribute("points");
  if (!attr) throw std::runtime_error("no points attribute");
  std::stringstream stream(attr);
  std::string pair;
  while (stream >> pair) {
    const auto comma = pair.find(',');
    points.push_back(t.to_metres({std::strtod(pair.substr(0, comma).c_str(), nullptr),
                                  std::strtod(pair.substr(comma + 1).c_str(), nullptr)}));
  }
  return points;
}

// Coordinates are written to 0.01 px: a point is within 0.005 sqrt(2) px, a rectangle's far side
// (x + width) within 0.01 px.
double metre_tolerance(const SceneViewTransform& t) { return 0.011 / t.scale; }

TEST(SceneSvg, IsWellFormedWithBothViewsAndEveryObstacleInEach) {
  const Scene scene = paper_scene();
  const std::string svg = render_scene_svg(scene);
  const auto doc = parse(svg);
  const XMLElement* root = doc->RootElement();
  EXPECT_STREQ(root->Name(), "svg");
  EXPECT_STREQ(root->Attribute("xmlns"), "http://www.w3.org/2000/svg");
  EXPECT_EQ(number(root, "width"), 1100.0);
  EXPECT_STREQ(find_one(root, "title")->GetText(), "paper_delivery");
  EXPECT_EQ(svg.find("href"), std::string::npos);  // no external resources
  EXPECT_EQ(svg.find("<script"), std::string::npos);
  ASSERT_EQ(scene.world.obstacles.size(), 4u);
  for (int view = 0; view < 2; ++view) {
    const XMLElement* g = view_group(*doc, view);
    const auto obstacles = children(find_one(g, "g", "obstacles"));
    EXPECT_EQ(obstacles.size(), scene.world.obstacles.size());
    for (const XMLElement* o : obstacles) EXPECT_EQ(class_of(o), "obstacle");
    // One sphere: one circle.
    EXPECT_EQ(std::count_if(obstacles.begin(), obstacles.end(), [](const XMLElement* o) { return std::string(o->Name()) == "circle"; }), 1);
    // The task points: start, one via point, goal.
    EXPECT_EQ(find_all(g, "g", "robot").size(), 3u);
    std::vector<std::string> labels;
    for (const XMLElement* t : find_all(find_one(g, "g", "robot-labels"), "text")) labels.push_back(t->GetText());
    EXPECT_EQ(labels, (std::vector<std::string>{"start", "via 0", "goal"}));
    std::vector<std::string> axis_labels;
    for (const XMLElement* t : find_all(g, "text")) {
      const std::string c = class_of(t);
      if (c.rfind("axis-label", 0) == 0) axis_labels.push_back(t->GetText());
    }
    EXPECT_EQ(axis_labels, (std::vector<std::string>{"x [m]", view == kTopView ? "y [m]" : "z [m]"}));
    EXPECT_TRUE(find_all(g, "polyline", "base-path").empty());
  }
}

TEST(SceneSvg, ViewsShareOneScaleAndTheBoundsRectangleIsTheWorld) {
  const Scene scene = paper_scene();  // bounds [-5, 5] x [-5, 5] x [0, 4]
  const SceneViewLayout layout = scene_view_layout(scene);
  EXPECT_EQ(layout.views[kTopView].scale, layout.views[kSideView].scale);
  EXPECT_GT(layout.views[kTopView].scale, 30.0);
  EXPECT_DOUBLE_EQ(layout.grid_step, 1.0);  // about 45 px per m
  const auto doc = parse(render_scene_svg(scene));
  EXPECT_NEAR(number(doc->RootElement(), "height"), layout.height, 0.005);
  for (int view = 0; view < 2; ++view) {
    const SceneViewTransform& t = layout.views[view];
    const XMLElement* rect = find_one(view_group(*doc, view), "rect", "bounds");
    EXPECT_STREQ(rect->Attribute("stroke-dasharray"), "6 4");
    const Eigen::Vector2d lo = t.to_metres({number(rect, "x"), number(rect, "y") + number(rect, "height")});
    const Eigen::Vector2d hi = t.to_metres({number(rect, "x") + number(rect, "width"), number(rect, "y")});
    const double tol = metre_tolerance(t);
    EXPECT_NEAR(lo.x(), -5.0, tol);
    EXPECT_NEAR(hi.x(), 5.0, tol);
    EXPECT_NEAR(lo.y(), view == kTopView ? -5.0 : 0.0, tol);
    EXPECT_NEAR(hi.y(), view == kTopView ? 5.0 : 4.0, tol);
    // Equal scale on both axes: the rectangle's aspect ratio is the world's.
    EXPECT_NEAR(number(rect, "height") / number(rect, "width"), view == kTopView ? 1.0 : 0.4, 1e-3);
    // Grid tick labels at whole metres, 0 at its place.
    const auto labels = find_all(find_one(view_group(*doc, view), "g", "tick-labels"), "text");
    bool found_zero = false;
    for (const XMLElement* l : labels)
      if (std::string(l->GetText()) == "0" && std::string(l->Attribute("text-anchor")) == "middle") {
        found_zero = true;
        EXPECT_NEAR(t.to_metres({number(l, "x"), 0.0}).x(), 0.0, tol);
      }
    EXPECT_TRUE(found_zero);
  }
}

TEST(SceneSvg, BoxCornersComeBackInMetresAxisAlignedAndYawed) {
  Scene scene = paper_scene();
  scene.world.obstacles.clear();
  Obstacle straight, yawed;
  straight.shape = box(1.0, 2.0, 0.5);
  straight.placement = placement({2.0, -1.0, 1.0});
  yawed.shape = box(1.0, 1.0, 2.0);
  yawed.placement = placement({-2.0, 2.0, 1.0}, {0.0, 0.0, kPi / 4});
  scene.world.obstacles = {straight, yawed};
  SceneViewOptions options;
  options.draw_task_points = false;
  const SceneViewLayout layout = scene_view_layout(scene, options);
  const auto doc = parse(render_scene_svg(scene, options));
  const double h = std::sqrt(0.5);
  // Top view: depth order by highest z: the straight box (1.25) before the yawed one (2).
  {
    const SceneViewTransform& t = layout.views[kTopView];
    const auto obstacles = children(find_one(view_group(*doc, kTopView), "g", "obstacles"));
    ASSERT_EQ(obstacles.size(), 2u);
    expect_same_vertices(points_in_metres(obstacles[0], t), {{1.5, -2.0}, {2.5, -2.0}, {2.5, 0.0}, {1.5, 0.0}},
                         metre_tolerance(t));
    expect_same_vertices(points_in_metres(obstacles[1], t), {{-2.0 - h, 2.0}, {-2.0, 2.0 - h}, {-2.0 + h, 2.0}, {-2.0, 2.0 + h}},
                         metre_tolerance(t));
  }
  // Side view: by nearest y descending: the yawed box (nearest y 2 - h) before the straight one (-2).
  {
    const SceneViewTransform& t = layout.views[kSideView];
    const auto obstacles = children(find_one(view_group(*doc, kSideView), "g", "obstacles"));
    ASSERT_EQ(obstacles.size(), 2u);
    expect_same_vertices(points_in_metres(obstacles[0], t), {{-2.0 - h, 0.0}, {-2.0 + h, 0.0}, {-2.0 + h, 2.0}, {-2.0 - h, 2.0}},
                         metre_tolerance(t));
    expect_same_vertices(points_in_metres(obstacles[1], t), {{1.5, 0.75}, {2.5, 0.75}, {2.5, 1.25}, {1.5, 1.25}},
                         metre_tolerance(t));
  }
}

TEST(SceneSvg, ObstaclesAreDrawnFarToNear) {
  Scene scene = paper_scene();
  Obstacle tall, low;
  tall.shape = box(1.0, 1.0, 3.0);
  tall.placement = placement({0.0, 0.0, 1.5});   // top at z = 3, nearest y = -0.5
  low.shape = round_shape(Shape::Type::Sphere, 0.5, 0.0);
  low.placement = placement({2.0, -3.0, 0.5});   // top at z = 1, nearest y = -3.5
  scene.world.obstacles = {tall, low};
  const auto doc = parse(render_scene_svg(scene));
  const auto top = children(find_one(view_group(*doc, kTopView), "g", "obstacles"));
  const auto side = children(find_one(view_group(*doc, kSideView), "g", "obstacles"));
  ASSERT_EQ(top.size(), 2u);
  ASSERT_EQ(side.size(), 2u);
  EXPECT_STREQ(top[0]->Name(), "circle");  // the low sphere under the tall box
  EXPECT_STREQ(top[1]->Name(), "polygon");
  EXPECT_STREQ(side[0]->Name(), "polygon");  // the box behind the nearer sphere
  EXPECT_STREQ(side[1]->Name(), "circle");
  const SceneViewTransform& t = scene_view_layout(scene).views[kSideView];
  const Eigen::Vector2d c = t.to_metres({number(side[1], "cx"), number(side[1], "cy")});
  EXPECT_NEAR(c.x(), 2.0, metre_tolerance(t));
  EXPECT_NEAR(c.y(), 0.5, metre_tolerance(t));
  EXPECT_NEAR(number(side[1], "r") / t.scale, 0.5, metre_tolerance(t));
}

// Checks that `poly` (m) is the capsule of segment a-b with radius r: every vertex at distance r
// from the segment, and its extent along and across the segment that of the capsule.
void expect_capsule(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    double r, double tol) {
  ASSERT_GE(poly.size(), 3u);
  const Eigen::Vector2d axis = (b - a).norm() > 1e-9 ? Eigen::Vector2d((b - a).normalized()) : Eigen::Vector2d(1, 0);
  const Eigen::Vector2d across(-axis.y(), axis.x());
  for (const Eigen::Vector2d& v : poly) {
    const double s = std::clamp((v - a).dot(axis), 0.0, (b - a).norm());
    EXPECT_NEAR((v - (a + s * axis)).norm(), r, tol);
  }
  EXPECT_NEAR(support(poly, axis), b.dot(axis) + r, tol);
  EXPECT_NEAR(support(poly, -axis), -a.dot(axis) + r, tol);
  EXPECT_NEAR(support(poly, across), a.dot(across) + r, tol);
  EXPECT_NEAR(support(poly, -across), -a.dot(across) + r, tol);
}

Eigen::Vector2d view_point(const Eigen::Vector3d& w, int view) {
  return view == kTopView ? Eigen::Vector2d(w.x(), w.y()) : Eigen::Vector2d(w.x(), w.z());
}

TEST(SceneSvg, PosedArmLinksAppearAtTheirCapsules) {
  const Scene scene = paper_scene();
  const Model model = make_model(scene);
  SceneViewOptions options;
  options.draw_task_points = false;
  Eigen::VectorXd q(2);
  q << -1.2, 0.6;
  options.robots = {hover_configuration({1.0, -0.5, 2.0}, 0.4, q)};
  // Hanging straight down (q1 = -pi/2 turns x_0 to -z about -y_B): the tip 0.5 m under the mount.
  Eigen::VectorXd down(2);
  down << -kPi / 2, 0.0;
  options.robots.push_back(hover_configuration({-1.0, 1.0, 1.5}, 0.0, down));
  options.robot_labels = {"posed", "down"};
  const std::vector<LinkCapsule> down_capsules = link_capsules(model, options.robots[1]);
  ASSERT_EQ(down_capsules.size(), 2u);
  EXPECT_NEAR((down_capsules[1].b_W - Eigen::Vector3d(-1.0, 1.0, 1.5 - 0.05 - 0.45)).norm(), 0.0, 1e-6);

  const SceneViewLayout layout = scene_view_layout(scene, options);
  const auto doc = parse(render_scene_svg(scene, options));
  for (int view = 0; view < 2; ++view) {
    const SceneViewTransform& t = layout.views[view];
    const auto robots = find_all(view_group(*doc, view), "g", "robot");
    ASSERT_EQ(robots.size(), 2u);
    for (std::size_t i = 0; i < robots.size(); ++i) {
      const std::vector<LinkCapsule> capsules = link_capsules(model, options.robots[i]);
      const auto links = find_all(robots[i], "polygon", "link");
      ASSERT_EQ(links.size(), capsules.size());
      for (std::size_t j = 0; j < links.size(); ++j) {
        SCOPED_TRACE("view " + std::to_string(view) + ", robot " + std::to_string(i) + ", link " + std::to_string(j + 1));
        expect_capsule(points_in_metres(links[j], t), view_point(capsules[j].a_W, view), view_point(capsules[j].b_W, view),
                       capsules[j].radius, capsules[j].radius * kSampling + metre_tolerance(t));
      }
      // The base: the cylinder of radius 0.3, height 0.1, level, centred at p_WB.
      const auto base = points_in_metres(find_one(robots[i], "polygon", "base"), t);
      const Eigen::Vector2d centre = view_point(options.robots[i].p_WB, view);
      const double half_height = view == kTopView ? 0.3 : 0.05;
      EXPECT_NEAR(support(base, {1, 0}) - centre.x(), 0.3, 0.3 * kSampling + metre_tolerance(t));
      EXPECT_NEAR(support(base, {0, 1}) - centre.y(), half_height, 0.3 * kSampling + metre_tolerance(t));
    }
  }
  // In the side view the hanging arm's tip is the lowest point of that robot: 0.5 m + r under the base.
  const SceneViewTransform& side = layout.views[kSideView];
  const auto down_links = find_all(find_all(view_group(*doc, kSideView), "g", "robot")[1], "polygon", "link");
  EXPECT_NEAR(-support(points_in_metres(down_links[1], side), {0, -1}), 1.5 - 0.5 - 0.02, metre_tolerance(side));
}

TEST(SceneSvg, TiltedBaseIsProjectedAtItsAttitude) {
  const Scene scene = paper_scene();
  SceneViewOptions options;
  options.draw_task_points = false;
  RobotConfiguration x;
  x.p_WB = Eigen::Vector3d(0.0, 0.0, 2.0);
  x.R_WB = rotation_from_rpy(Eigen::Vector3d(0.0, 0.5, 0.0));  // pitched: the disc tilts in the x-z plane
  x.q = Eigen::VectorXd::Zero(2);
  options.robots = {x};
  const SceneViewLayout layout = scene_view_layout(scene, options);
  const auto doc = parse(render_scene_svg(scene, options));
  const SceneViewTransform& t = layout.views[kSideView];
  const auto base = points_in_metres(find_one(view_group(*doc, kSideView), "polygon", "base"), t);
  // Extent of a cylinder (r 0.3, length 0.1) with axis a = (sin 0.5, 0, cos 0.5): r sqrt(1 - a_d^2) + L/2 |a_d|.
  const double tol = 0.3 * kSampling + metre_tolerance(t);
  EXPECT_NEAR(support(base, {0, 1}) - 2.0, 0.3 * std::sin(0.5) + 0.05 * std::cos(0.5), tol);
  EXPECT_NEAR(support(base, {1, 0}), 0.3 * std::cos(0.5) + 0.05 * std::sin(0.5), tol);
}

TEST(SceneSvg, BasePathHasOnePointPerWaypoint) {
  const Scene scene = paper_scene();
  SceneViewOptions options;
  for (int i = 0; i < 7; ++i) {
    const Eigen::Vector3d p(0.5 * i, 0.4 * i, 1.0 + 0.1 * i);
    options.base_path.push_back(p);
    options.robots.push_back(hover_configuration(p, 0.1 * i, Eigen::VectorXd::Zero(2)));
  }
  options.robot_opacity = 0.3;
  const SceneViewLayout layout = scene_view_layout(scene, options);
  const auto doc = parse(render_scene_svg(scene, options));
  for (int view = 0; view < 2; ++view) {
    const XMLElement* g = view_group(*doc, view);
    const auto path = points_in_metres(find_one(g, "polyline", "base-path"), layout.views[view]);
    ASSERT_EQ(path.size(), options.base_path.size());
    for (std::size_t i = 0; i < path.size(); ++i)
      EXPECT_NEAR((path[i] - view_point(options.base_path[i], view)).norm(), 0.0, 1.5 * metre_tolerance(layout.views[view]));
    const auto robots = find_all(g, "g", "robot");
    ASSERT_EQ(robots.size(), 7u + 3u);  // the waypoints, then the task points
    EXPECT_STREQ(robots[0]->Attribute("opacity"), "0.3");
    EXPECT_EQ(robots[7]->Attribute("opacity"), nullptr);
  }
}

// The tool path (the payload point of each configuration) is its own polyline beside the base path.
TEST(SceneSvg, ToolPathIsItsOwnPolylineAtTheToolPoints) {
  const Scene scene = paper_scene();
  const Model model = make_model(scene);
  SceneViewOptions options;
  for (int i = 0; i < 5; ++i) {
    const RobotConfiguration x = hover_configuration({0.5 * i, 0.3 * i, 1.2}, 0.2 * i, Eigen::Vector2d(-1.2 + 0.2 * i, 0.5));
    options.base_path.push_back(x.p_WB);
    options.tool_path.push_back(tool_point(model, x));
  }
  const SceneViewLayout layout = scene_view_layout(scene, options);
  const auto doc = parse(render_scene_svg(scene, options));
  for (int view = 0; view < 2; ++view) {
    const XMLElement* g = view_group(*doc, view);
    const auto path = points_in_metres(find_one(g, "polyline", "tool-path"), layout.views[view]);
    ASSERT_EQ(path.size(), options.tool_path.size());
    for (std::size_t i = 0; i < path.size(); ++i) {
      EXPECT_NEAR((path[i] - view_point(options.tool_path[i], view)).norm(), 0.0, 1.5 * metre_tolerance(layout.views[view]));
      // Not the base: the arm holds the tool 0.2 m or more away from it.
      EXPECT_GT((options.tool_path[i] - options.base_path[i]).norm(), 0.2);
    }
    EXPECT_EQ(find_all(g, "polyline", "base-path").size(), 1u);
  }
  options.tool_path.push_back({0.0, std::nan(""), 1.0});
  EXPECT_THROW(render_scene_svg(scene, options), std::invalid_argument);
}

// The tool point is the last frame's origin plus the payload offset in that frame.
TEST(SceneSvg, ToolPointIsTheLastFramePlusThePayloadOffset) {
  Scene scene = paper_scene();
  const RobotConfiguration x = hover_configuration({1.0, 2.0, 1.5}, 0.0, Eigen::Vector2d(0.0, 0.0));
  // Straight arm, mount rolled by pi/2 5 cm below the base: the tip is 0.45 m along x_B.
  EXPECT_NEAR((tool_point(make_model(scene), x) - Eigen::Vector3d(1.45, 2.0, 1.45)).norm(), 0.0, 1e-6);
  scene.robot.payload_offset_k = Eigen::Vector3d(0.1, 0.0, 0.0);  // along x_2: further out
  EXPECT_NEAR((tool_point(make_model(scene), x) - Eigen::Vector3d(1.55, 2.0, 1.45)).norm(), 0.0, 1e-6);
  scene.robot.arm.links.clear();
  EXPECT_THROW(tool_point(make_model(scene), hover_configuration({0, 0, 1}, 0.0, Eigen::VectorXd())), std::invalid_argument);
}

// A floor far larger than the world does not shrink the scene: the views fit the bounds (and
// what the robot can reach beyond them), and the floor is clipped to the plot area.
TEST(SceneSvg, ViewsFitTheBoundsNotALargeFloor) {
  Scene scene = paper_scene();  // bounds [-5, 5] x [-5, 5] x [0, 4]
  const SceneViewLayout without = scene_view_layout(scene);
  Obstacle floor;
  floor.shape = box(200.0, 200.0, 1.0);
  floor.placement = placement({0.0, 0.0, -0.5});  // z in [-1, 0]
  scene.world.obstacles.push_back(floor);
  const SceneViewLayout with = scene_view_layout(scene);
  const double reach = robot_reach(scene, make_model(scene));
  for (int view = 0; view < 2; ++view) {
    const SceneViewTransform& t = with.views[view];
    EXPECT_GT(t.scale, 0.9 * without.views[view].scale);
    EXPECT_GT(t.min.x(), -5.0 - reach - 1.0);
    EXPECT_LT(t.max.x(), 5.0 + reach + 1.0);
  }
  // In the side view the floor's top shows, down to the reach below the bounds at most.
  EXPECT_LT(with.views[kSideView].min.y(), 0.0);
  EXPECT_GT(with.views[kSideView].min.y(), -reach - 0.5);
  const auto doc = parse(render_scene_svg(scene));
  for (int view = 0; view < 2; ++view) {
    const XMLElement* obstacles = find_one(view_group(*doc, view), "g", "obstacles");
    const std::string clip = obstacles->Attribute("clip-path");
    ASSERT_EQ(clip.rfind("url(#", 0), 0u) << clip;
    EXPECT_EQ(children(obstacles).size(), 5u);
  }
}

TEST(SceneSvg, OutputIsDeterministicAndWrittenAsRendered) {
  const Scene scene = paper_scene();
  SceneViewOptions options;
  options.base_path = {{0, 0, 1}, {1, 1, 1.5}, {3, 3, 1.2}};
  const std::string a = render_scene_svg(scene, options), b = render_scene_svg(scene, options);
  EXPECT_EQ(a, b);
  EXPECT_GT(a.size(), 1000u);
  const std::string path = std::string(AMFLAT_BINARY_DIR) + "/test_scene_view_out.svg";
  write_scene_svg(path, scene, options);
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  EXPECT_EQ(buffer.str(), a);
  std::remove(path.c_str());
  EXPECT_THROW(write_scene_svg("/nonexistent-dir/x.svg", scene, options), std::runtime_error);
}

TEST(SceneSvg, RejectsBadOptions) {
  const Scene scene = paper_scene();
  SceneViewOptions o;
  o.robots = {hover_configuration({0, 0, 1}, 0.0, Eigen::VectorXd::Zero(3))};  // the arm has 2 joints
  EXPECT_THROW(render_scene_svg(scene, o), std::invalid_argument);
  o.robots = {hover_configuration({0, 0, 1}, 0.0, Eigen::VectorXd::Zero(2))};
  o.robot_labels = {"a", "b"};
  EXPECT_THROW(render_scene_svg(scene, o), std::invalid_argument);
  o.robot_labels = {"a"};
  EXPECT_NO_THROW(render_scene_svg(scene, o));
  o.width = 300.0;
  EXPECT_THROW(render_scene_svg(scene, o), std::invalid_argument);
  o.width = 1100.0;
  o.base_path = {{0, 0, std::nan("")}};
  EXPECT_THROW(render_scene_svg(scene, o), std::invalid_argument);
}

TEST(SceneSvg, EscapesTheSceneName) {
  Scene scene = paper_scene();
  scene.name = "a <b> & \"c\"";
  const auto doc = parse(render_scene_svg(scene));
  EXPECT_STREQ(find_one(doc->RootElement(), "title")->GetText(), "a <b> & \"c\"");
}

}  // namespace
}  // namespace amflat
