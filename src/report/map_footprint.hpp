// Internal to amflat_report: the occupied voxels of an occupancy map as a scene view draws them
// (scene_view.cpp), projected into the view and merged along rows, so that a map of 10^5 voxels
// is a few thousand rectangles rather than 10^5 squares.
#pragma once

#include "amflat/scene/occupancy_map.hpp"

#include <Eigen/Core>

#include <vector>

namespace amflat::detail {

// Rectangles (u0, v0, u1, v1) in view coordinates (kTopView: x-y, kSideView: x-z), m, of the
// voxels that meet the slab [depth_min, depth_max] along the view's depth axis (z for the top
// view, y for the side view): a room's floor and the walls beside the flight would otherwise
// cover every view.
std::vector<Eigen::Vector4d> map_footprint(const OccupancyMap& map, int view, double depth_min, double depth_max);

}  // namespace amflat::detail
