// GJK distance on exact support maps (internal): one implementation, used by the map search
// (cylinders and boxes against voxel boxes, occupancy_box_tree.cpp) and by the checker's
// primitive pairs that FCL would send to libccd's GJK (cylinder, box and capsule against each
// other, capsule-capsule excepted: FCL solves that one in closed form).
//
// The support maps are exact (no margins), so every simplex point is a convex combination of
// points of the sets: |v| is always attained by a pair of points (an upper bound), and each
// support w along -v gives the lower bound v . w / |v|. GJK stops when the two are within the
// tolerance, so the distance it reports is never more than the tolerance above the true one.
// It also reports the gap it reached: a stop for rounding (a repeated support, no progress)
// or at the iteration cap says so in the gap, and callers can refuse the result.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <utility>

namespace amflat::detail {

// The closest point to the origin of the simplex w[0..n) (1 to 4 points), as weights; the
// simplex is reduced to the points with nonzero weight. False: the origin is inside the
// tetrahedron (an overlap).
struct Simplex {
  std::array<Eigen::Vector3d, 4> w, a, b;  // w = a - b: points of the Minkowski difference and their supports
  std::array<double, 4> lambda{};
  int n = 0;

  void keep(std::initializer_list<std::pair<int, double>> points) {
    std::array<Eigen::Vector3d, 3> w2, a2, b2;  // the kept ones first: their indices are in any order
    int m = 0;
    for (const auto& [i, l] : points) {
      const auto u = static_cast<std::size_t>(i), v = static_cast<std::size_t>(m);
      w2[v] = w[u];
      a2[v] = a[u];
      b2[v] = b[u];
      lambda[v] = l;
      ++m;
    }
    for (std::size_t v = 0; v < static_cast<std::size_t>(m); ++v) {
      w[v] = w2[v];
      a[v] = a2[v];
      b[v] = b2[v];
    }
    n = m;
  }
  // Ericson's closest point of a triangle (Real-Time Collision Detection, 5.1.5) to the origin,
  // over the indices i, j, k; the weights of the feature it lies on.
  static double triangle(const Eigen::Vector3d& pa, const Eigen::Vector3d& pb, const Eigen::Vector3d& pc,
                         std::array<double, 3>& l) {
    const Eigen::Vector3d ab = pb - pa, ac = pc - pa;
    auto point = [&] { return (l[0] * pa + l[1] * pb + l[2] * pc).squaredNorm(); };
    const double d1 = -ab.dot(pa), d2 = -ac.dot(pa);
    if (d1 <= 0.0 && d2 <= 0.0) return l = {1.0, 0.0, 0.0}, point();
    const double d3 = -ab.dot(pb), d4 = -ac.dot(pb);
    if (d3 >= 0.0 && d4 <= d3) return l = {0.0, 1.0, 0.0}, point();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
      const double v = d1 / (d1 - d3);
      return l = {1.0 - v, v, 0.0}, point();
    }
    const double d5 = -ab.dot(pc), d6 = -ac.dot(pc);
    if (d6 >= 0.0 && d5 <= d6) return l = {0.0, 0.0, 1.0}, point();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
      const double v = d2 / (d2 - d6);
      return l = {1.0 - v, 0.0, v}, point();
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
      const double v = (d4 - d3) / ((d4 - d3) + (d5 - d6));
      return l = {0.0, 1.0 - v, v}, point();
    }
    const double denom = 1.0 / (va + vb + vc);
    const double v = vb * denom, u = vc * denom;
    return l = {1.0 - v - u, v, u}, point();
  }
  void reduce_triangle(int i, int j, int k) {
    std::array<double, 3> l{};
    triangle(w[static_cast<std::size_t>(i)], w[static_cast<std::size_t>(j)], w[static_cast<std::size_t>(k)], l);
    reduce({i, j, k}, l);
  }
  void reduce(std::array<int, 3> idx, const std::array<double, 3>& l) {
    std::array<std::pair<int, double>, 3> kept{};
    int m = 0;
    for (int t = 0; t < 3; ++t)
      if (l[static_cast<std::size_t>(t)] > 0.0) kept[static_cast<std::size_t>(m++)] = {idx[static_cast<std::size_t>(t)], l[static_cast<std::size_t>(t)]};
    if (m == 1) keep({kept[0]});
    else if (m == 2) keep({kept[0], kept[1]});
    else keep({kept[0], kept[1], kept[2]});
  }
  bool solve() {
    if (n == 1) {
      lambda[0] = 1.0;
      return true;
    }
    if (n == 2) {
      const Eigen::Vector3d d = w[1] - w[0];
      const double dd = d.squaredNorm(), t = dd > 0.0 ? -w[0].dot(d) / dd : 0.0;
      if (t <= 0.0) keep({{0, 1.0}});
      else if (t >= 1.0) keep({{1, 1.0}});
      else keep({{0, 1.0 - t}, {1, t}});
      return true;
    }
    if (n == 3) {
      reduce_triangle(0, 1, 2);
      return true;
    }
    // A tetrahedron: the nearest of the faces that have the origin beyond them.
    static constexpr int faces[4][4] = {{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}};
    const double volume = (w[1] - w[0]).cross(w[2] - w[0]).dot(w[3] - w[0]);
    const bool flat = std::abs(volume) <= 1e-14 * (w[1] - w[0]).norm() * (w[2] - w[0]).norm() * (w[3] - w[0]).norm();
    double best = std::numeric_limits<double>::infinity();
    int best_face = -1;
    std::array<double, 3> best_l{};
    for (int f = 0; f < 4; ++f) {
      const auto& [i, j, k, o] = faces[f];
      const Eigen::Vector3d& p = w[static_cast<std::size_t>(i)];
      const Eigen::Vector3d normal = (w[static_cast<std::size_t>(j)] - p).cross(w[static_cast<std::size_t>(k)] - p);
      const double origin_side = -p.dot(normal), other_side = (w[static_cast<std::size_t>(o)] - p).dot(normal);
      if (!flat && origin_side * other_side >= 0.0) continue;  // the origin is on the inner side of this face
      std::array<double, 3> l{};
      const double d = triangle(p, w[static_cast<std::size_t>(j)], w[static_cast<std::size_t>(k)], l);
      if (d < best) {
        best = d;
        best_face = f;
        best_l = l;
      }
    }
    if (best_face < 0) return false;
    const auto& face = faces[best_face];
    reduce({face[0], face[1], face[2]}, best_l);
    return true;
  }
  Eigen::Vector3d point(const std::array<Eigen::Vector3d, 4>& p) const {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) sum += lambda[static_cast<std::size_t>(i)] * p[static_cast<std::size_t>(i)];
    return sum;
  }
};

