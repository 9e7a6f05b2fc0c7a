// The checker's primitive-pair separation (src/collision/convex_gjk.hpp: GJK on exact support
// maps for cylinder, box and capsule pairs) against oracles that do not use it:
//  - constructed contacts, where the true distance is known by construction: a point p on A's
//    surface with a normal n of A's there, a point q on B's with a normal m of B's, B turned so
//    that m = -n (twisted about n, by a small angle for nearly parallel axes) and moved so that
//    q = p + gap n; the planes through p and q normal to n then separate the shapes and the
//    distance is gap. Rims, side lines, cap discs, box vertices, edges and faces are drawn, so
//    rim-to-rim, cap-to-side, side-to-side and gaps down to 1e-6 m are all met;
//  - random poses (tilted, overlapping ones dropped by FCL's collide), where the truth is
//    bracketed independently: the returned points lie in the shapes (this file's own signed
//    distance functions), so the truth is at most their distance, and the plane normal to
//    their difference gives the lower bound -h_A(n) - h_B(-n) (this file's own support
//    functions h); and against FCL's libccd GJK at distance_tolerance 1e-12, which errs high
//    (it reaches 5e-8 m above the bracket here), so the result may be below it but never above.
// Each check: distance within 1e-9 m of the truth and never above it by more than 1e-9 m,
// both points on their shape's surface to 1e-9 m, |p_a - p_b| = distance; at most 1 % of the
// random poses (10 % of the constructed ones, 40 % of which are 1e-7 to 1e-5 m apart) refused
// (the checker then asks FCL), and few GJK supports for pairs with a cylinder.
#include "convex_gjk.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace amflat::detail {
namespace {

using Kind = ConvexPrimitive::Kind;
constexpr double kPi = 3.14159265358979323846;
constexpr double kTol = 1e-9;  // m

struct Rng {
  std::mt19937_64 engine;
  explicit Rng(unsigned seed) : engine(seed) {}
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(engine); }
  Eigen::Vector3d unit() {
    Eigen::Vector3d u;
    do u = Eigen::Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    while (u.squaredNorm() > 1.0 || u.squaredNorm() < 1e-6);
    return u.normalized();
  }
  Eigen::Matrix3d rotation() {
    Eigen::Quaterniond q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    return q.normalized().toRotationMatrix();
  }
};

ConvexPrimitive random_shape(Kind kind, Rng& rng) {
  ConvexPrimitive s;
  s.kind = kind;
  s.rotation = rng.uniform(0, 1) < 0.25 ? Eigen::Matrix3d::Identity() : rng.rotation();
  s.centre = Eigen::Vector3d(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0, 3));
  if (kind == Kind::Box) s.half_extents = Eigen::Vector3d(rng.uniform(0.02, 1.5), rng.uniform(0.02, 1.5), rng.uniform(0.02, 1.5));
  s.radius = kind == Kind::Capsule ? rng.uniform(0.005, 0.3) : rng.uniform(0.05, 0.5);
  s.half_length = kind == Kind::Capsule && rng.uniform(0, 1) < 0.1 ? 0.0 : rng.uniform(0.02, 2.5);
  return s;
}

// This file's own geometry of the shapes, written apart from convex_gjk.hpp.
// Signed distance of a point (negative inside).
double signed_distance(const ConvexPrimitive& s, const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p = s.rotation.transpose() * (p_W - s.centre);
  if (s.kind == Kind::Box) {
    const Eigen::Vector3d q = p.cwiseAbs() - s.half_extents;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  }
  if (s.kind == Kind::Capsule) {
    const double z = std::clamp(p.z(), -s.half_length, s.half_length);
    return (p - Eigen::Vector3d(0, 0, z)).norm() - s.radius;
  }
  const double radial = std::hypot(p.x(), p.y()) - s.radius, axial = std::abs(p.z()) - s.half_length;
  return std::hypot(std::max(radial, 0.0), std::max(axial, 0.0)) + std::min(std::max(radial, axial), 0.0);
}
// Support function h(u) = max over the shape of u . x.
double support_value(const ConvexPrimitive& s, const Eigen::Vector3d& u_W) {
  const Eigen::Vector3d u = s.rotation.transpose() * u_W;
  const double base = s.centre.dot(u_W);
  if (s.kind == Kind::Box) return base + s.half_extents.dot(u.cwiseAbs());
  if (s.kind == Kind::Capsule) return base + s.half_length * std::abs(u.z()) + s.radius * u.norm();
  return base + s.half_length * std::abs(u.z()) + s.radius * std::hypot(u.x(), u.y());
}

