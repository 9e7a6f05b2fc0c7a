#include "occupancy_box_tree.hpp"
#include "convex_gjk.hpp"
#include "fcl_requests.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <tuple>

namespace amflat::detail {

double point_box_squared(const Eigen::Vector3d& p, const Aabb& box) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double e = std::max({box.lo[i] - p[i], p[i] - box.hi[i], 0.0});
    sum += e * e;
  }
  return sum;
}

double segment_box_squared(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Aabb& box, double& t_min) {
  const Eigen::Vector3d d = b - a;
  // f(t) = |a + t d - box|^2 is convex and C1, f' piecewise linear (it bends where the segment
  // crosses a face plane): the minimizer is an end where f' points outward, else the root of
  // f' found on the piece where it changes sign.
  auto slope = [&](double t) {
    double g = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double x = a[i] + t * d[i];
      g += d[i] * (x < box.lo[i] ? x - box.lo[i] : x > box.hi[i] ? x - box.hi[i] : 0.0);
    }
    return g;
  };
  const double g0 = slope(0.0);
  double t = 0.0;
  if (g0 < 0.0) {
    const double g1 = slope(1.0);
    if (g1 <= 0.0) {
      t = 1.0;
    } else {
      std::array<double, 6> cross{};
      int n = 0;
      for (int i = 0; i < 3; ++i) {
        if (d[i] == 0.0) continue;
        for (const double plane : {box.lo[i], box.hi[i]}) {
          const double s = (plane - a[i]) / d[i];
          if (s > 0.0 && s < 1.0) cross[static_cast<std::size_t>(n++)] = s;
        }
      }
      for (int i = 1; i < n; ++i)  // at most six: insertion sort
        for (int j = i; j > 0 && cross[static_cast<std::size_t>(j - 1)] > cross[static_cast<std::size_t>(j)]; --j)
          std::swap(cross[static_cast<std::size_t>(j - 1)], cross[static_cast<std::size_t>(j)]);
      double t0 = 0.0, s0 = g0, t1 = 1.0, s1 = g1;
      for (int i = 0; i < n; ++i) {
        const double g = slope(cross[static_cast<std::size_t>(i)]);
        if (g >= 0.0) {
          t1 = cross[static_cast<std::size_t>(i)];
          s1 = g;
          break;
        }
        t0 = cross[static_cast<std::size_t>(i)];
        s0 = g;
      }
      t = std::clamp(t0 - s0 * (t1 - t0) / (s1 - s0), t0, t1);
    }
  }
  t_min = t;
  return point_box_squared(a + t * d, box);
}

namespace {

double aabb_gap_squared(const Aabb& x, const Aabb& y) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double e = std::max({y.lo[i] - x.hi[i], x.lo[i] - y.hi[i], 0.0});
    sum += e * e;
  }
  return sum;
}

}  // namespace

MapShape map_shape(const fcl::CollisionObjectd& object) {
  MapShape s;
  const fcl::Transform3d& X = object.getTransform();
  const fcl::CollisionGeometryd& g = *object.collisionGeometry();
  s.centre = X.translation();
  s.rotation = X.linear();
  s.a = s.b = s.centre;
  s.object = &object;
  switch (g.getNodeType()) {
    case fcl::GEOM_SPHERE:
      s.radius = static_cast<const fcl::Sphered&>(g).radius;
      return s;
    case fcl::GEOM_CAPSULE: {
      const auto& c = static_cast<const fcl::Capsuled&>(g);
      s.axis = X.linear().col(2);
      s.half_length = 0.5 * c.lz;
      const Eigen::Vector3d half = s.half_length * s.axis;
      s.a = s.centre - half;
      s.b = s.centre + half;
      s.radius = c.radius;
      return s;
    }
    case fcl::GEOM_CYLINDER: {
      const auto& c = static_cast<const fcl::Cylinderd&>(g);
      s.kind = MapShape::Kind::Cylinder;
      s.axis = X.linear().col(2);
      s.half_length = 0.5 * c.lz;
      s.a = s.centre - s.half_length * s.axis;
      s.b = s.centre + s.half_length * s.axis;
      s.radius = c.radius;
      return s;
    }
    case fcl::GEOM_BOX:
      s.kind = MapShape::Kind::Box;
      s.half_extents = 0.5 * static_cast<const fcl::Boxd&>(g).side;
      s.radius = s.half_extents.norm();
      break;
    default: {
      s.kind = MapShape::Kind::Other;
      const fcl::AABBd& box = object.getAABB();
      s.a = s.b = 0.5 * (box.min_ + box.max_);
      s.radius = 0.5 * (box.max_ - box.min_).norm();  // the AABB's circumsphere
      break;
    }
  }
  return s;
}

