// One primitive-pair separation, as CollisionChecker measures a disjoint pair: FCL's libccd GJK
// with the checker's request (distance_tolerance 1e-10, nearest points) against GJK on exact
// support maps (src/collision/convex_gjk.hpp, certified within 1e-9 m). The poses are
// forest_k0's: the quadrotor's base (cylinder r 0.25 m, 0.08 m tall, tilted up to 0.6 rad, any
// yaw) 0.01 to 1 m from a vertical trunk (cylinder r 0.15 m, 5 m tall), at any height along it;
// the Box rows put the base next to a 0.4 x 3 x 0.4 m log, the Capsule rows an arm link
// (capsule r 0.02 m, 0.25 m) next to the trunk. 256 poses, cycled.
#include "convex_gjk.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/distance.h>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <vector>

namespace {

using amflat::detail::ConvexPrimitive;

struct Pose {
  ConvexPrimitive robot, obstacle;
  std::unique_ptr<fcl::CollisionObjectd> fcl_robot, fcl_obstacle;
};

std::shared_ptr<fcl::CollisionGeometryd> geometry(const ConvexPrimitive& s) {
  if (s.kind == ConvexPrimitive::Kind::Box) return std::make_shared<fcl::Boxd>(2.0 * s.half_extents);
  if (s.kind == ConvexPrimitive::Kind::Capsule) return std::make_shared<fcl::Capsuled>(s.radius, 2.0 * s.half_length);
  return std::make_shared<fcl::Cylinderd>(s.radius, 2.0 * s.half_length);
}

std::unique_ptr<fcl::CollisionObjectd> object(const ConvexPrimitive& s) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = s.rotation;
  X.translation() = s.centre;
  return std::make_unique<fcl::CollisionObjectd>(geometry(s), X);
}

// obstacle: 0 trunk, 1 log; robot: 0 base, 1 link.
std::vector<Pose> poses(int robot_kind, int obstacle_kind) {
  std::mt19937 rng(7);
  auto uniform = [&rng](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  std::vector<Pose> out(256);
  for (Pose& p : out) {
    ConvexPrimitive& o = p.obstacle;
    if (obstacle_kind == 0) {
      o.kind = ConvexPrimitive::Kind::Cylinder;
      o.radius = 0.15;
      o.half_length = 2.5;
      o.centre = Eigen::Vector3d(0, 0, 2.5);
    } else {
      o.kind = ConvexPrimitive::Kind::Box;
      o.half_extents = Eigen::Vector3d(0.2, 1.5, 0.2);
      o.centre = Eigen::Vector3d(0, 0, 0.9);
    }
    ConvexPrimitive& r = p.robot;
    if (robot_kind == 0) {
      r.kind = ConvexPrimitive::Kind::Cylinder;
      r.radius = 0.25;
      r.half_length = 0.04;
    } else {
      r.kind = ConvexPrimitive::Kind::Capsule;
      r.radius = 0.02;
      r.half_length = 0.125;
    }
    r.rotation = (Eigen::AngleAxisd(uniform(-3.14, 3.14), Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(uniform(0.0, 0.6), Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(robot_kind == 1 ? 1.5707963 : 0.0, Eigen::Vector3d::UnitY()))
                     .toRotationMatrix();
    // Out along a random horizontal direction (over the log: above it) until 0.01-1 m clear.
    const double a = uniform(-3.14, 3.14);
    const Eigen::Vector3d out_dir = obstacle_kind == 0 ? Eigen::Vector3d(std::cos(a), std::sin(a), 0.0)
                                                       : Eigen::Vector3d(0.3 * std::cos(a), 0.0, 1.0).normalized();
    const Eigen::Vector3d start(0.0, obstacle_kind == 0 ? 0.0 : uniform(-1.4, 1.4), obstacle_kind == 0 ? uniform(0.5, 4.5) : 0.9);
    const double target = uniform(0.01, 1.0);
    double s = 0.0;
    for (int i = 0; i < 100; ++i) {  // a few fixed-point steps on the separation
      r.centre = start + s * out_dir;
      amflat::detail::ConvexSeparation sep;
      if (!amflat::detail::convex_separation(r, o, 1e-10, 1e-9, sep)) {
        s += 0.05;
        continue;
      }
      if (std::abs(sep.distance - target) < 1e-4) break;
      s += target - sep.distance;
    }
    p.fcl_robot = object(r);
    p.fcl_obstacle = object(o);
  }
  return out;
}

void BM_SeparationFcl(benchmark::State& state, int robot_kind, int obstacle_kind) {
  const std::vector<Pose> ps = poses(robot_kind, obstacle_kind);
  fcl::DistanceRequestd request;  // the checker's (src/collision/fcl_requests.hpp)
  request.enable_nearest_points = true;
  request.enable_signed_distance = false;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.distance_tolerance = 1e-10;
  std::size_t i = 0;
  for (auto _ : state) {
    const Pose& p = ps[i++ & 255];
    fcl::DistanceResultd result;
    fcl::distance(p.fcl_robot.get(), p.fcl_obstacle.get(), request, result);
    benchmark::DoNotOptimize(result.min_distance);
  }
}

void BM_SeparationGjk(benchmark::State& state, int robot_kind, int obstacle_kind) {
  const std::vector<Pose> ps = poses(robot_kind, obstacle_kind);
  std::size_t i = 0, refused = 0;
  long iterations = 0;
  for (auto _ : state) {
    const Pose& p = ps[i++ & 255];
    amflat::detail::ConvexSeparation sep;
    refused += !amflat::detail::convex_separation(p.robot, p.obstacle, 1e-10, 1e-9, sep);
    iterations += sep.iterations;
    benchmark::DoNotOptimize(sep.distance);
  }
  state.counters["iterations"] = benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["refused"] = benchmark::Counter(static_cast<double>(refused), benchmark::Counter::kAvgIterations);
}

BENCHMARK_CAPTURE(BM_SeparationFcl, cylinder_cylinder, 0, 0);
BENCHMARK_CAPTURE(BM_SeparationGjk, cylinder_cylinder, 0, 0);
BENCHMARK_CAPTURE(BM_SeparationFcl, cylinder_box, 0, 1);
BENCHMARK_CAPTURE(BM_SeparationGjk, cylinder_box, 0, 1);
BENCHMARK_CAPTURE(BM_SeparationFcl, capsule_cylinder, 1, 0);
BENCHMARK_CAPTURE(BM_SeparationGjk, capsule_cylinder, 1, 0);

}  // namespace

BENCHMARK_MAIN();
