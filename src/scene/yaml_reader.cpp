#include "yaml_reader.hpp"

#include <cstdio>

#include "amflat/scene/scene_loader.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace amflat::scene_detail {
namespace {

// yaml-cpp marks are 0-based, null marks are -1; messages are 1-based with 0 = unknown.
SourceLocation location_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return {mark.line >= 0 ? mark.line + 1 : 0, mark.column >= 0 ? mark.column + 1 : 0};
}

std::string join(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return quote(node.Scalar());
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size()) + " values";
    case YAML::NodeType::Map:
      return "a map";
    default:
      return "nothing";
  }
}

std::string list_names(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// Levenshtein distance, to suggest the intended key for a typo.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1u : 0u)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string unknown_key_problem(const std::string& key, const std::vector<std::string>& allowed,
                                const std::string& what) {
  if (key == "<<") return "YAML merge keys (<<) are not supported; write the fields out";
  std::string problem = "unknown field " + quote(key);
  if (!what.empty()) problem += " for " + what;
  if (key.size() < 64) {  // a fuzzer's megabyte key gets no suggestion, not a slow one
    for (const std::string& candidate : allowed) {
      if (edit_distance(key, candidate) <= 2) {
        problem += " (did you mean '" + candidate + "'?)";
        break;
      }
    }
  }
  return problem + "; allowed here: " + list_names(allowed);
}

}  // namespace

std::string printable(std::string text) {
  for (char& c : text) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return text;
}

std::string shortened(const std::string& text) {
  constexpr std::size_t kMaxShown = 40;
  return printable(text.substr(0, kMaxShown)) + (text.size() > kMaxShown ? "..." : "");
}

std::string quote(const std::string& text) { return "'" + shortened(text) + "'"; }

// ---------------------------------------------------------------------------------- Field

Field::Field(const YAML::Node& root, ReadContext& context)
    : Field(context, root, true, "", location_of(root)) {
  context_->locations.record(path_, location_);
}

Field::Field(ReadContext& context, const YAML::Node& node, bool given, std::string path,
             SourceLocation location)
    : context_(&context), node_(node), given_(given), path_(std::move(path)), location_(location) {}

bool Field::present() const { return given_ && !node_.IsNull(); }

bool Field::is_map() const { return present() && node_.IsMap(); }

void Field::fail(const std::string& problem) const {
  throw SceneError(context_->source, location_.line, location_.column, path_, problem);
}

Field Field::child(const YAML::Node& node, const std::string& path,
                   SourceLocation location) const {
  // A null value has no position of its own (yaml-cpp marks the next token), so it keeps
  // the location the caller found for it (its key, or the enclosing list).
  return Field(*context_, node, true, path, node.IsNull() ? location : location_of(node));
}

Field Field::missing_child(const std::string& path) const {
  return Field(*context_, YAML::Node(), false, path, location_);
}

void Field::require(const char* expected) const {
  if (!given_) fail(std::string("required field is missing (expected ") + expected + ")");
  if (node_.IsNull()) fail(std::string("has no value (expected ") + expected + ")");
}

void Field::wrong_type(const char* expected) const {
  fail(std::string("expected ") + expected + ", got " + describe(node_));
}

FieldMap Field::map(const std::vector<std::string>& allowed) const {
  require("a map");
  if (!node_.IsMap()) wrong_type("a map (key: value)");
  FieldMap result(*this);
  for (YAML::const_iterator it = node_.begin(); it != node_.end(); ++it) {
    const YAML::Node key = it->first;
    const SourceLocation key_location = location_of(key);
    if (!key.IsScalar()) {
      Field(*context_, key, true, path_, key_location).fail("a key must be a plain name, got " +
                                                            describe(key));
    }
    const FieldMap::Entry entry{key.Scalar(), it->second, key_location};
    // Unknown keys first: it bounds the entries to the few allowed ones, so the duplicate
    // search below stays trivial even for a fuzzer's map with a million keys.
    result.check_allowed(entry, allowed, "");
    for (const FieldMap::Entry& earlier : result.entries_) {
      if (earlier.key != entry.key) continue;
      result.error_at(entry, "duplicate key " + quote(entry.key) + " (first written on line " +
                                 std::to_string(earlier.key_location.line) + ")");
    }
    result.entries_.push_back(entry);
  }
  return result;
}

std::vector<Field> Field::elements() const {
  std::vector<Field> out;
  std::vector<SourceLocation> locations;
  out.reserve(node_.size());
  locations.reserve(node_.size());
  for (YAML::const_iterator it = node_.begin(); it != node_.end(); ++it) {
    out.push_back(child(*it, path_ + "[" + std::to_string(out.size()) + "]", location_));
    locations.push_back(out.back().location_);
  }
  context_->locations.record_items(path_, std::move(locations));
  return out;
}

std::vector<Field> Field::list() const {
  require("a list");
  if (!node_.IsSequence()) wrong_type("a list");
  return elements();
}

std::vector<Field> Field::list_or_empty() const {
  return present() ? list() : std::vector<Field>{};
}

double Field::number() const {
  require("a number");
  double value = 0.0;
  // decode() reports failure instead of throwing like as<double>(); it accepts .inf/.nan.
  if (!node_.IsScalar() || !YAML::convert<double>::decode(node_, value)) wrong_type("a number");
  if (!std::isfinite(value)) fail("must be a finite number (got " + quote(node_.Scalar()) + ")");
  if (!(std::abs(value) <= kMaxSceneMagnitude)) {
    fail("must be at most 1e9 in magnitude (got " + quote(node_.Scalar()) +
         "): scene values are SI quantities of one robot and its world");
  }
  return value;
}

