// The map's own exact search (src/collision/occupancy_box_tree), checked piece by piece: the
// closed-form segment-box distance against a ternary search of the convex squared distance,
// and the tree's nearest voxel for spheres, capsules, cylinders and boxes against brute force
// over every occupied voxel box by FCL's shape-box GJK, in a map with merged octree leaves.
#include "amflat/scene/occupancy_map.hpp"
#include "occupancy_box_tree.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <gtest/gtest.h>

#include <random>

namespace amflat::detail {
namespace {

double point_box_distance(const Eigen::Vector3d& p, const OccupiedVoxel& v) {
  return ((p - v.centre_W).cwiseAbs() - Eigen::Vector3d::Constant(0.5 * v.size)).cwiseMax(0.0).norm();
}

double point_map_distance(const Eigen::Vector3d& p, const OccupancyMap& map) {
  double best = std::numeric_limits<double>::infinity();
  for (const OccupiedVoxel& v : map.voxels) best = std::min(best, point_box_distance(p, v));
  return best;
}

TEST(OccupancyBoxTree, SegmentBoxDistanceIsTheMinimumOverTheSegment) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int inside = 0, degenerate = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Eigen::Vector3d c(u(rng), u(rng), u(rng)), h = Eigen::Vector3d::Constant(0.05) + 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseAbs();
    const Aabb box{c - h, c + h};
    Eigen::Vector3d a(2 * u(rng), 2 * u(rng), 2 * u(rng)), b(2 * u(rng), 2 * u(rng), 2 * u(rng));
    if (trial % 10 == 0) b = a;                     // a point
    if (trial % 10 == 1) b = a + Eigen::Vector3d(0.0, 0.0, u(rng));  // parallel to an axis
    if (trial % 10 == 2) b.x() = a.x() = c.x() + h.x();  // in a face plane
    degenerate += a == b;
    double t = -1.0;
    const double ours = segment_box_squared(a, b, box, t);
    ASSERT_GE(t, 0.0);
    ASSERT_LE(t, 1.0);
    ASSERT_NEAR(point_box_squared(a + t * (b - a), box), ours, 1e-15);  // t attains it
    // The squared distance is convex in t: a ternary search finds its minimum independently.
    double lo = 0.0, hi = 1.0;
    auto f = [&](double s) { return point_box_squared(a + s * (b - a), box); };
    for (int i = 0; i < 200; ++i) {
      const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
      (f(m1) <= f(m2) ? hi : lo) = f(m1) <= f(m2) ? m2 : m1;
    }
    const double reference = std::min({f(lo), f(0.0), f(1.0)});
    ASSERT_LE(ours, reference + 1e-14) << trial;
    ASSERT_NEAR(std::sqrt(ours), std::sqrt(reference), 1e-7) << trial;
    inside += ours == 0.0;
  }
  EXPECT_GT(inside, 300);
  EXPECT_GT(degenerate, 1000);
}

// Terrain with a solid block (merged into leaves of 2 and 4 cells) and scattered points.
OccupancyMap test_map(double res) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3000; ++i) {
    const double x = u(rng), y = u(rng);
    points.emplace_back(x, y, 0.2 * std::sin(2.0 * x) * std::cos(3.0 * y));
  }
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 8; ++k) {
        points.emplace_back(0.4 + (i + 0.5) * res, -0.8 + (j + 0.5) * res, 0.8 + (k + 0.5) * res);  // one leaf
        if (i < 4 && j < 4 && k < 4) points.emplace_back(-0.6 + (i + 0.5) * res, 0.2 + (j + 0.5) * res, 1.2 + (k + 0.5) * res);
        if (i < 2 && j < 2 && k < 2) points.emplace_back(-0.2 + (i + 0.5) * res, -0.5 + (j + 0.5) * res, 0.5 + (k + 0.5) * res);
      }
  for (int i = 0; i < 200; ++i) points.emplace_back(u(rng), u(rng), 1.0 + u(rng));
  return voxelize_points(points, res);
}

struct Brute {
  const OccupancyMap& map;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> voxels;
  explicit Brute(const OccupancyMap& m) : map(m) {
    for (const OccupiedVoxel& v : map.voxels) {
      fcl::Transform3d X = fcl::Transform3d::Identity();
      X.translation() = v.centre_W;
      voxels.push_back(std::make_unique<fcl::CollisionObjectd>(std::make_shared<fcl::Boxd>(v.size, v.size, v.size), X));
      voxels.back()->computeAABB();
    }
  }
  // -1 when the shape overlaps a voxel.
  double separation(fcl::CollisionObjectd& shape) const {
    fcl::DistanceRequestd request;
    request.gjk_solver_type = fcl::GST_LIBCCD;
    request.distance_tolerance = 1e-10;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& voxel : voxels) {
      fcl::CollisionRequestd crequest;
      fcl::CollisionResultd cresult;
      if (fcl::collide(&shape, voxel.get(), crequest, cresult) > 0) return -1.0;
      if (shape.getAABB().distance(voxel->getAABB()) >= best) continue;
      fcl::DistanceResultd result;
      fcl::distance(&shape, voxel.get(), request, result);
      best = std::min(best, result.min_distance);
    }
    return best;
  }
};

