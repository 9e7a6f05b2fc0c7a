// Worlds from sensors: an occupancy map read from an OctoMap file (world.octomap) or voxelized
// from a point cloud (world.point_cloud). Its occupied leaves, axis-aligned cubes in W, are
// obstacles.
//
// The octree is held behind a shared pointer to a const tree: a scene is copied freely and
// every collision checker (one per thread) reads the same tree.
#pragma once

#include <Eigen/Core>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace amflat {

// A file that cannot be read as a map; the message is the problem ("truncated: ...").
class MapFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An occupied leaf: a cube centred at centre_W with edge `size` (the resolution, or a power of
// two times it where the octree merged eight equal children).
struct OccupiedVoxel {
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
  double size = 0.0;  // m
};

struct OccupancyMap {
  std::string file;   // as the scene resolved it (absolute, or relative to the working directory)
  std::string field;  // "world.octomap" or "world.point_cloud"
  double resolution = 0.0;  // m, the finest voxel edge
  std::shared_ptr<const octomap::OcTree> tree;
  std::vector<OccupiedVoxel> voxels;         // the occupied leaves
  std::vector<Eigen::Vector3d> points_W;     // point clouds: the points as read (empty for OctoMap files)
  Eigen::Vector3d min_W = Eigen::Vector3d::Zero(), max_W = Eigen::Vector3d::Zero();  // the voxels' bounding box
};

// The points of a point cloud file, by extension: .ply (ascii, binary little or big endian),
// .pcd (ascii or binary) or .xyz (x y z per line). Throws MapFileError (wrong magic, truncated
// data, a point that is not finite, an unknown extension).
std::vector<Eigen::Vector3d> read_point_cloud(const std::string& file);

// The points voxelized at `resolution` (> 0): each point marks the cube of the grid
// (i res .. (i + 1) res per axis) that holds it.
OccupancyMap voxelize_points(std::vector<Eigen::Vector3d> points_W, double resolution);

// An OctoMap file: .bt (binary, maximum likelihood) or .ot (full, with probabilities; the
// tree's occupancy threshold decides). Throws MapFileError.
OccupancyMap read_octomap(const std::string& file);

// The distance field of a map (src/collision) is dense over the voxels' bounding box grown by
// kDistanceFieldPad, at the map's resolution, 4 bytes a cell, and so is the exact search's tree
// on the same grid (32 bytes per brick of 64 cells): a map whose field would exceed
// kMaxDistanceFieldCells (2^27 cells, 0.6 GiB) is refused when the scene is read, not left to
// exhaust memory.
inline constexpr double kDistanceFieldPad = 1.0;                 // m
inline constexpr double kMaxDistanceFieldCells = 134217728.0;   // 2^27
double distance_field_cells(const OccupancyMap& map);

// Writes a map's tree as a .bt file (tests, tools). Throws MapFileError.
void write_octomap_binary(const OccupancyMap& map, const std::string& file);

}  // namespace amflat