struct OccupancyBoxTree::Search {
  const OccupancyBoxTree& tree;
  const MapShape& shape;
  bool points;
  double best;
  MapNearest out;
  double best_squared = best * best;  // kept with best (take())
  std::unique_ptr<fcl::CollisionObjectd> probe = nullptr;  // Other shapes: a cell, made at the first one met
  // The axis a..b, and the shape's own box (its AABB, for the bound of Box and Other shapes).
  Eigen::Vector3d d = shape.b - shape.a;
  double dd = d.squaredNorm();
  Aabb own = shape.kind == MapShape::Kind::Swept || !shape.object
                 ? Aabb{shape.a.cwiseMin(shape.b) - Eigen::Vector3d::Constant(shape.radius),
                        shape.a.cwiseMax(shape.b) + Eigen::Vector3d::Constant(shape.radius)}
                 : Aabb{shape.object->getAABB().min_, shape.object->getAABB().max_};

  // Overlapping boxes are always wanted: an overlap is the answer whatever the cap.
  bool wanted(double lower) const { return lower < best || lower <= 0.0; }
  bool done() const { return out.overlap; }

  // The point of the shape farthest along u (Cylinder, Box).
  Eigen::Vector3d support(const Eigen::Vector3d& u) const {
    if (shape.kind == MapShape::Kind::Cylinder) return cylinder_support(shape.centre, shape.axis, shape.half_length, shape.radius, u);
    return box_support(shape.centre, shape.rotation, shape.half_extents, u);
  }

  // The shape's distance to box: exact for Swept, Cylinder and Box shapes (with the nearest
  // points when wanted), else a lower bound. Cheap bounds first: a box lies in its circumsphere,
  // the shape in the capsule a..b grown by radius and in its own box, a cylinder between its
  // end planes.
  struct Measure {
    double distance = 0.0;
    bool exact = false, overlap = false;
    Eigen::Vector3d point_part = Eigen::Vector3d::Zero(), point_map = Eigen::Vector3d::Zero();
  };
  Measure measure(const Aabb& box, bool with_points) const {
    Measure m;
    if (dd == 0.0 && shape.kind == MapShape::Kind::Swept) {  // a sphere: closed form
      const Eigen::Vector3d q = shape.a.cwiseMax(box.lo).cwiseMin(box.hi);
      const double reach = (q - shape.a).norm();
      m.distance = reach - shape.radius;
      m.exact = true;
      m.overlap = m.distance <= 0.0;
      m.point_map = q;
      m.point_part = m.overlap ? q : Eigen::Vector3d(shape.a + (q - shape.a) * (shape.radius / reach));
      return m;
    }
    // The shape's box against box first (exact for an axis-aligned segment), compared squared.
    const double gap_squared = aabb_gap_squared(own, box);
    if (gap_squared > 0.0 && gap_squared >= best_squared) {  // no nearer than the best
      m.distance = std::sqrt(gap_squared);
      return m;
    }
    const double gap = std::sqrt(gap_squared);
    const Eigen::Vector3d c = 0.5 * (box.lo + box.hi), h = 0.5 * (box.hi - box.lo);
    double t = 0.0;
    m.distance = std::max(gap, std::sqrt(segment_box_squared(shape.a, shape.b, box, t)) - shape.radius);
    if (shape.kind == MapShape::Kind::Swept) {
      m.exact = true;
      m.overlap = m.distance <= 0.0;
      if (with_points || m.overlap) {
        const Eigen::Vector3d p = shape.a + t * d, q = p.cwiseMax(box.lo).cwiseMin(box.hi);
        m.point_map = q;
        m.point_part = m.overlap ? q : Eigen::Vector3d(p + (q - p) * (shape.radius / (q - p).norm()));
      }
      return m;
    }
    if (!wanted(m.distance) || shape.kind != MapShape::Kind::Cylinder) return m;
    // A cylinder is the capsule cut by its end planes: where the capsule's nearest point lies
    // between them, or the box's nearest point to an end plane has its foot on the end disc,
    // that bound is attained by cylinder points: the distance, with no GJK.
    const Eigen::Vector3d p = shape.a + t * d, q = p.cwiseMax(box.lo).cwiseMin(box.hi);
    const double reach = (q - p).norm();
    if (reach > shape.radius) {
      const Eigen::Vector3d x = p + (q - p) * (shape.radius / reach);
      if (std::abs(shape.axis.dot(x - shape.centre)) <= shape.half_length * (1.0 + 1e-12)) {
        m.exact = true;
        m.point_part = x;
        m.point_map = q;
        return m;
      }
    }
    const double side = shape.axis.dot(c - shape.centre) >= 0.0 ? 1.0 : -1.0;
    const double slab = side * shape.axis.dot(c - shape.centre) - shape.axis.cwiseAbs().dot(h) - shape.half_length;
    if (slab > 0.0) {
      Eigen::Vector3d v;  // the box's point nearest to the end plane (nearest the axis where a face is parallel)
      for (int i = 0; i < 3; ++i) {
        const double e = side * shape.axis[i];
        v[i] = e > 1e-12 ? box.lo[i] : e < -1e-12 ? box.hi[i] : std::clamp(shape.centre[i], box.lo[i], box.hi[i]);
      }
      const double height = side * shape.axis.dot(v - shape.centre) - shape.half_length;
      const Eigen::Vector3d foot = v - height * side * shape.axis;
      const Eigen::Vector3d end = shape.centre + side * shape.half_length * shape.axis;
      if (height > 0.0 && (foot - end).squaredNorm() <= shape.radius * shape.radius) {
        m.distance = std::max(m.distance, height);
        m.exact = true;
        m.point_part = foot;
        m.point_map = v;
        return m;
      }
      m.distance = std::max(m.distance, slab);
    }
    return m;
  }