// A point of the shape's surface and a unit outward normal there (one of the normal cone at an
// edge, rim or vertex), both in W, drawn over every kind of feature.
void surface_point(const ConvexPrimitive& s, Rng& rng, Eigen::Vector3d& p_W, Eigen::Vector3d& n_W) {
  Eigen::Vector3d p, n;
  const double pick = rng.uniform(0, 1);
  if (s.kind == Kind::Box) {
    // Face (0 fixed coordinates free), edge or vertex: each coordinate at +-e or free.
    const int fixed = pick < 0.4 ? 1 : pick < 0.75 ? 2 : 3;
    Eigen::Vector3d sign = Eigen::Vector3d::Zero();
    int axes[3] = {0, 1, 2};
    std::shuffle(axes, axes + 3, rng.engine);
    for (int i = 0; i < fixed; ++i) sign[axes[i]] = rng.uniform(0, 1) < 0.5 ? -1.0 : 1.0;
    n = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) {
      if (sign[i] != 0.0) {
        p[i] = sign[i] * s.half_extents[i];
        n[i] = sign[i] * rng.uniform(0.01, 1.0);
      } else {
        p[i] = rng.uniform(-s.half_extents[i], s.half_extents[i]);
      }
    }
  } else {
    const double a = rng.uniform(0, 2 * kPi);
    const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0.0);
    const double end = rng.uniform(0, 1) < 0.5 ? -1.0 : 1.0;
    if (s.kind == Kind::Capsule) {  // a point of the axis segment grown along any outward normal
      const double t = pick < 0.5 ? rng.uniform(-s.half_length, s.half_length) : end * s.half_length;
      n = pick < 0.5 ? radial : Eigen::Vector3d(radial * std::cos(rng.uniform(0, 0.5 * kPi)));
      if (pick >= 0.5) n.z() = end * std::sqrt(std::max(0.0, 1.0 - n.squaredNorm()));
      n.normalize();
      p = Eigen::Vector3d(0, 0, t) + s.radius * n;
    } else if (pick < 0.35) {  // rim: any normal between the side's and the cap's
      p = s.radius * radial + Eigen::Vector3d(0, 0, end * s.half_length);
      const double b = rng.uniform(0, 1) < 0.2 ? rng.uniform(0, 1e-6) : rng.uniform(0, 0.5 * kPi);
      n = std::cos(b) * radial + Eigen::Vector3d(0, 0, end * std::sin(b));
    } else if (pick < 0.7) {  // side
      p = s.radius * radial + Eigen::Vector3d(0, 0, rng.uniform(-s.half_length, s.half_length));
      n = radial;
    } else {  // cap disc
      p = std::sqrt(rng.uniform(0, 1)) * s.radius * radial + Eigen::Vector3d(0, 0, end * s.half_length);
      n = Eigen::Vector3d(0, 0, end);
    }
  }
  p_W = s.centre + s.rotation * p;
  n_W = (s.rotation * n).normalized();
}

struct Case {
  ConvexPrimitive a, b;
  double truth = -1.0;  // known by construction, else -1
};

