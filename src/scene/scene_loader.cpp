// Scene files: YAML text -> amflat::Scene. The format is documented in scenes/README.md.
//
// Two passes: the reader builds the Scene and rejects anything malformed (types, lengths,
// unknown or missing fields); validate_scene() then checks the physics on the built values.
#include "amflat/scene/scene_loader.hpp"

#include "amflat/io/text_file.hpp"
#include "amflat/scene/rotor_layout.hpp"

#include "scene_validation.hpp"
#include "urdf_reader.hpp"
#include "occupancy_fields.hpp"
#include "yaml_reader.hpp"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>
#include <utility>

namespace amflat {
namespace {

std::string format_error(const std::string& file, int line, int column, const std::string& field,
                         const std::string& problem) {
  std::string text = file;
  if (line > 0) {
    text += ":" + std::to_string(line);
    if (column > 0) text += ":" + std::to_string(column);
  }
  text += ": ";
  if (!field.empty()) text += field + ": ";
  return text + problem;
}

}  // namespace

SceneError::SceneError(std::string file, int line, int column, std::string field,
                       std::string problem)
    : std::runtime_error(format_error(file, line, column, field, problem)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      field_(std::move(field)),
      problem_(std::move(problem)) {}

namespace {

using scene_detail::Field;
using scene_detail::FieldMap;
using Keys = std::vector<std::string>;
using scene_detail::UrdfJointLimits;
using scene_detail::UrdfRequest;
using scene_detail::UrdfRobot;
using scene_detail::read_urdf_robot;

Keys operator+(Keys a, const Keys& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const Keys kShapeKeys = {"type", "size", "radius", "length"};
const Keys kMeshKeys = {"file", "scale"};

// A path as a message shows it: printable, and its end (the file name) kept when long.
std::string quote_path(const std::string& path) {
  constexpr std::size_t kMaxShown = 200;
  const std::string shown = path.size() > kMaxShown ? "..." + path.substr(path.size() - kMaxShown) : path;
  return "'" + scene_detail::printable(shown) + "'";
}

// The mesh is parsed later (when the collision world is built); here it must be a readable
// regular file. Only a regular file is opened at all: opening a FIFO blocks until a writer
// comes, and a device (/dev/zero) never ends.
void check_mesh_file(const Field& field, const std::string& path) {
  const std::string problem = "cannot read the mesh file " + quote_path(path);
  // The system would read the path only up to the NUL: another file than the one written.
  if (path.find('\0') != std::string::npos) field.fail(problem + " (the path holds a NUL character)");
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  std::string reason;
  if (!std::filesystem::exists(status)) {
    reason = error ? error.message() : "no such file";
  } else if (std::filesystem::is_directory(status)) {
    reason = "a directory";
  } else if (!std::filesystem::is_regular_file(status)) {
    reason = "not a regular file";
  } else if (!std::ifstream(path).good()) {
    reason = "cannot open it";
  }
  if (!reason.empty()) field.fail(problem + " (" + reason + ")");
}

// `map` was opened with kShapeKeys (+ `extra`); once the type is known, only its own
// dimensions may be given, so a sphere with a `size` is reported rather than ignored.
// mesh_dir: where relative mesh paths start (the scene file's folder); null where meshes
// are not allowed (the base's collision shape).
Shape read_shape(const FieldMap& map, const Keys& extra, const std::string* mesh_dir = nullptr) {
  const Field type_field = map.get("type");
  const std::string type = type_field.text();
  Shape shape;
  if (type == "mesh" && mesh_dir) {
    map.only(Keys{"type", "file", "scale"} + extra, "a mesh");
    shape.type = Shape::Type::Mesh;
    const Field file = map.get("file");
    const std::string name = file.text();
    shape.mesh_file = !name.empty() && name[0] == '/' ? name : *mesh_dir + name;
    check_mesh_file(file, shape.mesh_file);
    shape.mesh_scale = map.get("scale").vector3_or(Eigen::Vector3d::Ones());
    return shape;
  }
  if (type == "box") {
    map.only(Keys{"type", "size"} + extra, "a box");
    shape.type = Shape::Type::Box;
    shape.box_size = map.get("size").vector3();
    return shape;
  }
  if (type == "sphere") {
    map.only(Keys{"type", "radius"} + extra, "a sphere");
    shape.type = Shape::Type::Sphere;
    shape.radius = map.get("radius").number();
    return shape;
  }
  if (type == "cylinder" || type == "capsule") {
    map.only(Keys{"type", "radius", "length"} + extra, "a " + type);
    shape.type = type == "cylinder" ? Shape::Type::Cylinder : Shape::Type::Capsule;
    shape.radius = map.get("radius").number();
    shape.length = map.get("length").number();
    return shape;
  }
  type_field.fail("unknown shape type " + scene_detail::quote(type) +
                  " (expected box, sphere, cylinder, capsule" + (mesh_dir ? ", mesh)" : ")"));
}

Placement read_placement(const FieldMap& map) {
  Placement placement;
  placement.xyz = map.get("xyz").vector3_or(Eigen::Vector3d::Zero());
  placement.rpy = map.get("rpy").vector3_or(Eigen::Vector3d::Zero());
  return placement;
}

BaseDescription read_base(const Field& field) {
  const FieldMap map = field.map({"mass", "inertia", "collision"});
  BaseDescription base;
  base.mass = map.get("mass").number();
  base.inertia_B = map.get("inertia").matrix3();
  base.collision = read_shape(map.get("collision").map(kShapeKeys), {});
  return base;
}

// With rotors, the thrust and torque boxes are optional (the rotors bound the wrench);
// read_robot fills in the rotors' extents for the boxes left out.
ActuatorLimits read_actuator_limits(const Field& field, bool has_rotors) {
  const FieldMap map = field.map({"thrust", "tilt_max", "base_torque", "speed_max", "body_rate_max"});
  ActuatorLimits limits;
  const Field thrust_field = map.get("thrust"), torque_field = map.get("base_torque");
  limits.thrust_given = !has_rotors || thrust_field.present();
  limits.base_torque_given = !has_rotors || torque_field.present();
  if (limits.thrust_given) {
    const Eigen::VectorXd thrust = thrust_field.numbers(2);
    limits.thrust_min = thrust(0);
    limits.thrust_max = thrust(1);
  }
  limits.tilt_max = map.get("tilt_max").number();
  if (limits.base_torque_given) limits.base_torque_max = torque_field.vector3();
  const double none = std::numeric_limits<double>::infinity();
  limits.speed_max = map.get("speed_max").number_or(none);
  const Field rates = map.get("body_rate_max");
  if (rates.present()) {
    const Eigen::VectorXd r = rates.numbers(2);
    limits.body_rate_roll_pitch_max = r(0);
    limits.body_rate_yaw_max = r(1);
  }
  return limits;
}

RotorDescription read_rotor(const Field& field) {
  const FieldMap map = field.map({"xyz", "spin", "thrust", "torque_coefficient"});
  RotorDescription rotor;
  rotor.xyz_B = map.get("xyz").vector3();
  const Field spin = map.get("spin");
  const std::string text = spin.text();
  if (text != "cw" && text != "ccw") spin.fail("expected 'cw' or 'ccw', got " + scene_detail::quote(text));
  rotor.spin = text == "cw" ? RotorDescription::Spin::Cw : RotorDescription::Spin::Ccw;
  const Eigen::VectorXd thrust = map.get("thrust").numbers(2);
  rotor.thrust_min = thrust(0);
  rotor.thrust_max = thrust(1);
  rotor.torque_coefficient = map.get("torque_coefficient").number();
  return rotor;
}

DhParameters read_dh(const Field& field) {
  const FieldMap map = field.map({"a", "alpha", "d", "theta"});
  DhParameters dh;
  dh.a = map.get("a").number_or(0.0);
  dh.alpha = map.get("alpha").number_or(0.0);
  dh.d = map.get("d").number_or(0.0);
  dh.theta = map.get("theta").number_or(0.0);
  return dh;
}

// q, dq, tau and ddq of a map that may hold other keys too (a URDF joint's name).
JointLimits joint_limits_in(const FieldMap& map) {
  JointLimits limits;
  limits.ddq_max = map.get("ddq").number_or(std::numeric_limits<double>::infinity());
  const Eigen::VectorXd q = map.get("q").numbers(2);
  limits.q_min = q(0);
  limits.q_max = q(1);
  limits.dq_max = map.get("dq").number();
  limits.tau_max = map.get("tau").number();
  return limits;
}

JointLimits read_joint_limits(const Field& field) { return joint_limits_in(field.map({"q", "dq", "tau", "ddq"})); }

LinkDescription read_link(const Field& field) {
  const FieldMap map = field.map({"dh", "mass", "com", "inertia", "radius", "limits"});
  LinkDescription link;
  link.dh = read_dh(map.get("dh"));
  link.mass = map.get("mass").number();
  link.com_i = map.get("com").vector3();
  link.inertia_i = map.get("inertia").matrix3();
  link.radius = map.get("radius").number();
  link.limits = read_joint_limits(map.get("limits"));
  return link;
}

// No arm at all is a plain multirotor (k = 0); `mount` defaults to the identity.
ArmDescription read_arm(const Field& field) {
  ArmDescription arm;
  if (!field.present()) return arm;
  const FieldMap map = field.map({"mount", "links"});
  const Field mount = map.get("mount");
  if (mount.present()) arm.mount = read_placement(mount.map({"xyz", "rpy"}));
  for (const Field& link : map.get("links").list()) arm.links.push_back(read_link(link));
  return arm;
}

// robot.urdf: {file, base_link, end_link, joints: [{name, q, dq, tau, ddq}]}; the file is found
// next to the scene file (mesh_dir).
UrdfRequest read_urdf_request(const Field& field, const std::string& mesh_dir, const std::string& source) {
  const FieldMap map = field.map({"file", "base_link", "end_link", "joints", "collision"});
  UrdfRequest request;
  const Field file = map.get("file");
  const std::string name = file.text();
  request.file = !name.empty() && name[0] == '/' ? name : mesh_dir + name;
  std::error_code error;
  if (!std::filesystem::is_regular_file(request.file, error))
    file.fail("cannot read the URDF file " + quote_path(request.file) + " (" +
              (std::filesystem::exists(request.file, error) ? "not a regular file" : "no such file") + ")");
  request.base_link = map.get("base_link").text();
  request.end_link = map.get("end_link").text();
  request.scene_source = source;
  const Field collision = map.get("collision");
  if (collision.present()) {
    const std::string kind = collision.text();
    if (kind != "shapes" && kind != "capsules") collision.fail("must be 'shapes' or 'capsules' (got " + scene_detail::quote(kind) + ")");
    request.bounding_capsules = kind == "capsules";
  }
  const std::vector<Field> joints = map.get("joints").list_or_empty();
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const FieldMap joint = joints[i].map({"name", "q", "dq", "tau", "ddq"});
    UrdfJointLimits given;
    given.joint = joint.get("name").text();
    given.field = "robot.urdf.joints[" + std::to_string(i) + "]";
    given.limits = joint_limits_in(joint);
    request.joint_limits.push_back(given);
  }
  return request;
}

RobotDescription read_robot(const Field& field, const std::string& mesh_dir, const std::string& source) {
  const FieldMap map = field.map({"base", "limits", "arm", "payload", "rotors", "urdf"});
  RobotDescription robot;
  const Field urdf = map.get("urdf");
  if (urdf.present()) {
    for (const char* replaced : {"base", "arm"})
      if (map.get(replaced).present())
        map.get(replaced).fail("not with robot.urdf: the URDF gives the base and the arm");
    UrdfRobot read = read_urdf_robot(read_urdf_request(urdf, mesh_dir, source));
    robot.urdf = std::move(read.source);
    robot.base = std::move(read.base);
    robot.arm = std::move(read.arm);
  } else {
    robot.base = read_base(map.get("base"));
  }
  for (const Field& rotor : map.get("rotors").list_or_empty()) robot.rotors.push_back(read_rotor(rotor));
  robot.limits = read_actuator_limits(map.get("limits"), !robot.rotors.empty());
  if (!urdf.present()) robot.arm = read_arm(map.get("arm"));
  const Field payload = map.get("payload");
  if (payload.present()) {
    robot.payload_offset_k = payload.map({"offset"}).get("offset").vector3_or(
        Eigen::Vector3d::Zero());
  }
  return robot;
}

Obstacle read_obstacle(const Field& field, const std::string& mesh_dir) {
  const Keys placement_keys = {"xyz", "rpy"};
  const FieldMap map = field.map(kShapeKeys + kMeshKeys + placement_keys);
  Obstacle obstacle;
  obstacle.shape = read_shape(map, placement_keys, &mesh_dir);
  obstacle.placement.xyz = map.get("xyz").vector3();  // required: no obstacle is "anywhere"
  obstacle.placement.rpy = map.get("rpy").vector3_or(Eigen::Vector3d::Zero());
  obstacle.line = field.location().line;
  return obstacle;
}

WorldDescription read_world(const Field& field, const std::string& mesh_dir) {
  const FieldMap map = field.map({"bounds", "obstacles", "clearance", "octomap", "point_cloud"});
  WorldDescription world;
  world.clearance = map.get("clearance").number_or(0.05);
  const FieldMap bounds = map.get("bounds").map({"min", "max"});
  world.bounds_min = bounds.get("min").vector3();
  world.bounds_max = bounds.get("max").vector3();
  for (const Field& obstacle : map.get("obstacles").list_or_empty()) {
    world.obstacles.push_back(read_obstacle(obstacle, mesh_dir));
  }
  if (map.get("octomap").present()) world.maps.push_back(scene_detail::read_octomap_field(map.get("octomap"), mesh_dir));
  if (map.get("point_cloud").present())
    world.maps.push_back(scene_detail::read_point_cloud_field(map.get("point_cloud"), mesh_dir));
  return world;
}

// The length of q is checked against k by validate_scene, which knows the arm.
TaskPoint read_task_point(const Field& field, bool is_via) {
  const FieldMap map =
      field.map(is_via ? Keys{"xyz", "yaw", "q", "payload", "stop"} : Keys{"xyz", "yaw", "q"});
  TaskPoint point;
  point.xyz_W = map.get("xyz").vector3();
  point.yaw = map.get("yaw").number_or(0.0);
  point.q = map.get("q").numbers_any();
  const Field payload = map.get("payload");
  if (payload.present()) point.payload = payload.number();
  const Field stop = map.get("stop");
  if (stop.present()) {
    const std::string text = stop.text();
    if (text != "true" && text != "false") stop.fail("expected true or false, got " + scene_detail::quote(text));
    point.stop = text == "true";
  }
  return point;
}

TaskDescription read_task(const Field& field) {
  const FieldMap map = field.map({"payload", "start", "via", "goal"});
  TaskDescription task;
  task.payload = map.get("payload").number_or(0.0);
  task.start = read_task_point(map.get("start"), false);
  for (const Field& via : map.get("via").list_or_empty()) {
    task.via.push_back(read_task_point(via, true));
  }
  task.goal = read_task_point(map.get("goal"), false);
  return task;
}

// The verdict of `expect` (its value or its map's `verdict`): true for feasible.
bool read_verdict(const Field& verdict, bool in_map) {
  const std::string text = verdict.text();
  if (text != "feasible" && text != "infeasible")
    verdict.fail("expected 'feasible' or 'infeasible'" + std::string(in_map ? "" : " or a map {verdict, constraint}") +
                 ", got " + scene_detail::quote(text));
  return text == "feasible";
}

// `expect: feasible`, `expect: infeasible`, or `expect: {verdict: ..., constraint: NAME}`.
// (Fields are never assigned to each other: yaml-cpp's Node::operator= rebinds the node.)
std::optional<SceneExpectation> read_expect(const Field& field) {
  if (!field.present()) return std::nullopt;
  SceneExpectation expect;
  if (!field.is_map()) {
    expect.feasible = read_verdict(field, false);
    return expect;
  }
  const FieldMap map = field.map({"verdict", "constraint"});
  expect.feasible = read_verdict(map.get("verdict"), true);
  const Field constraint = map.get("constraint");
  if (constraint.present()) {
    expect.constraint = constraint.text();
    if (expect.constraint.empty()) constraint.fail("must not be empty (omit it to accept any constraint)");
  }
  return expect;
}

// The boxes a scene with rotors leaves out get the rotors' extents (see ActuatorLimits).
void fill_rotor_extents(RobotDescription& robot) {
  if (robot.rotors.empty()) return;
  const RotorWrenchExtents extents = rotor_wrench_extents(robot.rotors);
  if (!robot.limits.thrust_given) {
    robot.limits.thrust_min = extents.thrust_min;
    robot.limits.thrust_max = extents.thrust_max;
  }
  if (!robot.limits.base_torque_given) robot.limits.base_torque_max = extents.base_torque_max;
}

Scene read_scene(const Field& root, const std::string& source) {
  if (!root.present()) throw SceneError(source, 0, 0, "", "the scene is empty");
  const FieldMap map = root.map({"name", "description", "gravity", "robot", "world", "task", "expect"});
  Scene scene;
  scene.source = source;
  scene.name = map.get("name").text();
  if (scene.name.empty()) map.get("name").fail("must not be empty");
  map.get("description").text_or("");  // free text for scene authors; only its type is checked
  scene.gravity = map.get("gravity").number_or(9.81);
  // Mesh and URDF files are found next to the scene file (the working directory for parsed text).
  const std::size_t slash = source.find_last_of('/');
  const std::string mesh_dir =
      source.empty() || source.front() == '<' || slash == std::string::npos ? "" : source.substr(0, slash + 1);
  scene.robot = read_robot(map.get("robot"), mesh_dir, source);
  scene.world = read_world(map.get("world"), mesh_dir);
  scene.task = read_task(map.get("task"));
  scene.expect = read_expect(map.get("expect"));
  return scene;
}

// Records where each document starts; nothing else of the event stream is needed.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;

  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

SceneError syntax_error(const std::string& source, const YAML::Mark& mark,
                        const std::string& problem) {
  const int line = mark.line >= 0 ? mark.line + 1 : 0;
  const int column = mark.column >= 0 ? mark.column + 1 : 0;
  return SceneError(source, line, column, "<syntax>", "invalid YAML: " + scene_detail::printable(problem));
}

// YAML text holds no NUL; yaml-cpp would take one for a UTF-16/32 encoding and report
// nonsense about the bytes after it.
void check_no_nul(const std::string& text, const std::string& source) {
  const std::size_t at = text.find('\0');
  if (at == std::string::npos) return;
  const std::size_t line_start = at == 0 ? 0 : text.rfind('\n', at - 1) + 1;  // npos + 1 = 0
  YAML::Mark mark;
  mark.pos = static_cast<int>(at);
  mark.line = static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  mark.column = static_cast<int>(at - line_start);
  throw syntax_error(source, mark, "a NUL byte (is this a text file?)");
}

// A scene is one document. YAML::LoadAll() cannot be used to check that: in yaml-cpp 0.7 a
// stray token it cannot place (e.g. a leading ',') makes every further document call return
// an empty document without consuming anything, so LoadAll loops forever (yaml-cpp issue
// #1040, fixed upstream by PR #1319). Walking the documents ourselves, a document that
// starts where the previous one started is that stuck state, reported as a syntax error.
void check_single_document(const std::string& text, const std::string& source) {
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DocumentStarts documents;
  while (documents.starts.size() < 2 && parser.HandleNextDocument(documents)) {
    const std::vector<YAML::Mark>& s = documents.starts;
    if (s.size() == 2 && s[0].pos == s[1].pos) {
      const std::size_t at = static_cast<std::size_t>(std::max(s[0].pos, 0));
      const std::string rest = at < text.size() ? text.substr(at, text.find('\n', at) - at) : "";
      throw syntax_error(source, s[0], "unexpected " + scene_detail::quote(rest));
    }
  }
  if (documents.starts.size() > 1) {
    throw syntax_error(source, documents.starts[1],
                       "a scene file holds one YAML document, this is a second one");
  }
}

// The first line whose indentation holds a tab, -1 when none does: YAML indents with spaces
// only, and yaml-cpp reports a tab as some other problem further on ("illegal map value").
int first_tab_indented_line(const std::string& text) {
  int line = 0;
  for (std::size_t start = 0; start < text.size(); ++line) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::size_t content = text.find_first_not_of(" \t", start);
    if (content != std::string::npos && content < end && text.find('\t', start) < content) return line;
    start = end + 1;
  }
  return -1;
}

// The document's root node; syntax errors carry yaml-cpp's own position, or the tab that
// caused them.
YAML::Node load_document(const std::string& text, const std::string& source) {
  try {
    check_no_nul(text, source);
    check_single_document(text, source);
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    if (const int tab_line = first_tab_indented_line(text); tab_line >= 0 && tab_line <= e.mark.line) {
      YAML::Mark mark;
      mark.line = tab_line;
      mark.column = 0;
      throw syntax_error(source, mark, "a tab in the indentation (YAML indents with spaces only)");
    }
    throw syntax_error(source, e.mark, e.msg);
  }
}

}  // namespace

Scene parse_scene(const std::string& yaml_text, const std::string& source) {
  try {
    scene_detail::ReadContext context{source, {}};
    Scene scene = read_scene(Field(load_document(yaml_text, source), context), source);
    scene_detail::validate_scene(scene, context.locations);
    fill_rotor_extents(scene.robot);
    return scene;
  } catch (const SceneError&) {
    throw;
  } catch (const std::exception& e) {
    // Nothing else should escape the reader; if yaml-cpp or the allocator still throws,
    // the caller gets the one exception type the API promises.
    throw SceneError(source, 0, 0, "", std::string("cannot read the scene: ") + e.what());
  }
}

Scene load_scene_file(const std::string& path) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw SceneError(path, 0, 0, "", "is a directory, not a scene file");
  }
  std::string text;
  try {
    text = read_text_file(path, kMaxSceneBytes, "scene file");
  } catch (const FileReadError& e) {
    throw SceneError(path, e.line(), e.column(), "", e.problem());
  }
  if (text.empty()) throw SceneError(path, 0, 0, "", "the file is empty");
  return parse_scene(text, path);
}

}  // namespace amflat
