#include "amflat/report/scene_3d.hpp"

#include "amflat/collision/collision_checker.hpp"
#include "amflat/collision/triangle_mesh.hpp"
#include "amflat/io/trajectory_state.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rotation.hpp"
#include "scene_3d_script.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace amflat {
namespace {

using json = nlohmann::json;

constexpr double kPi = 3.14159265358979323846;
constexpr int kCirclePoints = 32;  // per drawn circle: smooth at the page's size

// 7 significant digits: far below a pixel, and a third of the page's size of 17.
double rounded(double value) {
  if (!std::isfinite(value)) throw std::invalid_argument("scene_3d: a value is not finite");
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 7).ptr;
  double out = 0.0;
  std::from_chars(buffer, end, out);
  return out;
}

json point(const Eigen::Vector3d& p) { return json::array({rounded(p.x()), rounded(p.y()), rounded(p.z())}); }

using Polyline = std::vector<Eigen::Vector3d>;

json flat(const Polyline& line) {
  json out = json::array();
  for (const Eigen::Vector3d& p : line)
    for (int a = 0; a < 3; ++a) out.push_back(rounded(p[a]));
  return out;
}

// A circle of `radius` about `centre` in the plane of the unit vectors u, v; `turn` = 1 for a full
// circle, 0.5 for the half from u through v to -u.
Polyline arc(const Eigen::Vector3d& centre, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double radius,
             double turn = 1.0) {
  Polyline line;
  const int n = static_cast<int>(kCirclePoints * turn);
  for (int k = 0; k <= n; ++k) {
    const double a = 2.0 * kPi * turn * k / n;
    line.push_back(centre + radius * (std::cos(a) * u + std::sin(a) * v));
  }
  return line;
}

// The outline of a round shape about the z axis from z0 to z1 (cylinder and capsule): the two
// rims and four lines along the sides; a capsule adds its caps as two half circles each.
std::vector<Polyline> round_outline(double radius, double half_length, bool caps) {
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  std::vector<Polyline> lines;
  for (const double end : {-half_length, half_length}) lines.push_back(arc(end * z, x, y, radius));
  for (const Eigen::Vector3d& side : {x, y, Eigen::Vector3d(-x), Eigen::Vector3d(-y)})
    lines.push_back({radius * side - half_length * z, radius * side + half_length * z});
  if (caps)
    for (const double end : {-1.0, 1.0})
      for (const Eigen::Vector3d& across : {x, y}) lines.push_back(arc(end * half_length * z, across, end * z, radius, 0.5));
  return lines;
}

// The edges of a primitive shape in its own frame (meshes are drawn from their triangles).
std::vector<Polyline> shape_outline(const Shape& shape) {
  switch (shape.type) {
    case Shape::Type::Box: {
      const Eigen::Vector3d h = 0.5 * shape.box_size;
      const auto corner = [&](double sx, double sy, double sz) { return Eigen::Vector3d(sx * h.x(), sy * h.y(), sz * h.z()); };
      std::vector<Polyline> lines;
      for (const double sz : {-1.0, 1.0})
        lines.push_back({corner(-1, -1, sz), corner(1, -1, sz), corner(1, 1, sz), corner(-1, 1, sz), corner(-1, -1, sz)});
      for (const double sx : {-1.0, 1.0})
        for (const double sy : {-1.0, 1.0}) lines.push_back({corner(sx, sy, -1), corner(sx, sy, 1)});
      return lines;
    }
    case Shape::Type::Sphere: {
      const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
      return {arc(Eigen::Vector3d::Zero(), x, y, shape.radius), arc(Eigen::Vector3d::Zero(), x, z, shape.radius),
              arc(Eigen::Vector3d::Zero(), y, z, shape.radius)};
    }
    case Shape::Type::Cylinder: return round_outline(shape.radius, 0.5 * shape.length, false);
    case Shape::Type::Capsule: return round_outline(shape.radius, 0.5 * shape.length, true);
    case Shape::Type::Mesh: break;
  }
  return {};
}

struct MeshCount {
  long total = 0, drawn = 0;
};