struct GjkResult {
  bool overlap = false;
  double distance = 0.0;
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero(), point_b = Eigen::Vector3d::Zero();
  // distance minus the best lower bound met (>= 0 up to rounding; infinity when none was):
  // the most the distance can overstate the true one.
  double gap = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit: the direction v/|v| of that lower bound (from B to A)
  int iterations = 0;  // supports taken
};

// GJK distance of convex sets A and B given by support maps (the point of the set farthest
// along a direction), as a state that can be run on to a finer tolerance: from the direction v
// (a guess of a - b for the nearest points; any nonzero vector), run() stops when the distance's
// upper bound |v| is within `tolerance` of its lower bound v . w / |v|, or for good (`ended`: an
// overlap, a stop for rounding, the iteration cap).
struct Gjk {
  Simplex s;
  GjkResult out;
  Eigen::Vector3d v;
  double best = std::numeric_limits<double>::infinity();
  double lower = -std::numeric_limits<double>::infinity();
  bool ended = false;

  explicit Gjk(const Eigen::Vector3d& v0) : v(v0.squaredNorm() == 0.0 ? Eigen::Vector3d::UnitX() : v0) {}

  template <class SupportA, class SupportB>
  const GjkResult& run(const SupportA& support_a, const SupportB& support_b, double tolerance) {
    while (!ended) {
      if (out.iterations >= 128) {
        ended = true;
        break;
      }
      const Eigen::Vector3d pa = support_a(-v), pb = support_b(v), w = pa - pb;
      ++out.iterations;
      const double vv = v.squaredNorm(), vw = v.dot(w);
      if (s.n > 0) {
        if (vw / std::sqrt(vv) > lower) {
          lower = vw / std::sqrt(vv);
          out.normal = v / std::sqrt(vv);
        }
        out.gap = out.distance - lower;
        if (vv - vw <= tolerance * std::sqrt(vv)) break;
      }
      bool repeated = false;
      for (int i = 0; i < s.n; ++i) repeated = repeated || s.w[static_cast<std::size_t>(i)] == w;
      if (repeated) {
        ended = true;
        break;
      }
      const Simplex before = s;
      const auto m = static_cast<std::size_t>(s.n);
      s.w[m] = w;
      s.a[m] = pa;
      s.b[m] = pb;
      ++s.n;
      if (!s.solve()) {
        out.overlap = ended = true;
        break;
      }
      const Eigen::Vector3d next = s.point(s.w);
      const double now = next.squaredNorm();
      if (now >= best) {  // no progress: rounding
        s = before;
        ended = true;
        break;
      }
      v = next;
      best = now;
      out.point_a = s.point(s.a);
      out.point_b = s.point(s.b);
      out.distance = std::sqrt(best);
      out.gap = out.distance - lower;
      if (now <= 1e-24) {  // touching, to rounding
        out.overlap = ended = true;
        break;
      }
    }
    return out;
  }
};

