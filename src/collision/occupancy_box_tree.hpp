// Exact separation of a robot part from an occupancy map (internal), by a bounded search over
// the map's voxel boxes instead of FCL's octree traversal (which measures every node box it
// visits with GJK and costs 45-95 us per robot in a 10^6-voxel map).
//
// The occupied cells, on the distance field's grid (the map's resolution and alignment), are
// held in a tree of 4 x 4 x 4 blocks: a level-1 node is a brick of 64 cells (a bit mask of the
// occupied ones), a level-l node a block of 64 level-(l-1) nodes (a mask of the non-empty
// ones); each node keeps the tight box of its occupied cells. Merged OctoMap leaves (edge 2^n
// res) are their cells: the union of boxes, hence the distance, is the same.
//
// A query descends nearest bound first and prunes every node whose box is no nearer than the
// best voxel so far (or the caller's cap). The bound of a node is the part's exact distance to
// the node's box for points, spheres and capsules (closed form below), and a conservative one
// for other shapes (a capsule containing it, its box, a cylinder's end slab); a cell is measured
// exactly, in closed form for the first kind and by FCL's shape-box GJK (as FCL's octree does
// per leaf) for the others. The minimum over the cells is therefore the exact separation from
// the union of the voxel boxes, with its nearest points.
#pragma once

#include "occupancy_distance_field.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace fcl {
template <typename S>
class CollisionObject;
}

namespace amflat::detail {

struct Aabb {
  Eigen::Vector3d lo, hi;
};

// The squared distance from segment a + t (b - a), t in [0, 1], to box, exactly (the squared
// distance is convex and piecewise quadratic in t: minimized on each piece between the
// parameters where the segment crosses a face plane); t_min: a minimizer.
double segment_box_squared(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Aabb& box, double& t_min);
double point_box_squared(const Eigen::Vector3d& p, const Aabb& box);

// A robot part as the map queries see it. Swept: the segment a..b grown by `radius` (a sphere
// when a = b). Cylinder (axis, half_length, radius) and Box (rotation, half_extents): measured
// by GJK on exact support maps. Other: an FCL object, measured per cell by FCL's GJK. In every
// kind the capsule a..b grown by radius contains the shape (a bound).
struct MapShape {
  enum class Kind { Swept, Cylinder, Box, Other } kind = Kind::Swept;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitZ();
  double half_length = 0.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
  const fcl::CollisionObject<double>* object = nullptr;
};

// The shape of an FCL robot object (sphere and capsule: Swept, a capsule with its half length
// along its axis; meshes and the rest: Other).
MapShape map_shape(const fcl::CollisionObject<double>& object);

struct MapNearest {
  bool found = false;     // false: no voxel nearer than the cap
  bool overlap = false;   // the shape overlaps (or touches) a voxel: distance 0
  double distance = 0.0;  // m, >= 0
  Eigen::Vector3d point_part_W = Eigen::Vector3d::Zero(), point_map_W = Eigen::Vector3d::Zero();
};

class OccupancyBoxTree {
 public:
  OccupancyBoxTree(const OccupancyMap& map, const OccupancyDistanceField& field);
  // The separation from the nearest voxel if below cap (exact), else not found; an overlap
  // (found whatever the cap) ends the search. Points: the part's and the map's nearest (for an
  // overlap, a point of the overlapping voxel). Other shapes are measured against a box of edge
  // res made for the query: safe on any thread.
  MapNearest nearest(const MapShape& shape, double cap, bool points) const;
  // Whether the shape overlaps (or touches) a voxel: nearest() with cap 0.
  bool overlaps(const MapShape& shape) const { return nearest(shape, 0.0, false).overlap; }
  std::size_t cells() const { return cells_; }

 private:
  struct Node {
    std::uint64_t mask = 0;  // occupied children (cells for level 1)
    std::int32_t lo[3] = {0, 0, 0}, hi[3] = {-1, -1, -1};  // the tight box, in cells, inclusive
  };
  struct Level {
    Eigen::Vector3i size = Eigen::Vector3i::Zero();
    std::vector<Node> nodes;  // x fastest
  };
  struct Search;

  Aabb cell_box(std::int64_t i, std::int64_t j, std::int64_t k) const;
  Aabb node_box(const Node& n) const;

  double res_ = 0.0;
  Eigen::Vector3d origin_W_ = Eigen::Vector3d::Zero();
  std::vector<Level> levels_;  // [0]: level 1 (bricks) .. back(): one node, the root
  std::size_t cells_ = 0;
};

// The search of a map's FCL object (occupancy_object.hpp), none for any other object.
const OccupancyBoxTree* map_tree(const fcl::CollisionObject<double>& object);

// One tree per map, shared like its distance field; built on first use.
std::shared_ptr<const OccupancyBoxTree> box_tree(const std::shared_ptr<const OccupancyMap>& map);

}  // namespace amflat::detail