// Each obstacle's lines in W. Mesh triangles (closed) are drawn every `stride`-th, so that
// all meshes together stay within max_mesh_triangles.
json obstacles_json(const Scene& scene, const Scene3dOptions& o, MeshCount& count) {
  std::vector<TriangleMesh> meshes;
  for (const Obstacle& ob : scene.world.obstacles)
    if (ob.shape.type == Shape::Type::Mesh) {
      meshes.push_back(load_triangle_mesh(ob.shape.mesh_file, ob.shape.mesh_scale));
      count.total += static_cast<long>(meshes.back().triangles.size());
    }
  const long stride = std::max<long>(1, (count.total + o.max_mesh_triangles - 1) / o.max_mesh_triangles);
  json out = json::array();
  std::size_t mesh = 0;
  for (const Obstacle& ob : scene.world.obstacles) {
    const Eigen::Matrix3d R = rotation_from_rpy(ob.placement.rpy);
    const auto to_world = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return ob.placement.xyz + R * p; };
    json lines = json::array();
    if (ob.shape.type == Shape::Type::Mesh) {
      const TriangleMesh& m = meshes[mesh++];
      for (std::size_t i = 0; i < m.triangles.size(); i += static_cast<std::size_t>(stride)) {
        const auto& tri = m.triangles[i];
        const Eigen::Vector3d& a = m.vertices[static_cast<std::size_t>(tri[0])];
        lines.push_back(flat({to_world(a), to_world(m.vertices[static_cast<std::size_t>(tri[1])]),
                              to_world(m.vertices[static_cast<std::size_t>(tri[2])]), to_world(a)}));
        ++count.drawn;
      }
    } else {
      for (Polyline line : shape_outline(ob.shape)) {
        for (Eigen::Vector3d& p : line) p = to_world(p);
        lines.push_back(flat(line));
      }
    }
    out.push_back({{"type", to_string(ob.shape.type)}, {"lines", lines}});
  }
  return out;
}

// Each map as one obstacle entry of its occupied voxels' top squares: an even selection of at
// most max_map_voxels of them (a map's shape shows; 10^5 squares would not draw smoothly).
void append_map_voxels(json& obstacles, const Scene& scene, const Scene3dOptions& o) {
  for (const auto& map : scene.world.maps) {
    const std::size_t n = map->voxels.size();
    const std::size_t stride = std::max<std::size_t>(1, (n + static_cast<std::size_t>(o.max_map_voxels) - 1) /
                                                            static_cast<std::size_t>(o.max_map_voxels));
    json lines = json::array();
    for (std::size_t i = 0; i < n; i += stride) {
      const OccupiedVoxel& v = map->voxels[i];
      const double h = 0.5 * v.size;
      const Eigen::Vector3d c = v.centre_W + Eigen::Vector3d(0.0, 0.0, h);
      lines.push_back(flat({c + Eigen::Vector3d(-h, -h, 0), c + Eigen::Vector3d(h, -h, 0), c + Eigen::Vector3d(h, h, 0),
                            c + Eigen::Vector3d(-h, h, 0), c + Eigen::Vector3d(-h, -h, 0)}));
    }
    obstacles.push_back({{"type", "voxels"}, {"lines", lines}});
  }
}

json task_points_json(const Scene& scene, const Model& model) {
  std::vector<std::pair<const TaskPoint*, std::string>> points = {{&scene.task.start, "start"}};
  for (std::size_t v = 0; v < scene.task.via.size(); ++v) points.push_back({&scene.task.via[v], "via " + std::to_string(v)});
  points.push_back({&scene.task.goal, "goal"});
  json out = json::array();
  for (const auto& [t, label] : points) {
    const RobotConfiguration x = hover_configuration(t->xyz_W, t->yaw, t->q);
    out.push_back({{"label", label}, {"p", point(x.p_WB)},
                   {"tool", model.dof() > 0 ? point(tool_point(model, x)) : json::array()}});
  }
  return out;
}

// The samples shown: every frame_step (a whole number of sample spacings), coarser when that
// would exceed max_frames, and the last.
std::vector<std::size_t> frame_indices(const std::vector<TrajectorySample>& samples, const Scene3dOptions& o) {
  const std::size_t n = samples.size();
  std::size_t stride = 1;
  if (n > 1) {
    const double dt = (samples.back().t - samples.front().t) / static_cast<double>(n - 1);
    if (dt > 0.0) stride = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(o.frame_step / dt)));
    const std::size_t most = static_cast<std::size_t>(o.max_frames) - 1;
    stride = std::max(stride, (n - 1 + most - 1) / most);
  }
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < n; i += stride) indices.push_back(i);
  if (indices.back() != n - 1) indices.push_back(n - 1);
  return indices;
}

json frames_json(const Model& model, const std::vector<TrajectorySample>& samples, const Scene3dOptions& o) {
  json t = json::array(), base_p = json::array(), base_R = json::array(), links = json::array(), tool = json::array();
  for (const std::size_t i : frame_indices(samples, o)) {
    const RigidBodyState s = rigid_body_state(samples[i]);
    const RobotConfiguration x{s.p_WB, s.R_WB, s.q};
    t.push_back(rounded(samples[i].t));
    base_p.push_back(point(x.p_WB));
    json R = json::array();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R.push_back(rounded(x.R_WB(r, c)));
    base_R.push_back(R);
    json frame_links = json::array();
    for (const LinkCapsule& c : link_capsules(model, x)) frame_links.push_back(flat({c.a_W, c.b_W}));
    links.push_back(frame_links);
    if (model.dof() > 0) tool.push_back(point(tool_point(model, x)));
  }
  return {{"t", t}, {"base_p", base_p}, {"base_R", base_R}, {"links", links}, {"tool", tool}};
}

