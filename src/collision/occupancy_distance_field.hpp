// A Euclidean distance field of an occupancy map (internal): a lower bound on the distance from
// any point to the map's occupied voxels, in constant time, so that collision queries can skip
// the exact search (occupancy_box_tree.hpp) for robot parts that are clearly far, or search the
// nearest part first. Its grid is the search tree's.
//
// The grid has the map's resolution and its voxel grid's alignment, and reaches `pad` beyond the
// voxels' bounding box. Each cell holds the exact distance e from its centre to the nearest
// occupied cell centre (Felzenszwalb and Huttenlocher's separable transform). For p in cell c,
//   D(p) >= e(c) - |p - c| - (sqrt(3)/2) res,
// since a voxel's points are within (sqrt(3)/2) res of its centre. The bound errs low by at most
// 2 sqrt(3) res (it is only ever used to prove a part clear); beyond the grid the distance to the
// voxels' bounding box bounds D.
#pragma once

#include "amflat/scene/occupancy_map.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace amflat::detail {

class OccupancyDistanceField {
 public:
  OccupancyDistanceField(const OccupancyMap& map, double pad);
  // m, <= the distance from p_W to the nearest occupied voxel (0 inside one or next to it).
  double lower_bound(const Eigen::Vector3d& p_W) const;
  double resolution() const { return res_; }
  const Eigen::Vector3d& origin() const { return origin_W_; }  // the corner of cell (0, 0, 0)
  const Eigen::Vector3i& size() const { return size_; }        // cells per axis

 private:
  double res_ = 0.0;
  Eigen::Vector3d origin_W_ = Eigen::Vector3d::Zero();  // the corner of cell (0, 0, 0)
  Eigen::Vector3i size_ = Eigen::Vector3i::Zero();
  Eigen::Vector3d voxels_min_W_ = Eigen::Vector3d::Zero(), voxels_max_W_ = Eigen::Vector3d::Zero();
  std::vector<float> distance_;  // m, per cell, x fastest
};

// One field per map, shared by every checker (one per thread) that uses the map; built on first use.
std::shared_ptr<const OccupancyDistanceField> distance_field(const std::shared_ptr<const OccupancyMap>& map);

}  // namespace amflat::detail