// GJK run once to the tolerance (see Gjk).
template <class SupportA, class SupportB>
GjkResult gjk(const SupportA& support_a, const SupportB& support_b, const Eigen::Vector3d& v, double tolerance) {
  Gjk g(v);
  return g.run(support_a, support_b, tolerance);
}

// Exact support maps: the point of the shape farthest along u.
// A cylinder (centre, unit axis, half length, radius).
inline Eigen::Vector3d cylinder_support(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double half_length,
                                        double radius, const Eigen::Vector3d& u) {
  const double along = u.dot(axis);
  Eigen::Vector3d radial = u - along * axis;
  // Nearly along the axis the difference is rounding in any direction: projected again it is
  // at least perpendicular (a rim point; all are nearly as far along u), and below 1e-12
  // of u it is none (the cap's centre).
  radial -= radial.dot(axis) * axis;
  const double r = radial.norm();
  return centre + (along >= 0.0 ? half_length : -half_length) * axis +
         (r > 1e-12 * u.norm() ? Eigen::Vector3d(radial * (radius / r)) : Eigen::Vector3d::Zero());
}

// A box (centre, rotation to W, half extents).
inline Eigen::Vector3d box_support(const Eigen::Vector3d& centre, const Eigen::Matrix3d& rotation,
                                   const Eigen::Vector3d& half_extents, const Eigen::Vector3d& u) {
  const Eigen::Vector3d local = rotation.transpose() * u;
  return centre + rotation * Eigen::Vector3d(local.x() >= 0.0 ? half_extents.x() : -half_extents.x(),
                                             local.y() >= 0.0 ? half_extents.y() : -half_extents.y(),
                                             local.z() >= 0.0 ? half_extents.z() : -half_extents.z());
}

// A convex primitive in W: a cylinder or a box, or a capsule (its axis segment grown by radius:
// GJK runs on the segment and the radius is taken off after, which is exact).
struct ConvexPrimitive {
  enum class Kind { Cylinder, Box, Capsule } kind = Kind::Box;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // the axis is its z column
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // Box
  double half_length = 0.0, radius = 0.0;                  // Cylinder, Capsule

  // The support of the core GJK runs on (a capsule's segment).
  Eigen::Vector3d support(const Eigen::Vector3d& u) const {
    switch (kind) {
      case Kind::Cylinder: return cylinder_support(centre, rotation.col(2), half_length, radius, u);
      case Kind::Box: return box_support(centre, rotation, half_extents, u);
      case Kind::Capsule: break;
    }
    const Eigen::Vector3d axis = rotation.col(2);
    return centre + (u.dot(axis) >= 0.0 ? half_length : -half_length) * axis;
  }
  double grown() const { return kind == Kind::Capsule ? radius : 0.0; }
};

