// PROBE (temporary)
#include "amflat/collision/collision_checker.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <gtest/gtest.h>
#include <cstdio>

namespace amflat {
namespace {

std::string num(double v) { char b[64]; std::snprintf(b, sizeof b, "%.17g", v); return b; }
std::string vec(const Eigen::Vector3d& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

Scene base_scene(const std::string& base, const std::string& obstacles) {
  return parse_scene(R"(
name: pairs
robot:
  base: {mass: 2.0, inertia: [0.03, 0.03, 0.05], collision: )" + base + R"(}
  limits: {thrust: [2, 80], tilt_max: 0.6, base_torque: [4, 4, 2]}
world:
  bounds: {min: [-10, -10, -10], max: [10, 10, 10]}
  obstacles: )" + obstacles + R"(
task:
  start: {xyz: [0, 0, 0]}
  goal: {xyz: [1, 0, 0]}
)", "<pairs>");
}

struct S { const char* name; std::string yaml; double ex; };

TEST(Probe, Pairs) {
  std::vector<S> bases = {{"sphere", "{type: sphere, radius: 0.5}", 0.5},
                          {"box", "{type: box, size: [0.6, 0.4, 0.2]}", 0.3},
                          {"cylinder", "{type: cylinder, radius: 0.3, length: 0.2}", 0.3},
                          {"capsule", "{type: capsule, radius: 0.1, length: 0.4}", 0.1}};
  std::vector<S> obs = {{"box", "type: box, size: [1, 1, 1]", 0.5},
                        {"sphere", "type: sphere, radius: 0.25", 0.25},
                        {"cylinder", "type: cylinder, radius: 0.2, length: 0.6", 0.2},
                        {"capsule", "type: capsule, radius: 0.15, length: 0.5", 0.15}};
  const Eigen::Vector3d p(0.5, -1, 2);
  for (auto& b : bases)
    for (auto& o : obs)
      for (double g : {0.1, 1e-4, -0.05, -0.01}) {
        const Eigen::Vector3d c = p + Eigen::Vector3d(b.ex + o.ex + g, 0, 0);
        Scene s = base_scene(b.yaml, "[{" + o.yaml + ", xyz: " + vec(c) + "}]");
        CollisionChecker ch(s);
        auto x = hover_configuration(p, 0.0, Eigen::VectorXd());
        auto r = ch.closest_obstacle(x);
        std::printf("%-8s %-8s g=%-7g d=%.12f err=%.3e pr=(%.9f %.9f %.9f) po=(%.9f %.9f %.9f) coll=%d\n", b.name, o.name, g,
                    r.distance, r.distance - g, r.point_robot_W.x() - p.x(), r.point_robot_W.y() - p.y(),
                    r.point_robot_W.z() - p.z(), r.point_other_W.x() - p.x(), r.point_other_W.y() - p.y(),
                    r.point_other_W.z() - p.z(), (int)ch.in_collision(x));
      }
}

}  // namespace
}  // namespace amflat
