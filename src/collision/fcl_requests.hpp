// FCL distance requests shared by the collision checker and the map search (internal).
#pragma once

#include <fcl/narrowphase/distance_request.h>

namespace amflat::collision_detail {

// Separation of disjoint pairs: GJK stops once a step gains less than the tolerance and
// errs high, so the default 1e-6 overstates clearances by up to 2.5e-4 m; 1e-10 is exact.
inline fcl::DistanceRequestd separation_request(bool points) {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = points;
  request.enable_signed_distance = false;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.distance_tolerance = 1e-10;
  return request;
}

}  // namespace amflat::collision_detail