void validate(const std::vector<TrajectorySample>& samples, const Scene3dOptions& o) {
  if (samples.empty()) throw std::invalid_argument("scene_3d: no samples");
  if (!(o.frame_step > 0.0 && std::isfinite(o.frame_step))) throw std::invalid_argument("scene_3d: frame_step must be positive");
  if (o.max_frames < 2) throw std::invalid_argument("scene_3d: max_frames must be at least 2");
  if (o.max_mesh_triangles < 1) throw std::invalid_argument("scene_3d: max_mesh_triangles must be at least 1");
  if (o.max_map_voxels < 1) throw std::invalid_argument("scene_3d: max_map_voxels must be at least 1");
}

json scene_3d_data(const Scene& scene, const std::vector<TrajectorySample>& samples, const Scene3dOptions& o) {
  validate(samples, o);
  const Model model = make_model(scene);
  MeshCount meshes;
  json data;
  data["name"] = scene.name;
  data["bounds"] = {{"min", point(scene.world.bounds_min)}, {"max", point(scene.world.bounds_max)}};
  data["obstacles"] = obstacles_json(scene, o, meshes);
  append_map_voxels(data["obstacles"], scene, o);
  data["mesh_triangles"] = {{"total", meshes.total}, {"drawn", meshes.drawn}};
  json base = json::array();
  for (const Polyline& line : shape_outline(scene.robot.base.collision)) base.push_back(flat(line));
  data["base_lines"] = base;
  json radius = json::array();
  for (const ArmJoint& joint : model.joints) radius.push_back(rounded(joint.capsule_radius));
  data["link_radius"] = radius;
  data["task_points"] = task_points_json(scene, model);
  data["frames"] = frames_json(model, samples, o);
  return data;
}

// JSON text that cannot end a <script> or a CDATA section: its only '<', '>' and '&' are in
// strings, where \u escapes mean the same.
std::string script_safe(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '<') out += "\\u003c";
    else if (c == '>') out += "\\u003e";
    else if (c == '&') out += "\\u0026";
    else out += c;
  }
  return out;
}

std::string fixed(double value, int decimals) {
  char buffer[64];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals).ptr;
  return std::string(buffer, end);
}

}  // namespace

std::string scene_3d_json(const Scene& scene, const std::vector<TrajectorySample>& samples, const Scene3dOptions& options) {
  return script_safe(scene_3d_data(scene, samples, options).dump());
}

std::string scene_3d_html(const Scene& scene, const std::vector<TrajectorySample>& samples, const Scene3dOptions& options) {
  const json data = scene_3d_data(scene, samples, options);
  const std::size_t frames = data["frames"]["t"].size();
  const double step = frames > 1 ? data["frames"]["t"][1].get<double>() - data["frames"]["t"][0].get<double>() : 0.0;
  std::string note = "Drag to orbit, wheel to zoom; the slider or play moves the robot along the trajectory (" +
                     std::to_string(frames) + " frames, every " + fixed(step, 3) + " s).";
  const long total = data["mesh_triangles"]["total"], drawn = data["mesh_triangles"]["drawn"];
  if (drawn < total)
    note += " Mesh obstacles: " + std::to_string(drawn) + " of their " + std::to_string(total) +
            " triangles are drawn (an even selection), to keep the page light.";
  std::string h;
  h += "<div class=\"scene-3d\">\n";
  h += "<canvas id=\"amflat-3d\" width=\"1040\" height=\"620\" style=\"border:1px solid #ccc;max-width:100%;cursor:grab;"
       "touch-action:none\"></canvas>\n";
  h += "<div class=\"controls\"><button type=\"button\" id=\"amflat-3d-play\">play</button> <input type=\"range\" "
       "id=\"amflat-3d-slider\" min=\"0\" max=\"" + std::to_string(frames - 1) +
       "\" step=\"1\" value=\"0\" style=\"width:70%;vertical-align:middle\"/> <span id=\"amflat-3d-time\">t = 0.00 s</span></div>\n";
  h += "<p class=\"note\">" + note + "</p>\n";
  h += "<script>\n//<![CDATA[\nvar AMFLAT_3D = " + script_safe(data.dump()) + ";\n" + scene_3d_script() + "//]]>\n</script>\n";
  h += "</div>\n";
  return h;
}

}  // namespace amflat
