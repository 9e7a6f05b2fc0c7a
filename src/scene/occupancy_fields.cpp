#include "occupancy_fields.hpp"

#include <filesystem>
#include <sstream>

namespace amflat::scene_detail {
namespace {

// A path as a message shows it: printable, and its end (the file name) kept when long.
std::string quote_path(const std::string& path) {
  constexpr std::size_t kMaxShown = 200;
  return "'" + printable(path.size() > kMaxShown ? "..." + path.substr(path.size() - kMaxShown) : path) + "'";
}

// The path of the map, checked to be a regular file (a FIFO or device would block or never end).
std::string map_path(const Field& file, const std::string& file_dir, const std::string& what) {
  const std::string name = file.text();
  const std::string path = !name.empty() && name[0] == '/' ? name : file_dir + name;
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  std::string reason;
  if (name.empty()) reason = "an empty path";
  else if (path.find('\0') != std::string::npos) reason = "the path holds a NUL character";
  else if (!std::filesystem::exists(status)) reason = error ? error.message() : "no such file";
  else if (!std::filesystem::is_regular_file(status)) reason = "not a regular file";
  if (!reason.empty()) file.fail("cannot read the " + what + " " + quote_path(path) + " (" + reason + ")");
  return path;
}

// A reader's MapFileError as the field's error: "the point cloud 'a.ply': truncated: ...".
template <class Read>
std::shared_ptr<const OccupancyMap> read_or_fail(const Field& file, const std::string& path, const std::string& what,
                                                 Read read) {
  try {
    auto map = std::make_shared<OccupancyMap>(read());
    map->file = path;
    if (const double cells = distance_field_cells(*map); !(cells <= kMaxDistanceFieldCells)) {
      const Eigen::Vector3d span = map->max_W - map->min_W;
      std::ostringstream msg;
      msg << "the " << what << " " << quote_path(path) << " spans " << span.x() << " x " << span.y() << " x "
          << span.z() << " m at a resolution of " << map->resolution << " m: its distance field would need "
          << cells << " cells, more than " << kMaxDistanceFieldCells << " (use a coarser resolution or crop the map)";
      file.fail(msg.str());
    }
    return map;
  } catch (const MapFileError& e) {
    file.fail("the " + what + " " + quote_path(path) + ": " + e.what());
  }
}

}  // namespace

std::shared_ptr<const OccupancyMap> read_octomap_field(const Field& field, const std::string& file_dir) {
  const Field file = field.map({"file"}).get("file");
  const std::string path = map_path(file, file_dir, "OctoMap file");
  return read_or_fail(file, path, "OctoMap file", [&] { return read_octomap(path); });
}

std::shared_ptr<const OccupancyMap> read_point_cloud_field(const Field& field, const std::string& file_dir) {
  const FieldMap map = field.map({"file", "resolution"});
  const Field resolution = map.get("resolution");
  const double res = resolution.number();
  // Below 1 mm an octree's 2^16 cells per axis span less than 65 m, and no sensor resolves it.
  if (!(res >= 0.001)) resolution.fail("must be at least 0.001 m (got " + std::to_string(res) + ")");
  const Field file = map.get("file");
  const std::string path = map_path(file, file_dir, "point cloud");
  return read_or_fail(file, path, "point cloud", [&] { return voxelize_points(read_point_cloud(path), res); });
}

}  // namespace amflat::scene_detail