// The closing step for curved shapes: GJK converges only linearly where a nearest point lies on
// a curved piece (a cylinder's rim or side: the simplex's error halves per step, ~30 steps from
// 0.1 m to 1e-10 m), so it is run to a coarse gap, the smooth pieces of the boundaries that hold
// its nearest points are named, and the distance between those two pieces is minimized by
// Newton's method in their parameters (at most 4: a rim's angle, a side's angle and height, a
// face's or a cap's two coordinates, an edge's or a segment's one). The result is used only if
// both points lie in their shapes and GJK's own lower bound along their difference certifies it.
constexpr double kCoarse = 1e-3;     // m: GJK's gap before the closing step
constexpr double kPieceEps = 1e-3;   // m: a point this near a piece's edge is on the edge

struct Piece {
  enum class Type { Point, Line, Plane, Circle, Side } type = Type::Point;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), u = Eigen::Vector3d::Zero(), e1 = Eigen::Vector3d::Zero(),
                  e2 = Eigen::Vector3d::Zero();
  double radius = 0.0;
  Eigen::Vector2d x = Eigen::Vector2d::Zero();  // the parameters (Line: t; Plane: x, y; Circle: angle; Side: angle, t)
  int k() const { return type == Type::Point ? 0 : type == Type::Line || type == Type::Circle ? 1 : 2; }
  Eigen::Vector3d point() const {
    switch (type) {
      case Type::Point: return origin;
      case Type::Line: return origin + x[0] * u;
      case Type::Plane: return origin + x[0] * e1 + x[1] * e2;
      case Type::Circle: return origin + radius * (std::cos(x[0]) * e1 + std::sin(x[0]) * e2);
      case Type::Side: break;
    }
    return origin + x[1] * u + radius * (std::cos(x[0]) * e1 + std::sin(x[0]) * e2);
  }
  // The first derivatives (columns), and the second derivative along the angle (the only one).
  void derivatives(Eigen::Matrix<double, 3, 2>& J, Eigen::Vector3d& angle2) const {
    J.setZero();
    angle2.setZero();
    if (type == Type::Line) J.col(0) = u;
    if (type == Type::Plane) J << e1, e2;
    if (type == Type::Circle || type == Type::Side) {
      const double c = std::cos(x[0]), s = std::sin(x[0]);
      J.col(0) = radius * (c * e2 - s * e1);
      angle2 = -radius * (c * e1 + s * e2);
      if (type == Type::Side) J.col(1) = u;
    }
  }
};

// The piece of p's boundary that holds the point q (on its core: a capsule's segment), within
// eps; its local frame is p's. rim: a cylinder's rim whatever q (a coarse GJK point can lie
// well inside a chord of the rim).
inline Piece piece_at(const ConvexPrimitive& p, const Eigen::Vector3d& q, double eps, bool rim_only = false) {
  const Eigen::Vector3d l = p.rotation.transpose() * (q - p.centre);
  const Eigen::Vector3d ex = p.rotation.col(0), ey = p.rotation.col(1), ez = p.rotation.col(2);
  Piece f;
  if (p.kind == ConvexPrimitive::Kind::Capsule) {
    const bool end = std::abs(l.z()) >= p.half_length - eps;
    f.type = end ? Piece::Type::Point : Piece::Type::Line;
    f.origin = end ? Eigen::Vector3d(p.centre + (l.z() >= 0.0 ? p.half_length : -p.half_length) * ez) : p.centre;
    f.u = ez;
    f.x[0] = l.z();
    return f;
  }
  if (p.kind == ConvexPrimitive::Kind::Box) {
    int free[3], n = 0;
    f.origin = p.centre;
    for (int i = 0; i < 3; ++i) {
      const double e = p.half_extents[i];
      if (std::abs(l[i]) >= e - eps) f.origin += (l[i] >= 0.0 ? e : -e) * p.rotation.col(i);
      else free[n++] = i;
    }
    if (n == 0) f.type = Piece::Type::Point;
    else if (n == 1) {
      f.type = Piece::Type::Line;
      f.u = p.rotation.col(free[0]);
      f.x[0] = l[free[0]];
    } else if (n == 2) {
      f.type = Piece::Type::Plane;
      f.e1 = p.rotation.col(free[0]);
      f.e2 = p.rotation.col(free[1]);
      f.x = Eigen::Vector2d(l[free[0]], l[free[1]]);
    } else {
      f.type = Piece::Type::Point;  // inside: nothing to refine
      f.origin = q;
    }
    return f;
  }
  const double rho = std::hypot(l.x(), l.y());
  const bool rim = rim_only || rho >= p.radius - eps, cap = rim_only || std::abs(l.z()) >= p.half_length - eps;
  const double end = l.z() >= 0.0 ? p.half_length : -p.half_length;
  f.e1 = ex;
  f.e2 = ey;
  f.u = ez;
  f.radius = p.radius;
  if (rim && cap) {
    f.type = Piece::Type::Circle;
    f.origin = p.centre + end * ez;
    f.x[0] = std::atan2(l.y(), l.x());
  } else if (rim) {
    f.type = Piece::Type::Side;
    f.origin = p.centre;
    f.x = Eigen::Vector2d(std::atan2(l.y(), l.x()), l.z());
  } else if (cap) {
    f.type = Piece::Type::Plane;
    f.origin = p.centre + end * ez;
    f.x = Eigen::Vector2d(l.x(), l.y());
  } else {
    f.type = Piece::Type::Point;
    f.origin = q;
  }
  return f;
}

