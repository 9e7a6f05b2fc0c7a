// OctoMap files and voxelized point clouds as occupancy maps (liboctomap).
//
// The file's node stream is walked once before octomap reads it: octomap's own readers follow
// the child flags of whatever bytes they get, so a truncated or corrupt file would make them read
// past the end (uninitialized flags) instead of failing.
#include "amflat/scene/occupancy_map.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

namespace amflat {
namespace {

constexpr int kTreeDepth = 16;  // octomap's fixed depth: leaves at depth 16 have no children

struct OctomapHeader {
  bool binary = false;
  std::size_t nodes = 0;
  double resolution = 0.0;
  std::size_t data = 0;  // offset of the node stream
};

OctomapHeader read_header(const std::string& bytes) {
  OctomapHeader h;
  std::istringstream s(bytes);
  std::string line;
  std::getline(s, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line == "# Octomap OcTree binary file") h.binary = true;
  else if (line != "# Octomap OcTree file")
    throw MapFileError("not an OctoMap file (the first line is not '# Octomap OcTree binary file' or '# Octomap OcTree file')");
  bool has_size = false;
  while (std::getline(s, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream w(line);
    std::string key;
    w >> key;
    if (key == "data") {
      if (!has_size || !(h.resolution > 0.0)) throw MapFileError("the header lacks 'size' or a positive 'res'");
      h.data = static_cast<std::size_t>(s.tellg());
      return h;
    }
    if (key == "id") {
      std::string id;
      w >> id;
      if (id != "OcTree") throw MapFileError("tree type '" + id + "' (only OcTree is read)");
    } else if (key == "size") {
      has_size = static_cast<bool>(w >> h.nodes);
    } else if (key == "res") {
      if (!(w >> h.resolution) || !std::isfinite(h.resolution) || !(h.resolution > 0.0))
        throw MapFileError("the resolution is not a positive number");
    } else {
      throw MapFileError("unknown header line '" + line + "'");
    }
  }
  throw MapFileError("truncated: the header has no 'data' line");
}

// The number of nodes of a well-formed stream from `at`; throws on truncation or a deeper tree.
struct StreamWalk {
  const std::string& bytes;
  std::size_t at;
  bool binary;
  std::size_t nodes = 0;

  unsigned char byte() {
    if (at >= bytes.size()) throw MapFileError("truncated: the node data ends after " + std::to_string(nodes) + " nodes");
    return static_cast<unsigned char>(bytes[at++]);
  }
  void node(int depth) {
    if (depth > kTreeDepth) throw MapFileError("corrupt node data: the tree is deeper than 16 levels");
    ++nodes;
    if (binary) {
      // Two bytes, two bits per child: 01 free leaf, 10 occupied leaf, 11 inner node.
      const unsigned int flags = byte() | (static_cast<unsigned int>(byte()) << 8);
      for (int i = 0; i < 8; ++i) {
        const unsigned int code = (flags >> (2 * i)) & 3u;
        if (code == 3u) node(depth + 1);
        else if (code != 0u) ++nodes;
      }
    } else {
      for (int i = 0; i < 4; ++i) byte();  // the log-odds (a float)
      const unsigned int children = byte();
      for (int i = 0; i < 8; ++i)
        if (children & (1u << i)) node(depth + 1);
    }
  }
};

void collect_leaves(OccupancyMap& map, const octomap::OcTree& tree) {
  map.min_W = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  map.max_W = -map.min_W;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    OccupiedVoxel v{Eigen::Vector3d(c.x(), c.y(), c.z()), it.getSize()};
    map.voxels.push_back(v);
    map.min_W = map.min_W.cwiseMin(v.centre_W - Eigen::Vector3d::Constant(0.5 * v.size));
    map.max_W = map.max_W.cwiseMax(v.centre_W + Eigen::Vector3d::Constant(0.5 * v.size));
  }
  if (map.voxels.empty()) map.min_W = map.max_W = Eigen::Vector3d::Zero();
}

}  // namespace

OccupancyMap read_octomap(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw MapFileError("cannot open it");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const OctomapHeader h = read_header(bytes);
  const std::size_t extension = file.size() >= 3 ? file.size() - 3 : 0;
  if (file.compare(extension, 3, h.binary ? ".ot" : ".bt") == 0)
    throw MapFileError(std::string("a ") + (h.binary ? "binary (.bt)" : "full (.ot)") + " OctoMap file named " + file.substr(extension));
  StreamWalk walk{bytes, h.data, h.binary};
  if (h.nodes > 0) walk.node(0);
  if (walk.nodes != h.nodes)
    throw MapFileError("the header says " + std::to_string(h.nodes) + " nodes, the data holds " + std::to_string(walk.nodes));
  auto tree = std::make_shared<octomap::OcTree>(h.resolution);
  if (h.nodes > 0) {
    std::istringstream data(bytes.substr(h.data));
    if (h.binary) tree->readBinaryData(data);
    else tree->readData(data);
    if (!data) throw MapFileError("octomap could not read the node data");
  }
  OccupancyMap map;
  map.file = file;
  map.field = "world.octomap";
  map.resolution = h.resolution;
  collect_leaves(map, *tree);
  map.tree = std::move(tree);
  return map;
}

OccupancyMap voxelize_points(std::vector<Eigen::Vector3d> points_W, double resolution) {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) throw MapFileError("the resolution must be a positive number");
  auto tree = std::make_shared<octomap::OcTree>(resolution);
  const float occupied = tree->getClampingThresMaxLog();
  for (std::size_t i = 0; i < points_W.size(); ++i) {
    const Eigen::Vector3d& p = points_W[i];
    if (!p.allFinite()) throw MapFileError("point " + std::to_string(i) + " is not finite");
    octomap::OcTreeKey key;
    if (!tree->coordToKeyChecked(p.x(), p.y(), p.z(), key))
      throw MapFileError("point " + std::to_string(i) + " is outside the range an octree of this resolution covers");
    tree->setNodeValue(key, occupied, true);  // lazy: inner nodes are updated once, below
  }
  tree->updateInnerOccupancy();
  tree->prune();
  OccupancyMap map;
  map.field = "world.point_cloud";
  map.resolution = resolution;
  collect_leaves(map, *tree);
  map.tree = std::move(tree);
  map.points_W = std::move(points_W);
  return map;
}

void write_octomap_binary(const OccupancyMap& map, const std::string& file) {
  if (!map.tree || !map.tree->writeBinaryConst(file)) throw MapFileError("cannot write '" + file + "'");
}

double distance_field_cells(const OccupancyMap& map) {
  double cells = 1.0;
  for (int a = 0; a < 3; ++a) cells *= std::max(1.0, (map.max_W[a] - map.min_W[a] + 2.0 * kDistanceFieldPad) / map.resolution + 2.0);
  return cells;
}

}  // namespace amflat