  // The exact distance of a Cylinder or Box shape to box by GJK, from the nearest points' guess.
  Measure convex(const Aabb& box) const {
    const Eigen::Vector3d c = 0.5 * (box.lo + box.hi), h = 0.5 * (box.hi - box.lo);
    double t = 0.0;
    segment_box_squared(shape.a, shape.b, box, t);
    const Eigen::Vector3d p = shape.a + t * d, q = p.cwiseMax(box.lo).cwiseMin(box.hi);
    const GjkResult g = gjk([this](const Eigen::Vector3d& u) { return support(u); },
                            [&c, &h](const Eigen::Vector3d& u) {
                              return Eigen::Vector3d(c.x() + (u.x() >= 0.0 ? h.x() : -h.x()), c.y() + (u.y() >= 0.0 ? h.y() : -h.y()),
                                                     c.z() + (u.z() >= 0.0 ? h.z() : -h.z()));
                            },
                            p == q ? Eigen::Vector3d(shape.centre - c) : Eigen::Vector3d(p - q), 1e-10);
    Measure m;
    m.exact = true;
    m.overlap = g.overlap;
    m.distance = g.overlap ? 0.0 : g.distance;
    m.point_part = g.point_a;
    m.point_map = g.overlap ? Eigen::Vector3d(g.point_a.cwiseMax(box.lo).cwiseMin(box.hi)) : g.point_b;
    return m;
  }

  void take(const Measure& m) {
    best = std::max(m.distance, 0.0);
    best_squared = best * best;
    out.found = true;
    out.overlap = m.overlap;
    out.distance = best;
    out.point_part_W = m.point_part;
    out.point_map_W = m.point_map;
  }

