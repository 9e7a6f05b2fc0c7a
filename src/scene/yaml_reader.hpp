// A small typed reader over yaml-cpp nodes, internal to amflat_scene.
//
// Each Field knows its path in the scene ("robot.arm.links[1].inertia") and where it was
// written, so every error can name both. Errors are thrown as amflat::SceneError. The reader
// never uses yaml-cpp's operator[] or as<T>() (they throw, or quietly insert nodes); it
// iterates maps itself, which also lets it reject duplicate and unknown keys.
//
// Reading is driven by the schema, never by walking the node graph, so anchors/aliases,
// including self-referencing ones (`&a [*a]`), cannot make it loop.
#pragma once

#include "scene_validation.hpp"

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace amflat::scene_detail {

// The largest magnitude of any number in a scene. Far beyond any robot or world (kg, m, N,
// rad), and small enough that what the model computes from a scene stays finite: a finite
// 1e308 kg base would have an infinite hover thrust, a 1e200 m link an infinite mass matrix.
constexpr double kMaxSceneMagnitude = 1e9;

// State shared by all Fields read from one source text.
struct ReadContext {
  std::string source;     // file name for error messages
  SourceMap locations;    // filled as fields are visited, for validate_scene
};

class FieldMap;

// One value in the scene file (or the absence of one) at a known path.
class Field {
 public:
  // The document root; its path is empty.
  Field(const YAML::Node& root, ReadContext& context);

  const std::string& path() const { return path_; }
  SourceLocation location() const { return location_; }
  // Written and not null. Optional fields given as null (`arm:` alone) count as absent.
  bool present() const;
  // Present and a map (for fields that take either a scalar or a map).
  bool is_map() const;

  [[noreturn]] void fail(const std::string& problem) const;

  // A map whose keys must all be in `allowed` (catches typos), each at most once.
  FieldMap map(const std::vector<std::string>& allowed) const;
  std::vector<Field> list() const;           // required list
  std::vector<Field> list_or_empty() const;  // optional list: absent = empty

  double number() const;  // finite number
  double number_or(double fallback) const;
  std::string text() const;
  std::string text_or(const std::string& fallback) const;

  Eigen::VectorXd numbers(int count) const;  // exactly `count` numbers
  Eigen::VectorXd numbers_any() const;       // any count; absent = none
  Eigen::Vector3d vector3() const;
  Eigen::Vector3d vector3_or(const Eigen::Vector3d& fallback) const;
  // 3 numbers = diagonal, 9 numbers = row-major, or a 3x3 nested list.
  Eigen::Matrix3d matrix3() const;

 private:
  friend class FieldMap;
  Field(ReadContext& context, const YAML::Node& node, bool given, std::string path,
        SourceLocation location);

  Field child(const YAML::Node& node, const std::string& path, SourceLocation location) const;
  Field missing_child(const std::string& path) const;
  std::vector<Field> elements() const;  // requires a list
  void require(const char* expected) const;  // present, or a "missing" error
  [[noreturn]] void wrong_type(const char* expected) const;
  Eigen::Matrix3d nested_matrix3() const;

  ReadContext* context_;
  YAML::Node node_;
  bool given_;  // the key was written (its value may still be null)
  std::string path_;
  SourceLocation location_;
};

// The entries of a map field, looked up by key.
class FieldMap {
 public:
  // The value at `key`; an absent Field (path still set) when the key is not written.
  Field get(const std::string& key) const;
  // A second, narrower key check once the meaning of the map is known (e.g. the fields of
  // a box shape); `what` names it in the message ("a box").
  void only(const std::vector<std::string>& allowed, const std::string& what) const;

 private:
  friend class Field;
  struct Entry {
    std::string key;
    YAML::Node value;
    SourceLocation key_location;
  };
  explicit FieldMap(const Field& owner) : owner_(owner) {}
  Field field_of(const Entry& entry) const;
  void check_allowed(const Entry& entry, const std::vector<std::string>& allowed,
                     const std::string& what) const;
  // Errors about a key point at the key itself.
  [[noreturn]] void error_at(const Entry& entry, const std::string& problem) const;

  Field owner_;
  std::vector<Entry> entries_;
};

// `text` single-quoted, shortened and with control characters replaced, safe to put in a
// message whatever the input was.
std::string quote(const std::string& text);
// The same without the quotes (a key in a field path).
std::string shortened(const std::string& text);
// `text` with control characters replaced by '?' (for yaml-cpp's messages, which repeat
// the offending input character as is).
std::string printable(std::string text);

}  // namespace amflat::scene_detail
