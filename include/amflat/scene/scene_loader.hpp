// Reading and validating scene files (YAML). The format is documented in scenes/README.md.
#pragma once

#include "amflat/scene/scene.hpp"

#include <stdexcept>
#include <cstddef>
#include <string>

namespace amflat {

// Every malformed or physically invalid scene is reported as one SceneError whose what()
// reads "FILE:LINE:COLUMN: FIELD.PATH: problem" (line/column omitted when unknown).
class SceneError : public std::runtime_error {
 public:
  SceneError(std::string file, int line, int column, std::string field, std::string problem);

  const std::string& file() const { return file_; }
  int line() const { return line_; }      // 1-based, 0 when unknown
  int column() const { return column_; }  // 1-based, 0 when unknown
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string field_;
  std::string problem_;
};

// The largest scene file read (16 MB, some 250 000 primitives, about 10 s of parsing; a
// 45 MB file of 700 000 took 35 s): dense geometry belongs in a mesh file, not the YAML.
inline constexpr std::size_t kMaxSceneBytes = 16'000'000;

// Reads, parses and validates a scene file. Throws SceneError.
Scene load_scene_file(const std::string& path);

// Parses and validates scene text; `source` names it in error messages. Throws SceneError.
Scene parse_scene(const std::string& yaml_text, const std::string& source);

}  // namespace amflat