  // A cell whose bound m is wanted, measured exactly.
  void cell(const Aabb& box, const Measure& bound) {
    if (!bound.exact && (shape.kind == MapShape::Kind::Cylinder || shape.kind == MapShape::Kind::Box)) {
      const Measure m = convex(box);
      if (m.overlap || m.distance < best) take(m);
      return;
    }
    const Measure& m = bound;
    if (m.exact) {
      if (!m.overlap && m.distance >= best) return;
      return take(m);
    }
    // Other shapes: FCL's GJK against the probe moved to the cell.
    if (!probe) probe = std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(tree.res_, tree.res_, tree.res_));
    probe->setTransform(fcl::Transform3d(Eigen::Translation3d(0.5 * (box.lo + box.hi))));
    probe->computeAABB();
    if (m.distance <= 0.0) {
      fcl::CollisionRequestd request;
      fcl::CollisionResultd result;
      if (fcl::collide(shape.object, probe.get(), request, result) > 0) {
        Measure hit;
        hit.overlap = true;
        hit.point_part = hit.point_map = shape.centre.cwiseMax(box.lo).cwiseMin(box.hi);
        return take(hit);
      }
    }
    if (!(m.distance < best)) return;
    fcl::DistanceResultd result;
    fcl::distance(shape.object, probe.get(), collision_detail::separation_request(points), result);
    // GJK on a pair that collide() found apart: at most touching, to its tolerance.
    if (result.min_distance < best) {
      Measure g;
      g.distance = result.min_distance;
      g.point_part = result.nearest_points[0];
      g.point_map = result.nearest_points[1];
      take(g);
    }
  }

  void visit(std::size_t level, std::int64_t i, std::int64_t j, std::int64_t k) {
    const Level& here = tree.levels_[level];
    const Node& node = here.nodes[static_cast<std::size_t>((k * here.size.y() + j) * here.size.x() + i)];
    std::array<std::pair<double, int>, 64> order;
    int n = 0;
    for (std::uint64_t mask = node.mask; mask != 0; mask &= mask - 1) {
      const int bit = __builtin_ctzll(mask);
      const std::int64_t ci = 4 * i + (bit & 3), cj = 4 * j + ((bit >> 2) & 3), ck = 4 * k + (bit >> 4);
      if (level == 0) {  // cells: measured in the order met (each only once)
        const Aabb box = tree.cell_box(ci, cj, ck);
        const Measure m = measure(box, points);
        if (wanted(m.distance)) cell(box, m);
        if (done()) return;
        continue;
      }
      const Level& below = tree.levels_[level - 1];
      const Measure m = measure(tree.node_box(below.nodes[static_cast<std::size_t>((ck * below.size.y() + cj) * below.size.x() + ci)]), false);
      if (wanted(m.distance)) order[static_cast<std::size_t>(n++)] = {m.distance, bit};
    }
    std::sort(order.begin(), order.begin() + n, [](const auto& x, const auto& y) { return x.first < y.first; });
    for (int c = 0; c < n && !done(); ++c) {
      const auto [lower, bit] = order[static_cast<std::size_t>(c)];
      if (!wanted(lower)) break;
      visit(level - 1, 4 * i + (bit & 3), 4 * j + ((bit >> 2) & 3), 4 * k + (bit >> 4));
    }
  }

  void run() {
    const Node& root = tree.levels_.back().nodes[0];
    if (root.mask == 0 || !wanted(measure(tree.node_box(root), false).distance)) return;
    visit(tree.levels_.size() - 1, 0, 0, 0);
  }
};

