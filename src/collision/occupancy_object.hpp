// An occupancy map as an FCL collision object (internal): FCL's OcTree over the map's shared
// octomap tree, in W (identity transform). The checker keeps it as the map's obstacle object (its
// AABB, its type) but measures nothing with it: FCL's octree traversal was slow (45-95 us per
// robot in 10^6 voxels) and has quirks (its nearest points come octree first whatever the
// argument order, fcl#504; no penetration depth). The queries use the map's own exact search,
// occupancy_box_tree.hpp, which the object's geometry points to (its user data: map_tree()).
#pragma once

#include "amflat/scene/occupancy_map.hpp"
#include "occupancy_box_tree.hpp"

#include <fcl/narrowphase/collision_object.h>

#include <memory>

namespace amflat::detail {

std::unique_ptr<fcl::CollisionObjectd> make_occupancy_object(const OccupancyMap& map,
                                                             const std::shared_ptr<const OccupancyBoxTree>& tree);

}  // namespace amflat::detail