// B placed against A with the gap along a normal of A's (see the file's comment).
Case constructed(Kind ka, Kind kb, Rng& rng) {
  Case c{random_shape(ka, rng), random_shape(kb, rng), 0.0};
  Eigen::Vector3d p, n, q, m;
  surface_point(c.a, rng, p, n);
  surface_point(c.b, rng, q, m);
  const double draw = rng.uniform(0, 1);
  c.truth = draw < 0.3 ? rng.uniform(1e-7, 1e-5) : draw < 0.4 ? 1e-6 : rng.uniform(1e-4, 1.0);
  // Turn B so that m becomes -n, then twist it about n: small twists for nearly parallel axes.
  const double twist = rng.uniform(0, 1) < 0.3 ? rng.uniform(-1e-5, 1e-5) : rng.uniform(-kPi, kPi);
  // (Through a vector halfway, or at right angles when m is nearly n: FromTwoVectors loses
  // half the digits near 180 degrees.)
  const Eigen::Vector3d k = (m - n).norm() > 0.5 ? Eigen::Vector3d((m - n).normalized()) : m.unitOrthogonal();
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(twist, n).toRotationMatrix() *
                               Eigen::Quaterniond::FromTwoVectors(k, -n).toRotationMatrix() *
                               Eigen::Quaterniond::FromTwoVectors(m, k).toRotationMatrix();
  c.b.rotation = turn * c.b.rotation;
  c.b.centre = p + c.truth * n + turn * (c.b.centre - q);
  return c;
}

fcl::CollisionObjectd fcl_object(const ConvexPrimitive& s) {
  std::shared_ptr<fcl::CollisionGeometryd> g;
  if (s.kind == Kind::Box) g = std::make_shared<fcl::Boxd>(2.0 * s.half_extents);
  else if (s.kind == Kind::Capsule) g = std::make_shared<fcl::Capsuled>(s.radius, 2.0 * s.half_length);
  else g = std::make_shared<fcl::Cylinderd>(s.radius, 2.0 * s.half_length);
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = s.rotation;
  X.translation() = s.centre;
  return fcl::CollisionObjectd(g, X);
}

// Random poses: near each other (B's centre within reach of A's), disjoint by FCL's collide.
Case random_pose(Kind ka, Kind kb, Rng& rng) {
  for (;;) {
    Case c{random_shape(ka, rng), random_shape(kb, rng), -1.0};
    if (rng.uniform(0, 1) < 0.3) {  // tilted just off parallel to A
      const Eigen::Vector3d axis = rng.unit().cross(c.a.rotation.col(2)).normalized();
      c.b.rotation = Eigen::AngleAxisd(rng.uniform(-1e-3, 1e-3), axis).toRotationMatrix() * c.a.rotation;
    }
    c.b.centre = c.a.centre + rng.uniform(0.1, 3.0) * rng.unit();
    fcl::CollisionObjectd oa = fcl_object(c.a), ob = fcl_object(c.b);
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    if (fcl::collide(&oa, &ob, request, result) == 0) return c;
  }
}

struct Tally {
  int cases = 0, certified = 0;
  double worst_error = 0.0, worst_above = -1.0, worst_surface = 0.0, worst_points = 0.0, worst_bracket = 0.0;
  double worst_above_fcl = -1.0, fcl_above_bracket = 0.0;
  long iterations = 0;
  int max_iterations = 0;
};

void check(const Case& c, Tally& t, bool against_fcl) {
  ++t.cases;
  ConvexSeparation s;
  if (!convex_separation(c.a, c.b, 1e-10, kTol, s)) return;  // refused: the checker asks FCL instead
  ++t.certified;
  t.iterations += s.iterations;
  t.max_iterations = std::max(t.max_iterations, s.iterations);
  t.worst_surface = std::max({t.worst_surface, std::abs(signed_distance(c.a, s.point_a)), std::abs(signed_distance(c.b, s.point_b))});
  t.worst_points = std::max(t.worst_points, std::abs((s.point_a - s.point_b).norm() - s.distance));
  if (c.truth >= 0.0) {
    t.worst_error = std::max(t.worst_error, std::abs(s.distance - c.truth));
    t.worst_above = std::max(t.worst_above, s.distance - c.truth);
  }
  // The independent bracket: truth in [lower, |p_a - p_b|] (points in the shapes, checked above).
  // Along GJK's final direction: any unit n gives a valid bound, the certificate is this file's.
  const double lower = -support_value(c.a, s.normal) - support_value(c.b, -s.normal);
  t.worst_bracket = std::max(t.worst_bracket, s.distance - lower);
  if (against_fcl) {
    fcl::CollisionObjectd oa = fcl_object(c.a), ob = fcl_object(c.b);
    fcl::DistanceRequestd request;
    request.enable_nearest_points = true;
    request.gjk_solver_type = fcl::GST_LIBCCD;
    request.distance_tolerance = 1e-12;
    fcl::DistanceResultd result;
    fcl::distance(&oa, &ob, request, result);
    t.worst_above_fcl = std::max(t.worst_above_fcl, s.distance - result.min_distance);
    t.fcl_above_bracket = std::max(t.fcl_above_bracket, result.min_distance - lower);
  }
}

