// Triangle meshes for mesh obstacles, read with assimp (any format it reads: STL, OBJ, PLY,
// ...), scaled per axis, in the obstacle's own frame.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace amflat {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;   // m, in the obstacle's frame (scaled)
  std::vector<std::array<int, 3>> triangles;
};

// Throws std::runtime_error naming the file when it cannot be read or holds no triangles.
TriangleMesh load_triangle_mesh(const std::string& file, const Eigen::Vector3d& scale);

}  // namespace amflat
