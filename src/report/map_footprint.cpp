#include "map_footprint.hpp"

#include "amflat/report/scene_view.hpp"

#include <cmath>
#include <map>
#include <set>
#include <utility>

namespace amflat::detail {

std::vector<Eigen::Vector4d> map_footprint(const OccupancyMap& map, int view, double depth_min, double depth_max) {
  const double res = map.resolution;
  const int v_axis = view == kTopView ? 1 : 2, depth_axis = view == kTopView ? 2 : 1;
  // The projected cells at the resolution (merged leaves span several), by row.
  std::map<long, std::set<long>> rows;
  for (const OccupiedVoxel& voxel : map.voxels) {
    const double depth = voxel.centre_W[depth_axis];
    if (depth + 0.5 * voxel.size < depth_min || depth - 0.5 * voxel.size > depth_max) continue;
    const long n = std::lround(voxel.size / res);
    const long u0 = std::lround((voxel.centre_W.x() - 0.5 * voxel.size) / res);
    const long v0 = std::lround((voxel.centre_W[v_axis] - 0.5 * voxel.size) / res);
    for (long i = 0; i < n; ++i)
      for (long j = 0; j < n; ++j) rows[v0 + j].insert(u0 + i);
  }
  std::vector<Eigen::Vector4d> out;
  for (const auto& [v, us] : rows) {
    for (auto it = us.begin(); it != us.end();) {
      const long start = *it;
      long end = start;
      for (++it; it != us.end() && *it == end + 1; ++it) end = *it;
      out.emplace_back(start * res, v * res, (end + 1) * res, (v + 1) * res);
    }
  }
  return out;
}

}  // namespace amflat::detail
