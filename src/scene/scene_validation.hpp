// Physical validity checks on a parsed Scene, and the source map they use to point errors
// at the right line of the scene file. Internal to amflat_scene.
#pragma once

#include "amflat/scene/scene.hpp"

#include <string>
#include <unordered_map>
#include <vector>

namespace amflat::scene_detail {

// 1-based line/column of a field in the source text; 0 = unknown.
struct SourceLocation {
  int line = 0;
  int column = 0;
};

// Field path ("robot.arm.links[1].inertia") -> where that field's value was written.
// The reader fills it while building the Scene; validation only has the plain Scene values,
// so this is how its errors still name a line.
class SourceMap {
 public:
  void record(const std::string& path, SourceLocation where);
  // The items of the list at `path` ("path[0]", "path[1]", ...), in one entry: a list of a
  // million numbers must not cost a million hashed path strings.
  void record_items(const std::string& path, std::vector<SourceLocation> items);

  // The location of `path`, or of its nearest recorded ancestor (a defaulted field has no
  // location of its own, its enclosing map does); {0, 0} when nothing is known.
  SourceLocation find(const std::string& path) const;

 private:
  bool find_item(const std::string& path, SourceLocation& where) const;

  std::unordered_map<std::string, SourceLocation> locations_;
  std::unordered_map<std::string, std::vector<SourceLocation>> items_;
};

// Throws SceneError (naming `scene.source`) at the first physically invalid value.
// Values are assumed finite (the reader rejects NaN/Inf) but every check is written so that
// a NaN fails it anyway, in case a Scene is ever built by other means.
void validate_scene(const Scene& scene, const SourceMap& where);

// Why `inertia` (about a CoM) is no rigid body's, or "" when it is one: symmetric, positive
// definite, principal moments within the triangle inequality.
std::string inertia_problem(const Eigen::Matrix3d& inertia);

// Shortest decimal text that reads back as exactly `value` ("2.7", not "2.7000000000000002"),
// so a message never shows a limit and a value that look equal but are not.
std::string format_number(double value);

}  // namespace amflat::scene_detail