// Whether q (a point of p's core) lies in it, to rounding.
inline bool core_contains(const ConvexPrimitive& p, const Eigen::Vector3d& q) {
  const Eigen::Vector3d l = p.rotation.transpose() * (q - p.centre);
  const double slack = 1e-13;
  if (p.kind == ConvexPrimitive::Kind::Box) return (l.cwiseAbs() - p.half_extents).maxCoeff() <= slack;
  if (p.kind == ConvexPrimitive::Kind::Capsule) return std::hypot(l.x(), l.y()) <= slack && std::abs(l.z()) <= p.half_length + slack;
  return std::hypot(l.x(), l.y()) <= p.radius + slack && std::abs(l.z()) <= p.half_length + slack;
}

// Newton's method on |P_a(x_a) - P_b(x_b)|^2 / 2; false if it fails to settle (an indefinite
// Hessian: the pieces were misnamed, or the minimum is not inside them).
inline bool refine(Piece& fa, Piece& fb) {
  const int ka = fa.k(), kb = fb.k(), k = ka + kb;
  if (k == 0) return true;
  for (int iteration = 0; iteration < 6; ++iteration) {
    const Eigen::Vector3d r = fa.point() - fb.point();
    Eigen::Matrix<double, 3, 2> Ja, Jb;
    Eigen::Vector3d a2, b2;
    fa.derivatives(Ja, a2);
    fb.derivatives(Jb, b2);
    Eigen::Matrix<double, 3, 4> J = Eigen::Matrix<double, 3, 4>::Zero();  // d r / d (x_a, x_b)
    J.leftCols(2) = Ja;
    J.rightCols(2) = -Jb;
    Eigen::Matrix4d H = J.transpose() * J;
    H(0, 0) += r.dot(a2);
    H(2, 2) -= r.dot(b2);
    Eigen::Vector4d g = J.transpose() * r;
    // Only the parameters in use: a's first ka, b's first kb.
    int idx[4], n = 0;
    for (int i = 0; i < ka; ++i) idx[n++] = i;
    for (int i = 0; i < kb; ++i) idx[n++] = 2 + i;
    Eigen::Matrix4d Hs = Eigen::Matrix4d::Identity();
    Eigen::Vector4d gs = Eigen::Vector4d::Zero();
    for (int i = 0; i < n; ++i) {
      gs[i] = g[idx[i]];
      for (int j = 0; j < n; ++j) Hs(i, j) = H(idx[i], idx[j]);
    }
    const Eigen::LLT<Eigen::Matrix4d> llt(Hs);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::Vector4d step = llt.solve(-gs);
    double size = 0.0;
    for (int i = 0; i < n; ++i) {
      if (idx[i] < 2) fa.x[idx[i]] += step[i];
      else fb.x[idx[i] - 2] += step[i];
      size = std::max(size, std::abs(step[i]));
    }
    if (size <= 1e-8) return true;  // converging quadratically: the next step would be below 1e-15
  }
  return true;  // the certificate decides
}