double Field::number_or(double fallback) const { return present() ? number() : fallback; }

namespace {

// The offset of the first byte that does not belong to well-formed UTF-8 (RFC 3629: no
// overlong forms, no surrogates, at most U+10FFFF), or npos. Every text from a scene ends up
// in report.json, whose JSON must be UTF-8.
std::size_t invalid_utf8_at(const std::string& text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = b[i];
    std::size_t length = 0;
    unsigned low = 0x80, high = 0xBF;  // the second byte's range
    if (c < 0x80) length = 1;
    else if (c >= 0xC2 && c <= 0xDF) length = 2;
    else if (c == 0xE0) length = 3, low = 0xA0;
    else if (c == 0xED) length = 3, high = 0x9F;
    else if (c >= 0xE1 && c <= 0xEF) length = 3;
    else if (c == 0xF0) length = 4, low = 0x90;
    else if (c == 0xF4) length = 4, high = 0x8F;
    else if (c >= 0xF1 && c <= 0xF3) length = 4;
    else return i;
    if (i + length > n) return i;
    for (std::size_t k = 1; k < length; ++k) {
      const unsigned byte = b[i + k];
      if (k == 1 ? (byte < low || byte > high) : (byte < 0x80 || byte > 0xBF)) return i;
    }
    i += length;
  }
  return std::string::npos;
}

}  // namespace

std::string Field::text() const {
  require("a text string");
  if (!node_.IsScalar()) wrong_type("a text string");
  const std::string& value = node_.Scalar();
  if (const std::size_t at = invalid_utf8_at(value); at != std::string::npos) {
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(value[at]));
    fail(std::string("not valid UTF-8 text (byte ") + byte + " at offset " + std::to_string(at) + ")");
  }
  return value;
}

std::string Field::text_or(const std::string& fallback) const {
  return present() ? text() : fallback;
}

Eigen::VectorXd Field::numbers(int count) const {
  const std::string expected = "a list of " + std::to_string(count) + " numbers";
  require(expected.c_str());
  if (!node_.IsSequence()) wrong_type(expected.c_str());
  if (node_.size() != static_cast<std::size_t>(count)) {
    fail("expected " + std::to_string(count) + " numbers, got " + std::to_string(node_.size()));
  }
  return numbers_any();
}

Eigen::VectorXd Field::numbers_any() const {
  if (!present()) return Eigen::VectorXd();
  if (!node_.IsSequence()) wrong_type("a list of numbers");
  const std::vector<Field> items = elements();
  Eigen::VectorXd values(static_cast<Eigen::Index>(items.size()));
  for (std::size_t i = 0; i < items.size(); ++i) {
    values(static_cast<Eigen::Index>(i)) = items[i].number();
  }
  return values;
}

Eigen::Vector3d Field::vector3() const { return numbers(3); }

Eigen::Vector3d Field::vector3_or(const Eigen::Vector3d& fallback) const {
  return present() ? vector3() : fallback;
}

Eigen::Matrix3d Field::matrix3() const {
  constexpr const char* kExpected =
      "3 numbers (diagonal), 9 numbers (row-major) or a 3x3 nested list";
  require(kExpected);
  if (!node_.IsSequence()) wrong_type(kExpected);
  if (node_.size() == 3 && node_.begin()->IsSequence()) return nested_matrix3();
  if (node_.size() == 3) return numbers(3).asDiagonal();
  if (node_.size() == 9) {
    const Eigen::VectorXd v = numbers(9);
    Eigen::Matrix3d m;
    m << v(0), v(1), v(2), v(3), v(4), v(5), v(6), v(7), v(8);
    return m;
  }
  fail(std::string("expected ") + kExpected + ", got " + std::to_string(node_.size()) +
       " values");
}

Eigen::Matrix3d Field::nested_matrix3() const {
  const std::vector<Field> rows = elements();
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) m.row(r) = rows[static_cast<std::size_t>(r)].vector3().transpose();
  return m;
}

// ------------------------------------------------------------------------------- FieldMap

Field FieldMap::field_of(const Entry& entry) const {
  Field field = owner_.child(entry.value, join(owner_.path_, entry.key), entry.key_location);
  owner_.context_->locations.record(field.path_, field.location_);
  return field;
}

Field FieldMap::get(const std::string& key) const {
  for (const Entry& entry : entries_) {
    if (entry.key == key) return field_of(entry);
  }
  return owner_.missing_child(join(owner_.path_, key));
}

void FieldMap::only(const std::vector<std::string>& allowed, const std::string& what) const {
  for (const Entry& entry : entries_) check_allowed(entry, allowed, what);
}

void FieldMap::check_allowed(const Entry& entry, const std::vector<std::string>& allowed,
                             const std::string& what) const {
  if (std::find(allowed.begin(), allowed.end(), entry.key) != allowed.end()) return;
  error_at(entry, unknown_key_problem(entry.key, allowed, what));
}

// The key is input like any other: its path shows it shortened and printable.
void FieldMap::error_at(const Entry& entry, const std::string& problem) const {
  Field(*owner_.context_, entry.value, true, join(owner_.path_, shortened(entry.key)),
        entry.key_location)
      .fail(problem);
}

}  // namespace amflat::scene_detail
