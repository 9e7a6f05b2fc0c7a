// An occupancy map as an FCL collision object (internal): FCL's OcTree over the map's shared
// octomap tree, in W (identity transform). Its occupied leaves are boxes; FCL measures the exact
// separation of a primitive from their union (brute-force checked in test_occupancy_collision),
// with two known quirks handled by the checker: the nearest points come octree first whatever
// the argument order (fcl#504), and there is no penetration depth (contact is distance 0).
#pragma once

#include "amflat/scene/occupancy_map.hpp"

#include <fcl/narrowphase/collision_object.h>

#include <memory>

namespace amflat::detail {

std::unique_ptr<fcl::CollisionObjectd> make_occupancy_object(const OccupancyMap& map);

}  // namespace amflat::detail