// The separation of two disjoint primitives with the nearest points (W, a's first), GJK run to
// `tolerance`: false when it cannot be certified within `bound` (GJK saw an overlap or
// touching, or stopped with a gap above the bound: near contact, rounding in the direction
// |v| ~ 1e-6 m costs the lower bound ~1e-10 m); the caller then measures the pair another way.
struct ConvexSeparation {
  double distance = 0.0;
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero(), point_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, from A to B: the planes normal to it certify the distance
  int iterations = 0;
};
inline bool convex_separation(const ConvexPrimitive& a, const ConvexPrimitive& b, double tolerance, double bound,
                              ConvexSeparation& out) {
  auto support_a = [&a](const Eigen::Vector3d& u) { return a.support(u); };
  auto support_b = [&b](const Eigen::Vector3d& u) { return b.support(u); };
  const bool curved = a.kind == ConvexPrimitive::Kind::Cylinder || b.kind == ConvexPrimitive::Kind::Cylinder;
  Gjk run(Eigen::Vector3d(a.centre - b.centre));
  GjkResult g = run.run(support_a, support_b, curved ? kCoarse : tolerance);
  if (curved && !g.overlap && g.gap > tolerance) {
    const auto round = [](const Piece& f) { return f.type == Piece::Type::Circle || f.type == Piece::Type::Side; };
    const auto cylinder = [](const ConvexPrimitive& p) { return p.kind == ConvexPrimitive::Kind::Cylinder; };
    // The pieces as named, then (if a cylinder's piece was a cap or a side) with its rim instead.
    for (int attempt = 0; attempt < 2 && !(g.gap <= tolerance); ++attempt) {
      Piece fa = piece_at(a, g.point_a, kPieceEps), fb = piece_at(b, g.point_b, kPieceEps);
      if (attempt == 1) {
        const bool retry_a = cylinder(a) && fa.type != Piece::Type::Circle, retry_b = cylinder(b) && fb.type != Piece::Type::Circle;
        if (!retry_a && !retry_b) break;
        if (retry_a) fa = piece_at(a, g.point_a, kPieceEps, true);
        if (retry_b) fb = piece_at(b, g.point_b, kPieceEps, true);
      }
      // Only a curved piece needs the closing step: on flat ones (a cap, a face, an edge) GJK
      // ends in a few steps, and the minimum is seldom isolated (a singular Newton step).
      bool settled = (round(fa) || round(fb)) && refine(fa, fb);
      const Eigen::Vector3d pa = fa.point(), pb = fb.point(), v = pa - pb;
      const double norm = v.norm();
      settled = settled && norm > 0.0 && core_contains(a, pa) && core_contains(b, pb);
      if (!settled) continue;
      // Certified by the lower bound along v, as in Gjk.
      const double lower = v.dot(support_a(-v) - support_b(v)) / norm;
      ++g.iterations;
      if (lower > g.distance - g.gap) g.normal = v / norm;
      const double best_lower = std::max(lower, g.distance - g.gap);
      if (norm < g.distance) {
        g.distance = norm;
        g.point_a = pa;
        g.point_b = pb;
      }
      g.gap = g.distance - best_lower;
    }
    if (!(g.gap <= tolerance)) {  // GJK on to the end, from where it got
      const int extra = g.iterations - run.out.iterations;  // the certificate's support
      g = run.run(support_a, support_b, tolerance);
      g.iterations += extra;
    }
  }
  out.iterations = g.iterations;
  if (g.overlap) return false;
  if (!(g.gap <= bound)) return false;
  const double ra = a.grown(), rb = b.grown(), d = g.distance - ra - rb;
  if (!(d > 0.0)) return false;
  out.distance = d;
  out.normal = -g.normal;
  out.point_a = g.point_a;
  out.point_b = g.point_b;
  if (ra + rb > 0.0) {
    const Eigen::Vector3d n = (g.point_b - g.point_a) / g.distance;
    out.point_a += ra * n;
    out.point_b -= rb * n;
  }
  return true;
}

}  // namespace amflat::detail