TEST(OccupancyBoxTree, NearestVoxelAgreesWithBruteForceForEveryShape) {
  constexpr double kRes = 0.05;
  auto map = std::make_shared<const OccupancyMap>(test_map(kRes));
  int merged = 0;
  for (const OccupiedVoxel& v : map->voxels) merged += v.size > 1.5 * kRes;
  ASSERT_GE(merged, 3);  // leaves of 2, 4 and 8 cells
  const auto tree = box_tree(map);
  ASSERT_EQ(tree, box_tree(map));  // built once per map
  const Brute brute(*map);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int overlaps = 0, near = 0, capped = 0;
  for (int trial = 0; trial < 6000; ++trial) {
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    switch (trial % 4) {
      case 0: geometry = std::make_shared<fcl::Sphered>(0.01 + 0.1 * std::abs(u(rng))); break;
      case 1: geometry = std::make_shared<fcl::Capsuled>(0.01 + 0.05 * std::abs(u(rng)), 0.6 * std::abs(u(rng))); break;
      case 2: geometry = std::make_shared<fcl::Cylinderd>(0.05 + 0.25 * std::abs(u(rng)), 0.1); break;
      default: geometry = std::make_shared<fcl::Boxd>(0.3 * std::abs(u(rng)) + 0.01, 0.2, 0.1); break;
    }
    fcl::Transform3d X = fcl::Transform3d::Identity();
    X.linear() = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    // Level (a hovering base: end faces parallel to voxel faces) and slightly tilted shapes.
    if (trial % 12 == 2 || trial % 12 == 3)
      X.linear() = Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    if (trial % 12 == 6 || trial % 12 == 7)
      X.linear() = (Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(1e-3 * u(rng), Eigen::Vector3d::UnitX())).toRotationMatrix();
    X.translation() = Eigen::Vector3d(1.1 * u(rng), 1.1 * u(rng), 0.7 + 0.8 * u(rng));
    fcl::CollisionObjectd object(geometry, X);
    object.computeAABB();
    const double expected = brute.separation(object);
    SCOPED_TRACE("trial " + std::to_string(trial) + ", brute force " + std::to_string(expected));
    const MapShape shape = map_shape(object);
    ASSERT_EQ(shape.kind == MapShape::Kind::Swept, trial % 4 < 2);
    const MapNearest got = tree->nearest(shape, std::numeric_limits<double>::infinity(), true);
    ASSERT_TRUE(got.found);
    ASSERT_EQ(got.overlap, expected < 0.0);
    ASSERT_EQ(tree->overlaps(shape), expected < 0.0);
    if (expected < 0.0) {
      ++overlaps;
      ASSERT_EQ(got.distance, 0.0);
      ASSERT_LT(point_map_distance(got.point_map_W, *map), 1e-7);
      continue;
    }
    near += expected < 0.05;
    ASSERT_NEAR(got.distance, expected, 1e-6);
    // The voxels' centres come from octomap as floats (1e-8 m), the search's cells in doubles.
    ASSERT_LT(point_map_distance(got.point_map_W, *map), 1e-7);
    ASSERT_NEAR((got.point_part_W - got.point_map_W).norm(), got.distance, 1e-6);
    // The part's point is on its surface: as far from the map point as the shape is.
    fcl::CollisionObjectd dot(std::make_shared<fcl::Sphered>(1e-9), fcl::Transform3d(Eigen::Translation3d(got.point_part_W)));
    dot.computeAABB();
    fcl::DistanceRequestd request;
    request.gjk_solver_type = fcl::GST_LIBCCD;
    request.distance_tolerance = 1e-10;
    fcl::DistanceResultd result;
    fcl::distance(&object, &dot, request, result);
    ASSERT_LT(result.min_distance, 1e-6);
    // A cap: the distance below it, nothing at or above.
    const double cap = expected + 0.3 * u(rng);
    const MapNearest below = tree->nearest(shape, cap, false);
    if (std::abs(cap - expected) > 1e-6) {
      ++capped;
      ASSERT_EQ(below.found, expected < cap);
      if (below.found) {
        ASSERT_NEAR(below.distance, expected, 1e-6);
      }
    }
  }
  EXPECT_GT(overlaps, 300);
  EXPECT_GT(near, 200);
  EXPECT_GT(capped, 2000);
}

