#include "occupancy_object.hpp"

#include <fcl/geometry/octree/octree.h>

namespace amflat::detail {

std::unique_ptr<fcl::CollisionObjectd> make_occupancy_object(const OccupancyMap& map) {
  auto tree = std::make_shared<fcl::OcTree<double>>(map.tree);
  auto object = std::make_unique<fcl::CollisionObjectd>(tree, fcl::Transform3d::Identity());
  object->computeAABB();
  return object;
}

}  // namespace amflat::detail