std::string name(Kind k) { return k == Kind::Box ? "box" : k == Kind::Capsule ? "capsule" : "cylinder"; }

void run_pair(Kind ka, Kind kb, unsigned seed) {
  Rng rng(seed);
  Tally made, drawn;
  for (int i = 0; i < 10000; ++i) check(constructed(ka, kb, rng), made, false);
  for (int i = 0; i < 10000; ++i) check(random_pose(ka, kb, rng), drawn, true);
  for (const Tally* t : {&made, &drawn}) {
    SCOPED_TRACE(name(ka) + "-" + name(kb) + (t == &made ? " constructed" : " random poses"));
    // Refusals go to FCL in the checker; they must stay rare to be worth it.
    EXPECT_GE(t->certified, t->cases * (t == &made ? 90 : 99) / 100);
    EXPECT_LE(t->worst_surface, kTol);
    EXPECT_LE(t->worst_points, 1e-12);
    EXPECT_LE(t->worst_bracket, kTol);
  }
  // The closing step is what makes curved pairs cheap: without it (or with a wrong Newton
  // step, which the certificate refuses) GJK takes 13-20 supports here instead of 6-9.
  if (ka == Kind::Cylinder || kb == Kind::Cylinder) {
    EXPECT_LE(double(drawn.iterations) / std::max(drawn.certified, 1), 11.0);
  }
  EXPECT_LE(made.worst_error, kTol);
  EXPECT_LE(made.worst_above, kTol);
  EXPECT_LE(drawn.worst_above_fcl, kTol);
  std::printf("%s-%s: constructed %d/%d certified, error %.2g (above %.2g), surface %.2g, bracket %.2g, "
              "iterations mean %.1f max %d; random %d/%d, bracket %.2g, above FCL(1e-12) %.2g, FCL above bracket %.2g, "
              "iterations mean %.1f max %d\n",
              name(ka).c_str(), name(kb).c_str(), made.certified, made.cases, made.worst_error, made.worst_above,
              made.worst_surface, made.worst_bracket, double(made.iterations) / std::max(made.certified, 1), made.max_iterations,
              drawn.certified, drawn.cases, drawn.worst_bracket, drawn.worst_above_fcl, drawn.fcl_above_bracket,
              double(drawn.iterations) / std::max(drawn.certified, 1), drawn.max_iterations);
}

TEST(ConvexGjk, CylinderCylinder) { run_pair(Kind::Cylinder, Kind::Cylinder, 1); }
TEST(ConvexGjk, CylinderBox) { run_pair(Kind::Cylinder, Kind::Box, 2); }
TEST(ConvexGjk, BoxCylinder) { run_pair(Kind::Box, Kind::Cylinder, 3); }
TEST(ConvexGjk, BoxBox) { run_pair(Kind::Box, Kind::Box, 4); }
TEST(ConvexGjk, CylinderCapsule) { run_pair(Kind::Cylinder, Kind::Capsule, 5); }
TEST(ConvexGjk, CapsuleCylinder) { run_pair(Kind::Capsule, Kind::Cylinder, 6); }
TEST(ConvexGjk, BoxCapsule) { run_pair(Kind::Box, Kind::Capsule, 7); }
TEST(ConvexGjk, CapsuleBox) { run_pair(Kind::Capsule, Kind::Box, 8); }

}  // namespace
}  // namespace amflat::detail
