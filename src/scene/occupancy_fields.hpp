// The scene's map fields (internal): world.octomap {file} and world.point_cloud {file,
// resolution}, read when the scene is loaded so that a bad file is a SceneError naming the file,
// the field and the problem before any long work starts.
#pragma once

#include "amflat/scene/occupancy_map.hpp"
#include "yaml_reader.hpp"

#include <memory>
#include <string>

namespace amflat::scene_detail {

// file_dir: where relative paths start (the scene file's folder, or "").
std::shared_ptr<const OccupancyMap> read_octomap_field(const Field& field, const std::string& file_dir);
std::shared_ptr<const OccupancyMap> read_point_cloud_field(const Field& field, const std::string& file_dir);

}  // namespace amflat::scene_detail
