#include "occupancy_object.hpp"

#include <fcl/geometry/octree/octree.h>

namespace amflat::detail {

std::unique_ptr<fcl::CollisionObjectd> make_occupancy_object(const OccupancyMap& map,
                                                             const std::shared_ptr<const OccupancyBoxTree>& search) {
  auto tree = std::make_shared<fcl::OcTree<double>>(map.tree);
  // The search outlives the object: the checkers that hold one hold the other.
  tree->setUserData(const_cast<OccupancyBoxTree*>(search.get()));
  auto object = std::make_unique<fcl::CollisionObjectd>(tree, fcl::Transform3d::Identity());
  object->computeAABB();
  return object;
}

}  // namespace amflat::detail
