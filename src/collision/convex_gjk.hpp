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

}  // namespace amflat::detail