OccupancyBoxTree::OccupancyBoxTree(const OccupancyMap& map, const OccupancyDistanceField& field)
    : res_(field.resolution()), origin_W_(field.origin()) {
  const Eigen::Vector3i grid = field.size();
  Level bricks;
  bricks.size = (grid + Eigen::Vector3i::Constant(3)) / 4;
  bricks.nodes.resize(static_cast<std::size_t>(bricks.size.cast<std::int64_t>().prod()));
  auto grow = [](Node& node, std::int64_t i, std::int64_t j, std::int64_t k, std::int64_t i1, std::int64_t j1, std::int64_t k1) {
    const bool empty = node.hi[0] < node.lo[0];
    const std::int64_t lo[3] = {i, j, k}, hi[3] = {i1, j1, k1};
    for (int a = 0; a < 3; ++a) {
      node.lo[a] = static_cast<std::int32_t>(empty ? lo[a] : std::min<std::int64_t>(node.lo[a], lo[a]));
      node.hi[a] = static_cast<std::int32_t>(empty ? hi[a] : std::max<std::int64_t>(node.hi[a], hi[a]));
    }
  };
  for (const OccupiedVoxel& voxel : map.voxels) {  // the cells as the distance field marks them
    const long n = std::max(1L, std::lround(voxel.size / res_));
    const Eigen::Vector3d corner = (voxel.centre_W - Eigen::Vector3d::Constant(0.5 * voxel.size) - origin_W_) / res_;
    const long i0 = std::lround(corner.x()), j0 = std::lround(corner.y()), k0 = std::lround(corner.z());
    for (long k = k0; k < k0 + n; ++k)
      for (long j = j0; j < j0 + n; ++j)
        for (long i = i0; i < i0 + n; ++i) {
          if (i < 0 || j < 0 || k < 0 || i >= grid.x() || j >= grid.y() || k >= grid.z()) continue;
          Node& brick = bricks.nodes[static_cast<std::size_t>(((k / 4) * bricks.size.y() + j / 4) * bricks.size.x() + i / 4)];
          const std::uint64_t bit = std::uint64_t{1} << ((i & 3) + 4 * (j & 3) + 16 * (k & 3));
          if (brick.mask & bit) continue;
          brick.mask |= bit;
          grow(brick, i, j, k, i, j, k);
          ++cells_;
        }
  }
  levels_.push_back(std::move(bricks));
  while (levels_.back().size != Eigen::Vector3i::Ones()) {
    const Level& below = levels_.back();
    Level up;
    up.size = (below.size + Eigen::Vector3i::Constant(3)) / 4;
    up.nodes.resize(static_cast<std::size_t>(up.size.cast<std::int64_t>().prod()));
    for (std::int64_t k = 0; k < below.size.z(); ++k)
      for (std::int64_t j = 0; j < below.size.y(); ++j)
        for (std::int64_t i = 0; i < below.size.x(); ++i) {
          const Node& child = below.nodes[static_cast<std::size_t>((k * below.size.y() + j) * below.size.x() + i)];
          if (child.mask == 0) continue;
          Node& parent = up.nodes[static_cast<std::size_t>(((k / 4) * up.size.y() + j / 4) * up.size.x() + i / 4)];
          parent.mask |= std::uint64_t{1} << ((i & 3) + 4 * (j & 3) + 16 * (k & 3));
          grow(parent, child.lo[0], child.lo[1], child.lo[2], child.hi[0], child.hi[1], child.hi[2]);
        }
    levels_.push_back(std::move(up));
  }
}

Aabb OccupancyBoxTree::cell_box(std::int64_t i, std::int64_t j, std::int64_t k) const {
  const Eigen::Vector3d lo = origin_W_ + Eigen::Vector3d(double(i), double(j), double(k)) * res_;
  return {lo, lo + Eigen::Vector3d::Constant(res_)};
}

Aabb OccupancyBoxTree::node_box(const Node& n) const {
  return {origin_W_ + Eigen::Vector3d(double(n.lo[0]), double(n.lo[1]), double(n.lo[2])) * res_,
          origin_W_ + Eigen::Vector3d(double(n.hi[0] + 1), double(n.hi[1] + 1), double(n.hi[2] + 1)) * res_};
}

MapNearest OccupancyBoxTree::nearest(const MapShape& shape, double cap, bool points) const {
  Search search{*this, shape, points, cap, {}};
  search.run();
  return search.out;
}

const OccupancyBoxTree* map_tree(const fcl::CollisionObjectd& object) {
  if (object.getObjectType() != fcl::OT_OCTREE) return nullptr;
  return static_cast<const OccupancyBoxTree*>(object.collisionGeometry()->getUserData());
}

std::shared_ptr<const OccupancyBoxTree> box_tree(const std::shared_ptr<const OccupancyMap>& map) {
  static std::mutex mutex;
  static std::vector<std::pair<std::weak_ptr<const OccupancyMap>, std::shared_ptr<const OccupancyBoxTree>>> cache;
  const std::shared_ptr<const OccupancyDistanceField> field = distance_field(map);  // its grid
  const std::lock_guard<std::mutex> lock(mutex);
  cache.erase(std::remove_if(cache.begin(), cache.end(), [](const auto& e) { return e.first.expired(); }), cache.end());
  for (const auto& [owner, tree] : cache)
    if (owner.lock() == map) return tree;
  cache.emplace_back(map, std::make_shared<const OccupancyBoxTree>(*map, *field));
  return cache.back().second;
}

}  // namespace amflat::detail