// A shape the search has no closed form or support map for (here a mesh, as a robot's real
// link shape may be): its bound from its AABB, each cell by FCL's shape-box GJK.
TEST(OccupancyBoxTree, OtherShapesAgreeWithBruteForce) {
  constexpr double kRes = 0.05;
  auto map = std::make_shared<const OccupancyMap>(test_map(kRes));
  const auto tree = box_tree(map);
  const Brute brute(*map);
  auto mesh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();  // a 0.3 x 0.2 x 0.1 m box's surface
  std::vector<Eigen::Vector3d> vertices;
  for (int i = 0; i < 8; ++i) vertices.emplace_back(i & 1 ? 0.15 : -0.15, i & 2 ? 0.1 : -0.1, i & 4 ? 0.05 : -0.05);
  const int faces[12][3] = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                            {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  std::vector<fcl::Triangle> triangles;
  for (const auto& f : faces) triangles.emplace_back(f[0], f[1], f[2]);
  mesh->beginModel();
  mesh->addSubModel(vertices, triangles);
  mesh->endModel();
  mesh->computeLocalAABB();
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int apart = 0;
  for (int trial = 0; trial < 400; ++trial) {
    fcl::Transform3d X = fcl::Transform3d::Identity();
    X.linear() = Eigen::Quaterniond(Eigen::Vector4d(u(rng), u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    X.translation() = Eigen::Vector3d(1.1 * u(rng), 1.1 * u(rng), 0.7 + 0.8 * u(rng));
    fcl::CollisionObjectd object(mesh, X);
    object.computeAABB();
    const MapShape shape = map_shape(object);
    ASSERT_EQ(shape.kind, MapShape::Kind::Other);
    const double expected = brute.separation(object);
    SCOPED_TRACE("trial " + std::to_string(trial) + ", brute force " + std::to_string(expected));
    const MapNearest got = tree->nearest(shape, std::numeric_limits<double>::infinity(), true);
    ASSERT_EQ(got.overlap, expected < 0.0);
    if (expected < 0.0) continue;
    ++apart;
    ASSERT_NEAR(got.distance, expected, 1e-6);
    ASSERT_NEAR((got.point_part_W - got.point_map_W).norm(), got.distance, 1e-6);
    // In W (FCL gives a mesh's nearest points in the objects' own frames).
    ASSERT_LT(point_map_distance(got.point_map_W, *map), 1e-6);
    const Eigen::Vector3d local = X.inverse() * got.point_part_W;
    ASSERT_LT(((local.cwiseAbs() - Eigen::Vector3d(0.15, 0.1, 0.05)).cwiseMax(0.0)).norm(), 1e-6);
    ASSERT_GT((local.cwiseAbs() - Eigen::Vector3d(0.15, 0.1, 0.05)).maxCoeff(), -1e-6);  // on the surface
  }
  EXPECT_GT(apart, 100);
}

// The distance field holds, per cell, the exact distance from its centre to the nearest
// occupied cell's centre (merged leaves as their cells): checked against brute force through
// lower_bound at cell centres, which is that less half a cell's diagonal (or the box bound).
TEST(OccupancyBoxTree, DistanceFieldIsExactAtCellCentres) {
  constexpr double kRes = 0.05;
  auto map = std::make_shared<const OccupancyMap>(test_map(kRes));
  const auto field = distance_field(map);
  std::vector<Eigen::Vector3d> centres;
  for (const OccupiedVoxel& v : map->voxels) {
    const int n = static_cast<int>(std::lround(v.size / kRes));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          centres.push_back(v.centre_W - Eigen::Vector3d::Constant(0.5 * v.size) + (Eigen::Vector3d(i, j, k) + Eigen::Vector3d::Constant(0.5)) * kRes);
  }
  std::mt19937 rng(12);
  int positive = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Eigen::Vector3i cell;
    for (int a = 0; a < 3; ++a) cell[a] = std::uniform_int_distribution<int>(0, field->size()[a] - 1)(rng);
    const Eigen::Vector3d c = field->origin() + (cell.cast<double>() + Eigen::Vector3d::Constant(0.5)) * kRes;
    double e = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& v : centres) e = std::min(e, (c - v).norm());
    const double box = (map->min_W - c).cwiseMax(c - map->max_W).cwiseMax(0.0).norm();
    const double expected = std::max({box, e - 0.5 * std::sqrt(3.0) * kRes, 0.0});
    positive += expected > box + 1e-9;
    ASSERT_NEAR(field->lower_bound(c), expected, 1e-6 * (1.0 + e)) << cell.transpose();
  }
  EXPECT_GT(positive, 2000);  // mostly the field's value, not the box bound
}

TEST(OccupancyBoxTree, AnEmptyMapHasNoVoxelNearAnything) {
  auto map = std::make_shared<const OccupancyMap>(voxelize_points({}, 0.1));
  const auto tree = box_tree(map);
  EXPECT_EQ(tree->cells(), 0u);
  fcl::CollisionObjectd ball(std::make_shared<fcl::Sphered>(0.2));
  ball.computeAABB();
  const MapNearest got = tree->nearest(map_shape(ball), std::numeric_limits<double>::infinity(), true);
  EXPECT_FALSE(got.found);
  EXPECT_FALSE(got.overlap);
}

}  // namespace
}  // namespace amflat::detail
