// Point cloud files: PLY (ascii, binary little/big endian), PCD (ascii, binary) and XYZ. Only
// the x, y, z of each point are kept; other properties are skipped by their size.
#include "amflat/scene/occupancy_map.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

namespace amflat {
namespace {

std::string read_bytes(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw MapFileError("cannot open it");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// The header's lines up to and including the one starting with `last`; `end` is set past it.
std::vector<std::string> header_lines(const std::string& bytes, const std::string& last, std::size_t& end,
                                      const std::string& format) {
  std::vector<std::string> lines;
  std::size_t at = 0;
  while (at < bytes.size()) {
    std::size_t eol = bytes.find('\n', at);
    if (eol == std::string::npos) break;
    std::string line = bytes.substr(at, eol - at);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    at = eol + 1;
    lines.push_back(line);
    if (line.rfind(last, 0) == 0) {
      end = at;
      return lines;
    }
    if (lines.size() > 10000) break;
  }
  throw MapFileError("truncated: the " + format + " header has no '" + last + "' line");
}

std::vector<std::string> words(const std::string& line) {
  std::istringstream s(line);
  std::vector<std::string> out;
  for (std::string w; s >> w;) out.push_back(w);
  return out;
}

// The most elements one PCD field may repeat (PCL's histograms have a few hundred).
constexpr std::size_t kMaxPcdCount = 4096;

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  const auto [p, e] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (e != std::errc() || p != text.data() + text.size()) throw MapFileError("bad " + what + " '" + text + "'");
  return n;
}

void check_finite(const Eigen::Vector3d& p, std::size_t index) {
  if (!p.allFinite()) throw MapFileError("point " + std::to_string(index) + " is not finite");
}

// A numeric field of a binary record: its type letter (PCD's F/I/U, PLY's names mapped to
// them) and size in bytes.
struct Scalar {
  char type = 'F';
  int size = 4;
};

double decode(const char* at, Scalar s, bool swap) {
  unsigned char b[8];
  std::memcpy(b, at, static_cast<std::size_t>(s.size));
  if (swap) std::reverse(b, b + s.size);
  auto as = [&](auto v) {
    std::memcpy(&v, b, sizeof v);
    return static_cast<double>(v);
  };
  if (s.type == 'F') return s.size == 8 ? as(double{}) : as(float{});
  if (s.type == 'I') return s.size == 1 ? as(std::int8_t{}) : s.size == 2 ? as(std::int16_t{}) : s.size == 4 ? as(std::int32_t{}) : as(std::int64_t{});
  return s.size == 1 ? as(std::uint8_t{}) : s.size == 2 ? as(std::uint16_t{}) : s.size == 4 ? as(std::uint32_t{}) : as(std::uint64_t{});
}

// Fixed-size records of `fields`, x/y/z at xyz[]; offsets from the field sizes.
struct RecordLayout {
  std::vector<Scalar> fields;
  std::vector<std::size_t> offsets;
  std::size_t stride = 0;
  int xyz[3] = {-1, -1, -1};
  void add(Scalar s, const std::string& name, int count = 1) {
    for (int c = 0; c < count; ++c) {
      if (c == 0 && (name == "x" || name == "y" || name == "z")) xyz[name[0] - 'x'] = static_cast<int>(fields.size());
      fields.push_back(s);
      offsets.push_back(stride);
      stride += static_cast<std::size_t>(s.size);
    }
  }
  void require_xyz(const std::string& format) const {
    for (int i = 0; i < 3; ++i)
      if (xyz[i] < 0) throw MapFileError(format + " header: no '" + std::string(1, static_cast<char>('x' + i)) + "' field");
  }
};

std::vector<Eigen::Vector3d> read_binary_records(const std::string& bytes, std::size_t start, std::size_t count,
                                                 const RecordLayout& layout, bool swap) {
  if (count > 0 && (bytes.size() - start) / layout.stride < count)
    throw MapFileError("truncated: " + std::to_string(count) + " points declared, the data holds " +
                       std::to_string((bytes.size() - start) / layout.stride));
  std::vector<Eigen::Vector3d> points(count);
  for (std::size_t i = 0; i < count; ++i) {
    const char* record = bytes.data() + start + i * layout.stride;
    for (int a = 0; a < 3; ++a) {
      const auto f = static_cast<std::size_t>(layout.xyz[a]);
      points[i][a] = decode(record + layout.offsets[f], layout.fields[f], swap);
    }
    check_finite(points[i], i);
  }
  return points;
}

// Whitespace-separated numbers, `columns` per point (x, y, z at xyz[]), lines with other
// counts rejected; `count` points, or as many as there are when count is npos.
std::vector<Eigen::Vector3d> read_ascii_rows(const std::string& bytes, std::size_t start, std::size_t count,
                                             std::size_t columns, const int xyz[3]) {
  std::vector<Eigen::Vector3d> points;
  // A declared count is only a hint: an ascii point takes at least 6 bytes ("0 0 0\n"), so
  // the file's size bounds what to reserve (a header may claim 10^11 points).
  if (count != std::string::npos) points.reserve(std::min(count, (bytes.size() - start) / 6 + 1));
  const char* p = bytes.data() + start;
  const char* end = bytes.data() + bytes.size();
  std::size_t line = 0;
  std::vector<double> row(columns);
  while (p < end && points.size() < count) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (!eol) eol = end;
    std::size_t n = 0;
    const char* q = p;
    bool blank = true;
    while (q < eol) {
      while (q < eol && (*q == ' ' || *q == '\t' || *q == '\r' || *q == ',')) ++q;
      if (q >= eol) break;
      if (blank && *q == '#') break;  // a comment line
      blank = false;
      double v = 0.0;
      const auto [after, e] = std::from_chars(q, eol, v);
      // from_chars reads "nan" and "inf" too: check_finite names such points.
      if (e != std::errc()) throw MapFileError("data line " + std::to_string(line + 1) + ": not a number");
      if (n < columns) row[n] = v;
      ++n;
      q = after;
    }
    if (!blank) {
      if (n < columns) throw MapFileError("data line " + std::to_string(line + 1) + ": " + std::to_string(n) +
                                          " numbers, expected " + std::to_string(columns));
      points.emplace_back(row[static_cast<std::size_t>(xyz[0])], row[static_cast<std::size_t>(xyz[1])],
                          row[static_cast<std::size_t>(xyz[2])]);
      check_finite(points.back(), points.size() - 1);
    }
    ++line;
    p = eol + 1;
  }
  if (count != std::string::npos && points.size() < count)
    throw MapFileError("truncated: " + std::to_string(count) + " points declared, the data holds " +
                       std::to_string(points.size()));
  return points;
}

Scalar ply_scalar(const std::string& name) {
  static const std::pair<const char*, Scalar> kTypes[] = {
      {"char", {'I', 1}},   {"int8", {'I', 1}},    {"uchar", {'U', 1}},  {"uint8", {'U', 1}},
      {"short", {'I', 2}},  {"int16", {'I', 2}},   {"ushort", {'U', 2}}, {"uint16", {'U', 2}},
      {"int", {'I', 4}},    {"int32", {'I', 4}},   {"uint", {'U', 4}},   {"uint32", {'U', 4}},
      {"float", {'F', 4}},  {"float32", {'F', 4}}, {"double", {'F', 8}}, {"float64", {'F', 8}}};
  for (const auto& [n, s] : kTypes)
    if (name == n) return s;
  throw MapFileError("PLY header: unknown property type '" + name + "'");
}

std::vector<Eigen::Vector3d> read_ply(const std::string& bytes) {
  if (bytes.compare(0, 4, "ply\n") != 0 && bytes.compare(0, 5, "ply\r\n") != 0)
    throw MapFileError("not a PLY file (it does not start with 'ply')");
  std::size_t data = 0;
  const std::vector<std::string> lines = header_lines(bytes, "end_header", data, "PLY");
  std::string format;
  std::size_t vertices = 0;
  bool in_vertex = false, vertex_seen = false;
  RecordLayout layout;
  for (const std::string& line : lines) {
    const std::vector<std::string> w = words(line);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format" && w.size() >= 2) format = w[1];
    if (w[0] == "element" && w.size() == 3) {
      // Only what precedes the vertices matters for their offset; elements before them are refused.
      if (!vertex_seen && w[1] != "vertex") throw MapFileError("PLY: element '" + w[1] + "' before the vertices");
      in_vertex = w[1] == "vertex";
      if (in_vertex) vertices = count_of(w[2], "vertex count"), vertex_seen = true;
    }
    if (w[0] == "property" && in_vertex) {
      if (w.size() >= 2 && w[1] == "list") throw MapFileError("PLY: a list property in the vertex element");
      if (w.size() != 3) throw MapFileError("PLY header: bad line '" + line + "'");
      layout.add(ply_scalar(w[1]), w[2]);
    }
  }
  if (!vertex_seen) throw MapFileError("PLY header: no vertex element");
  layout.require_xyz("PLY");
  if (format == "ascii") {
    const int xyz[3] = {layout.xyz[0], layout.xyz[1], layout.xyz[2]};
    return read_ascii_rows(bytes, data, vertices, layout.fields.size(), xyz);
  }
  const std::uint16_t probe = 1;
  const bool little_host = *reinterpret_cast<const unsigned char*>(&probe) == 1;
  if (format == "binary_little_endian") return read_binary_records(bytes, data, vertices, layout, !little_host);
  if (format == "binary_big_endian") return read_binary_records(bytes, data, vertices, layout, little_host);
  throw MapFileError("PLY header: unknown format '" + format + "'");
}

std::vector<Eigen::Vector3d> read_pcd(const std::string& bytes) {
  std::size_t data = 0;
  const std::vector<std::string> lines = header_lines(bytes, "DATA", data, "PCD");
  std::vector<std::string> names, sizes, types, counts;
  std::size_t points = std::string::npos, width = 0, height = 1;
  bool version = false;
  std::string mode;
  for (const std::string& line : lines) {
    std::vector<std::string> w = words(line);
    if (w.empty() || w[0][0] == '#') continue;
    const std::string key = w[0];
    w.erase(w.begin());
    if (key == "VERSION") version = true;
    else if (key == "FIELDS") names = w;
    else if (key == "SIZE") sizes = w;
    else if (key == "TYPE") types = w;
    else if (key == "COUNT") counts = w;
    else if (key == "WIDTH" && w.size() == 1) width = count_of(w[0], "WIDTH");
    else if (key == "HEIGHT" && w.size() == 1) height = count_of(w[0], "HEIGHT");
    else if (key == "POINTS" && w.size() == 1) points = count_of(w[0], "POINTS");
    else if (key == "DATA" && w.size() == 1) mode = w[0];
  }
  if (!version || names.empty()) throw MapFileError("not a PCD file (no VERSION and FIELDS lines)");
  if (counts.empty()) counts.assign(names.size(), "1");
  if (sizes.size() != names.size() || types.size() != names.size() || counts.size() != names.size())
    throw MapFileError("PCD header: FIELDS, SIZE, TYPE and COUNT differ in length");
  if (points == std::string::npos) {
    if (height != 0 && width > std::numeric_limits<std::size_t>::max() / height)
      throw MapFileError("PCD header: WIDTH x HEIGHT overflows");
    points = width * height;
  }
  RecordLayout layout;
  for (std::size_t i = 0; i < names.size(); ++i) {
    // Checked before narrowing: a SIZE of 2^32 + 4 must not read as 4.
    const std::size_t size = count_of(sizes[i], "SIZE"), repeat = count_of(counts[i], "COUNT");
    if (size > 8) throw MapFileError("PCD header: unsupported field size " + sizes[i]);
    if (repeat < 1 || repeat > kMaxPcdCount)
      throw MapFileError("PCD header: COUNT " + counts[i] + " of field " + names[i] + " is not in [1, " +
                         std::to_string(kMaxPcdCount) + "]");
    const Scalar s{types[i].empty() ? '?' : types[i][0], static_cast<int>(size)};
    if ((s.type != 'F' && s.type != 'I' && s.type != 'U') || !(s.size == 1 || s.size == 2 || s.size == 4 || s.size == 8) ||
        (s.type == 'F' && s.size < 4))
      throw MapFileError("PCD header: unsupported field type " + types[i] + sizes[i]);
    layout.add(s, names[i], static_cast<int>(repeat));
  }
  layout.require_xyz("PCD");
  if (mode == "ascii") {
    const int xyz[3] = {layout.xyz[0], layout.xyz[1], layout.xyz[2]};
    return read_ascii_rows(bytes, data, points, layout.fields.size(), xyz);
  }
  if (mode == "binary") return read_binary_records(bytes, data, points, layout, false);  // PCD is little endian
  throw MapFileError("PCD: DATA '" + mode + "' is not supported (ascii or binary)");
}

}  // namespace

std::vector<Eigen::Vector3d> read_point_cloud(const std::string& file) {
  const std::size_t dot = file.find_last_of('.');
  const std::string ext = dot == std::string::npos ? "" : lower(file.substr(dot + 1));
  if (ext != "ply" && ext != "pcd" && ext != "xyz")
    throw MapFileError("unknown point cloud format '." + ext + "' (expected .ply, .pcd or .xyz)");
  const std::string bytes = read_bytes(file);
  if (ext == "ply") return read_ply(bytes);
  if (ext == "pcd") return read_pcd(bytes);
  const int xyz[3] = {0, 1, 2};
  return read_ascii_rows(bytes, 0, std::string::npos, 3, xyz);
}

}  // namespace amflat
