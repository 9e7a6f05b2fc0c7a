// Scene loader: the shipped scene reads back exactly, every error class is reported with
// the source, line, column, field path and a clear problem, and no input crashes it.
#include "amflat/scene/scene_loader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <random>
#include <string>

#include <sys/stat.h>

namespace amflat {
namespace {

const std::string kSource = "test.yaml";

// A valid scene. Values differ between the two links and between start and goal so that each
// test can edit one of them by a unique piece of text without moving any line.
const std::string kScene = R"(name: test_scene
gravity: 9.81
robot:
  base:
    mass: 2.7
    inertia: [0.03, 0.03, 0.05]
    collision: {type: cylinder, radius: 0.3, length: 0.1}
  limits:
    thrust: [2.0, 80.0]
    tilt_max: 0.6
    base_torque: [4.0, 4.0, 2.0]
  arm:
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.25, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.125, 0, 0]
        inertia: [1.0e-4, 1.3e-3, 1.3e-3]
        radius: 0.02
        limits: {q: [-2.8, 2.8], dq: 4.0, tau: 6.0}
      - dh: {a: 0.2, d: 0.01}
        mass: 0.26
        com: [-0.1, 0, 0]
        inertia: [1.1e-4, 8.5e-4, 8.5e-4]
        radius: 0.021
        limits: {q: [-2.5, 2.6], dq: 4.5, tau: 6.5}
  payload: {offset: [0, 0, 0.01]}
world:
  bounds: {min: [-5, -5, 0], max: [5, 5, 4]}
  obstacles:
    - {type: box, size: [1, 1, 2], xyz: [2, 0, 1], rpy: [0, 0, 0]}
    - {type: sphere, radius: 0.5, xyz: [0, 2, 1.5]}
    - {type: cylinder, radius: 0.2, length: 3.0, xyz: [-2, 0, 1.5]}
    - {type: capsule, radius: 0.1, length: 1.0, xyz: [0, -2, 1]}
task:
  payload: 0.0
  start: {xyz: [0, 0, 1], yaw: 0.0, q: [-1.2, 0.6]}
  via:
    - {xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], payload: 0.5}
  goal: {xyz: [3, 3, 1.2], yaw: 1.0, q: [-1.1, 0.7]}
)";

// kScene with the single occurrence of `from` replaced by `to`.
std::string edit(const std::string& from, const std::string& to, const std::string& text = kScene) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "no '" << from << "' in the scene";
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "'" << from << "' is not unique";
  if (at == std::string::npos) return text;
  return text.substr(0, at) + to + text.substr(at + from.size());
}

struct Position {
  int line = 0;
  int column = 0;
};

// 1-based line and column of the first occurrence of `needle` in `text`.
Position position_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << "no '" << needle << "' in the scene";
  if (at == std::string::npos) return {};
  const std::size_t newline = at == 0 ? std::string::npos : text.rfind('\n', at - 1);
  const std::size_t line_start = newline == std::string::npos ? 0 : newline + 1;
  const auto end = text.begin() + static_cast<std::ptrdiff_t>(at);
  Position p;
  p.line = 1 + static_cast<int>(std::count(text.begin(), end, '\n'));
  p.column = 1 + static_cast<int>(at - line_start);
  return p;
}

// what() of the SceneError that `load` throws; "" (and a test failure) when it does not.
template <class Load>
std::string message_of(Load&& load) {
  try {
    load();
  } catch (const SceneError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no SceneError";
  return "";
}

// Parses `yaml`, which must fail at the first occurrence of `at`, naming `field` and
// containing each of `words`.
void expect_error(const std::string& yaml, const std::string& at, const std::string& field,
                  std::initializer_list<std::string> words) {
  const Position where = position_of(yaml, at);
  try {
    parse_scene(yaml, kSource);
    ADD_FAILURE() << "no error; expected " << field << " at '" << at << "'";
  } catch (const SceneError& e) {
    const std::string message = e.what();
    const std::string prefix = kSource + ":" + std::to_string(where.line) + ":" +
                               std::to_string(where.column) + ": " +
                               (field.empty() ? "" : field + ": ");
    EXPECT_EQ(message.rfind(prefix, 0), 0u) << "expected prefix: " << prefix << "\n  got: " << message;
    EXPECT_EQ(e.file(), kSource);
    EXPECT_EQ(e.line(), where.line) << message;
    EXPECT_EQ(e.column(), where.column) << message;
    EXPECT_EQ(e.field(), field) << message;
    for (const std::string& word : words) {
      EXPECT_NE(message.find(word), std::string::npos) << "no '" << word << "' in: " << message;
    }
  }
}

// ------------------------------------------------------------------- reading valid scenes

TEST(SceneLoader, PaperDeliveryFileReadsBack) {
  const std::string path = std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml";
  const Scene s = load_scene_file(path);
  EXPECT_EQ(s.name, "paper_delivery");
  EXPECT_EQ(s.source, path);
  EXPECT_DOUBLE_EQ(s.gravity, 9.81);

  const RobotDescription& r = s.robot;
  EXPECT_DOUBLE_EQ(r.base.mass, 2.7);
  EXPECT_TRUE(r.base.inertia_B.isApprox(Eigen::Vector3d(0.03, 0.03, 0.05).asDiagonal().toDenseMatrix()));
  EXPECT_EQ(r.base.collision.type, Shape::Type::Cylinder);
  EXPECT_DOUBLE_EQ(r.base.collision.radius, 0.3);
  EXPECT_DOUBLE_EQ(r.base.collision.length, 0.1);
  EXPECT_DOUBLE_EQ(r.limits.thrust_min, 2.0);
  EXPECT_DOUBLE_EQ(r.limits.thrust_max, 80.0);
  EXPECT_DOUBLE_EQ(r.limits.tilt_max, 0.6);
  EXPECT_EQ(r.limits.base_torque_max, Eigen::Vector3d(4.0, 4.0, 2.0));
  EXPECT_EQ(r.arm.mount.xyz, Eigen::Vector3d(0, 0, -0.05));
  EXPECT_EQ(r.arm.mount.rpy, Eigen::Vector3d(1.5707963, 0, 0));
  EXPECT_EQ(r.payload_offset_k, Eigen::Vector3d::Zero());

  ASSERT_EQ(r.dof(), 2);
  const double lengths[2] = {0.25, 0.2};
  const Eigen::Vector3d coms[2] = {{-0.125, 0, 0}, {-0.1, 0, 0}};
  const Eigen::Vector3d inertias[2] = {{1e-4, 1.3e-3, 1.3e-3}, {1e-4, 8.5e-4, 8.5e-4}};
  for (int i = 0; i < 2; ++i) {
    const LinkDescription& link = r.arm.links[static_cast<std::size_t>(i)];
    EXPECT_DOUBLE_EQ(link.dh.a, lengths[i]);
    EXPECT_EQ(link.dh.alpha, 0.0);
    EXPECT_EQ(link.dh.d, 0.0);
    EXPECT_EQ(link.dh.theta, 0.0);
    EXPECT_DOUBLE_EQ(link.mass, 0.25);
    EXPECT_EQ(link.com_i, coms[i]);
    EXPECT_EQ(link.inertia_i, Eigen::Matrix3d(inertias[i].asDiagonal()));
    EXPECT_DOUBLE_EQ(link.radius, 0.02);
    EXPECT_DOUBLE_EQ(link.limits.q_min, -2.8);
    EXPECT_DOUBLE_EQ(link.limits.q_max, 2.8);
    EXPECT_DOUBLE_EQ(link.limits.dq_max, 4.0);
    EXPECT_DOUBLE_EQ(link.limits.tau_max, 6.0);
  }

  const WorldDescription& w = s.world;
  EXPECT_EQ(w.bounds_min, Eigen::Vector3d(-5, -5, 0));
  EXPECT_EQ(w.bounds_max, Eigen::Vector3d(5, 5, 4));
  ASSERT_EQ(w.obstacles.size(), 4u);
  EXPECT_EQ(w.obstacles[0].shape.type, Shape::Type::Box);
  EXPECT_EQ(w.obstacles[0].shape.box_size, Eigen::Vector3d(1, 1, 2));
  EXPECT_EQ(w.obstacles[0].placement.xyz, Eigen::Vector3d(2, 0, 1));
  EXPECT_EQ(w.obstacles[1].shape.type, Shape::Type::Sphere);
  EXPECT_DOUBLE_EQ(w.obstacles[1].shape.radius, 0.5);
  EXPECT_EQ(w.obstacles[1].placement.xyz, Eigen::Vector3d(0, 2, 1.5));
  EXPECT_EQ(w.obstacles[1].placement.rpy, Eigen::Vector3d::Zero());
  EXPECT_EQ(w.obstacles[2].shape.type, Shape::Type::Cylinder);
  EXPECT_DOUBLE_EQ(w.obstacles[2].shape.length, 3.0);
  EXPECT_EQ(w.obstacles[3].shape.type, Shape::Type::Capsule);
  EXPECT_DOUBLE_EQ(w.obstacles[3].shape.radius, 0.1);
  EXPECT_DOUBLE_EQ(w.obstacles[3].shape.length, 1.0);

  const TaskDescription& t = s.task;
  EXPECT_EQ(t.payload, 0.0);
  EXPECT_EQ(t.start.xyz_W, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(t.start.yaw, 0.0);
  EXPECT_EQ(t.start.q, Eigen::Vector2d(-1.2, 0.6));
  EXPECT_FALSE(t.start.payload.has_value());
  ASSERT_EQ(t.via.size(), 1u);
  EXPECT_EQ(t.via[0].xyz_W, Eigen::Vector3d(1, 1, 1.5));
  EXPECT_DOUBLE_EQ(t.via[0].yaw, 0.5);
  EXPECT_EQ(t.via[0].q, Eigen::Vector2d(-0.3, 0.2));
  ASSERT_TRUE(t.via[0].payload.has_value());
  EXPECT_DOUBLE_EQ(*t.via[0].payload, 0.5);
  EXPECT_EQ(t.goal.xyz_W, Eigen::Vector3d(3, 3, 1.2));
  EXPECT_DOUBLE_EQ(t.goal.yaw, 1.0);
  EXPECT_EQ(t.goal.q, Eigen::Vector2d(-1.2, 0.6));
}

TEST(SceneLoader, InlineSceneReadsBackWithDefaults) {
  const Scene s = parse_scene(kScene, kSource);
  EXPECT_EQ(s.source, kSource);
  const LinkDescription& link = s.robot.arm.links[1];
  EXPECT_DOUBLE_EQ(link.dh.a, 0.2);
  EXPECT_DOUBLE_EQ(link.dh.d, 0.01);
  EXPECT_EQ(link.dh.alpha, 0.0);  // omitted -> 0
  EXPECT_EQ(link.dh.theta, 0.0);
  EXPECT_DOUBLE_EQ(link.limits.q_min, -2.5);
  EXPECT_DOUBLE_EQ(link.limits.q_max, 2.6);
  EXPECT_EQ(s.robot.payload_offset_k, Eigen::Vector3d(0, 0, 0.01));
  EXPECT_EQ(s.world.obstacles[2].placement.rpy, Eigen::Vector3d::Zero());
}

TEST(SceneLoader, InertiaNineNumbersAreRowMajor) {
  const Scene s = parse_scene(
      edit("inertia: [0.03, 0.03, 0.05]",
           "inertia: [0.03, 0.001, 0.002, 0.001, 0.04, 0.003, 0.002, 0.003, 0.05]"),
      kSource);
  Eigen::Matrix3d expected;
  expected << 0.03, 0.001, 0.002, 0.001, 0.04, 0.003, 0.002, 0.003, 0.05;
  EXPECT_EQ(s.robot.base.inertia_B, expected);
}

TEST(SceneLoader, InertiaNestedThreeByThree) {
  const Scene s = parse_scene(
      edit("inertia: [0.03, 0.03, 0.05]",
           "inertia: [[0.03, 0, -0.001], [0, 0.035, 0], [-0.001, 0, 0.05]]"),
      kSource);
  Eigen::Matrix3d expected;
  expected << 0.03, 0, -0.001, 0, 0.035, 0, -0.001, 0, 0.05;
  EXPECT_EQ(s.robot.base.inertia_B, expected);
}

TEST(SceneLoader, PlainMultirotorHasNoArmAndNoQ) {
  std::string yaml = kScene.substr(0, kScene.find("  arm:")) +
                     kScene.substr(kScene.find("  payload: {offset"));
  yaml = edit(", q: [-1.2, 0.6]", "", yaml);
  yaml = edit(", q: [-0.3, 0.2]", ", q: []", yaml);  // empty is as good as absent
  yaml = edit(", q: [-1.1, 0.7]", "", yaml);
  const Scene s = parse_scene(yaml, kSource);
  EXPECT_EQ(s.robot.dof(), 0);
  EXPECT_EQ(s.robot.arm.mount.xyz, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.task.start.q.size(), 0);
  EXPECT_EQ(s.task.via[0].q.size(), 0);
}

TEST(SceneLoader, OptionalFieldsDefault) {
  std::string yaml = edit("gravity: 9.81\n", "description: free text, ignored\n");
  yaml = edit("  payload: 0.0\n", "", yaml);
  yaml = edit("    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}\n", "", yaml);
  yaml = edit("start: {xyz: [0, 0, 1], yaw: 0.0,", "start: {xyz: [0, 0, 1],", yaml);
  yaml = edit("  obstacles:\n", "  obstacles:\n  # none\n", yaml);
  const Scene s = parse_scene(yaml, kSource);
  EXPECT_DOUBLE_EQ(s.gravity, 9.81);
  EXPECT_EQ(s.task.payload, 0.0);
  EXPECT_EQ(s.task.start.yaw, 0.0);
  EXPECT_EQ(s.robot.arm.mount.xyz, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.robot.arm.mount.rpy, Eigen::Vector3d::Zero());
}

TEST(SceneLoader, NullOptionalIsAbsentAndAliasesWork) {
  std::string yaml = edit("  via:\n    - {xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], payload: 0.5}\n",
                          "  via:\n");
  yaml = edit("limits: {q: [-2.8, 2.8], dq: 4.0, tau: 6.0}",
              "limits: &joint {q: [-2.8, 2.8], dq: 4.0, tau: 6.0}", yaml);
  yaml = edit("limits: {q: [-2.5, 2.6], dq: 4.5, tau: 6.5}", "limits: *joint", yaml);
  const Scene s = parse_scene(yaml, kSource);
  EXPECT_TRUE(s.task.via.empty());
  EXPECT_DOUBLE_EQ(s.robot.arm.links[1].limits.q_min, -2.8);
  EXPECT_DOUBLE_EQ(s.robot.arm.links[1].limits.tau_max, 6.0);
}

// ------------------------------------------------------------------- file-level errors

TEST(SceneErrors, MessageFormatOmitsUnknownPosition) {
  EXPECT_STREQ(SceneError("f.yaml", 3, 7, "a.b", "bad").what(), "f.yaml:3:7: a.b: bad");
  EXPECT_STREQ(SceneError("f.yaml", 3, 0, "a.b", "bad").what(), "f.yaml:3: a.b: bad");
  EXPECT_STREQ(SceneError("f.yaml", 0, 0, "a.b", "bad").what(), "f.yaml: a.b: bad");
  EXPECT_STREQ(SceneError("f.yaml", 0, 0, "", "bad").what(), "f.yaml: bad");
}

TEST(SceneErrors, MissingFile) {
  const std::string path = "/nonexistent/amflat/none.yaml";
  EXPECT_EQ(message_of([&] { load_scene_file(path); }),
            path + ": cannot open the file (No such file or directory)");
}

TEST(SceneErrors, EmptyFileAndDirectory) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string path = (dir / "amflat_test_empty_scene.yaml").string();
  std::ofstream(path).close();
  EXPECT_EQ(message_of([&] { load_scene_file(path); }), path + ": the file is empty");
  std::remove(path.c_str());
  EXPECT_EQ(message_of([&] { load_scene_file(dir.string()); }),
            dir.string() + ": is a directory, not a scene file");
}

TEST(SceneErrors, EmptyOrCommentOnlyText) {
  for (const char* text : {"", "# only a comment\n", "~\n", "---\n...\n"}) {
    EXPECT_EQ(message_of([&] { parse_scene(text, kSource); }), kSource + ": the scene is empty");
  }
}

TEST(SceneErrors, SyntaxErrorCarriesYamlPosition) {
  const std::string yaml = edit("base_torque: [4.0, 4.0, 2.0]", "base_torque: [4.0, 4.0, 2.0");
  try {
    parse_scene(yaml, kSource);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "<syntax>");
    EXPECT_GT(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find("invalid YAML"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(kSource + ":" + std::to_string(e.line()) + ":", 0), 0u);
  }
}

// yaml-cpp 0.7's LoadAll() loops forever on a stray leading ',' (its issue #1040).
TEST(SceneErrors, StrayCommaIsASyntaxErrorNotAHang) {
  expect_error("," + kScene, ",name", "<syntax>", {"invalid YAML", "unexpected ',name: test_scene'"});
  expect_error(kScene + "---\n,\n", "---\n,", "<syntax>", {"invalid YAML", "one YAML document"});
}

TEST(SceneErrors, SeveralDocuments) {
  expect_error(kScene + "---\nname: other\n", "---\nname: other", "<syntax>",
               {"invalid YAML", "one YAML document"});
}

TEST(SceneErrors, TopLevelNotAMap) {
  expect_error("- name\n- robot\n", "- name", "", {"expected a map", "got a list of 2 values"});
}

// ----------------------------------------------------------------- structural errors

TEST(SceneErrors, MissingRequiredField) {
  expect_error(edit("    mass: 2.7\n", ""), "inertia: [0.03", "robot.base.mass",
               {"required field is missing", "expected a number"});
}

TEST(SceneErrors, MissingName) {
  expect_error(edit("name: test_scene\n", ""), "gravity", "name", {"required field is missing"});
}

TEST(SceneErrors, MissingTask) {
  const std::string yaml = kScene.substr(0, kScene.find("task:"));
  expect_error(yaml, "name", "task", {"required field is missing", "expected a map"});
}

TEST(SceneErrors, NullValueForRequiredField) {
  expect_error(edit("tilt_max: 0.6", "tilt_max:"), "tilt_max", "robot.limits.tilt_max",
               {"has no value", "expected a number"});
}

TEST(SceneErrors, UnknownKeyNamesItAndListsAllowed) {
  expect_error(edit("    mass: 2.7", "    mas: 2.7"), "mas: 2.7", "robot.base.mas",
               {"unknown field 'mas'", "did you mean 'mass'?", "allowed here: mass, inertia, collision"});
}

TEST(SceneErrors, DuplicateKey) {
  expect_error(edit("tilt_max: 0.6\n", "tilt_max: 0.6\n    tilt_max: 0.7\n"), "tilt_max: 0.7",
               "robot.limits.tilt_max", {"duplicate key 'tilt_max'", "first written on line 10"});
}

TEST(SceneErrors, FieldThatDoesNotApplyToTheShape) {
  expect_error(edit("{type: sphere, radius: 0.5,", "{type: sphere, radius: 0.5, size: [1, 1, 1],"),
               "size: [1, 1, 1]", "world.obstacles[1].size",
               {"unknown field 'size' for a sphere", "allowed here: type, radius, xyz, rpy"});
}

TEST(SceneErrors, MergeKeysAreNotSupported) {
  const std::string yaml = edit("  base:\n    mass: 2.7", "  base:\n    <<: {mass: 2.7}");
  expect_error(yaml, "<<", "robot.base.<<", {"merge keys"});
}

TEST(SceneErrors, NotANumber) {
  expect_error(edit("tilt_max: 0.6", "tilt_max: abc"), "abc", "robot.limits.tilt_max",
               {"expected a number, got 'abc'"});
}

TEST(SceneErrors, ListWhereNumberExpected) {
  expect_error(edit("gravity: 9.81", "gravity: [0, 0, -9.81]"), "[0, 0, -9.81]", "gravity",
               {"expected a number, got a list of 3 values"});
}

TEST(SceneErrors, NonFiniteNumbers) {
  expect_error(edit("yaw: 0.5", "yaw: .nan"), ".nan", "task.via[0].yaw",
               {"must be a finite number", "'.nan'"});
  expect_error(edit("com: [-0.1, 0, 0]", "com: [-0.1, -.inf, 0]"), "-.inf",
               "robot.arm.links[1].com[1]", {"must be a finite number", "'-.inf'"});
}

TEST(SceneErrors, WrongArrayLength) {
  expect_error(edit("xyz: [3, 3, 1.2]", "xyz: [3, 3]"), "[3, 3]", "task.goal.xyz",
               {"expected 3 numbers, got 2"});
  expect_error(edit("thrust: [2.0, 80.0]", "thrust: [2.0, 40.0, 80.0]"), "[2.0, 40.0, 80.0]",
               "robot.limits.thrust", {"expected 2 numbers, got 3"});
}

TEST(SceneErrors, InertiaWithWrongCount) {
  expect_error(edit("inertia: [1.1e-4, 8.5e-4, 8.5e-4]", "inertia: [1.1e-4, 8.5e-4, 8.5e-4, 0]"),
               "[1.1e-4, 8.5e-4, 8.5e-4, 0]", "robot.arm.links[1].inertia",
               {"3 numbers (diagonal), 9 numbers (row-major) or a 3x3 nested list", "got 4 values"});
}

TEST(SceneErrors, UnknownObstacleType) {
  expect_error(edit("type: cylinder, radius: 0.2", "type: cone, radius: 0.2"), "cone",
               "world.obstacles[2].type",
               {"unknown shape type 'cone'", "(expected box, sphere, cylinder, capsule, mesh)"});
}

TEST(SceneErrors, MeshIsNotABaseShape) {
  expect_error(edit("collision: {type: cylinder, radius: 0.3, length: 0.1}", "collision: {type: mesh, radius: 0.3}"),
               "mesh", "robot.base.collision.type",
               {"unknown shape type 'mesh'", "(expected box, sphere, cylinder, capsule)"});
}

TEST(SceneErrors, MapWhereListExpected) {
  expect_error(edit("  via:\n    - {xyz: [1, 1, 1.5]", "  via:\n      {xyz: [1, 1, 1.5]"),
               "{xyz: [1, 1, 1.5]", "task.via", {"expected a list, got a map"});
}

TEST(SceneErrors, ViaOnlyFieldOnStart) {
  expect_error(edit("yaw: 0.0, q: [-1.2, 0.6]}", "yaw: 0.0, q: [-1.2, 0.6], payload: 1}"),
               "payload: 1}", "task.start.payload",
               {"unknown field 'payload'", "allowed here: xyz, yaw, q"});
}

// ---------------------------------------------------------------------- expect

TEST(SceneLoader, ExpectIsOptionalAndTakesAVerdictOrAMap) {
  EXPECT_FALSE(parse_scene(kScene, kSource).expect.has_value());
  EXPECT_FALSE(parse_scene(edit("gravity: 9.81\n", "gravity: 9.81\nexpect:\n"), kSource).expect.has_value());

  const Scene feasible = parse_scene(edit("gravity: 9.81\n", "gravity: 9.81\nexpect: feasible\n"), kSource);
  ASSERT_TRUE(feasible.expect.has_value());
  EXPECT_TRUE(feasible.expect->feasible);
  EXPECT_EQ(feasible.expect->constraint, "");

  const Scene infeasible = parse_scene(edit("gravity: 9.81\n", "gravity: 9.81\nexpect: infeasible\n"), kSource);
  ASSERT_TRUE(infeasible.expect.has_value());
  EXPECT_FALSE(infeasible.expect->feasible);

  const Scene with_constraint =
      parse_scene(kScene + "expect: {verdict: infeasible, constraint: thrust_max}\n", kSource);
  ASSERT_TRUE(with_constraint.expect.has_value());
  EXPECT_FALSE(with_constraint.expect->feasible);
  EXPECT_EQ(with_constraint.expect->constraint, "thrust_max");

  const Scene block = parse_scene(kScene + "expect:\n  verdict: feasible\n", kSource);
  ASSERT_TRUE(block.expect.has_value());
  EXPECT_TRUE(block.expect->feasible);
  EXPECT_EQ(block.expect->constraint, "");

  const Scene shipped = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/blocked.yaml");
  ASSERT_TRUE(shipped.expect.has_value());
  EXPECT_FALSE(shipped.expect->feasible);
  EXPECT_EQ(shipped.expect->constraint, "waypoints");
}

TEST(SceneErrors, BadExpectations) {
  expect_error(kScene + "expect: feasable\n", "feasable", "expect",
               {"expected 'feasible' or 'infeasible' or a map {verdict, constraint}, got 'feasable'"});
  expect_error(kScene + "expect: [feasible]\n", "[feasible]", "expect", {"expected a text string, got a list"});
  expect_error(kScene + "expect: {verdict: maybe}\n", "maybe", "expect.verdict",
               {"expected 'feasible' or 'infeasible', got 'maybe'"});
  expect_error(kScene + "expect: {constraint: tau1}\n", "{constraint", "expect.verdict",
               {"required field is missing"});
  expect_error(kScene + "expect: {verdict: feasible, constrain: tau1}\n", "constrain:", "expect.constrain",
               {"unknown field 'constrain'", "did you mean 'constraint'?", "allowed here: verdict, constraint"});
  expect_error(kScene + "expect: {verdict: infeasible, constraint: ''}\n", "''", "expect.constraint",
               {"must not be empty"});
  expect_error(kScene + "expect: {verdict: infeasible, constraint: [a, b]}\n", "[a, b]", "expect.constraint",
               {"expected a text string"});
  expect_error(kScene + "expect: feasible\nexpect: infeasible\n", "expect: infeasible", "expect",
               {"duplicate key 'expect'"});
}

// ------------------------------------------------------------------- physical errors

TEST(SceneErrors, NonPositiveBaseMass) {
  expect_error(edit("mass: 2.7", "mass: -2.7"), "-2.7", "robot.base.mass",
               {"must be > 0 (got -2.7)"});
}

TEST(SceneErrors, ZeroLinkMass) {
  expect_error(edit("mass: 0.26", "mass: 0"), "0\n        com: [-0.1", "robot.arm.links[1].mass",
               {"must be > 0 (got 0)"});
}

TEST(SceneErrors, NegativePayloads) {
  expect_error(edit("payload: 0.5}", "payload: -0.5}"), "-0.5}", "task.via[0].payload",
               {"must be >= 0 (got -0.5)"});
  expect_error(edit("payload: 0.0", "payload: -1"), "-1\n", "task.payload", {"must be >= 0 (got -1)"});
}

TEST(SceneErrors, NonPositiveShapeSizes) {
  expect_error(edit("radius: 0.3", "radius: -0.3"), "-0.3", "robot.base.collision.radius",
               {"must be > 0 (got -0.3)"});
  expect_error(edit("size: [1, 1, 2]", "size: [1, -1, 2]"), "-1, 2]", "world.obstacles[0].size[1]",
               {"must be > 0 (got -1)"});
  expect_error(edit("length: 1.0", "length: 0"), "0, xyz: [0, -2", "world.obstacles[3].length",
               {"must be > 0 (got 0)"});
}

TEST(SceneErrors, NonPositiveLinkRadius) {
  expect_error(edit("radius: 0.021", "radius: 0"), "0\n        limits: {q: [-2.5",
               "robot.arm.links[1].radius", {"must be > 0 (got 0)"});
}

TEST(SceneErrors, NegativeDhOffsetsAreFine) {
  EXPECT_NO_THROW(parse_scene(edit("dh: {a: 0.2, d: 0.01}", "dh: {a: -0.2, d: -0.01}"), kSource));
}

TEST(SceneErrors, InertiaNotSymmetric) {
  expect_error(edit("inertia: [0.03, 0.03, 0.05]",
                    "inertia: [0.03, 0.001, 0, 0.002, 0.03, 0, 0, 0, 0.05]"),
               "[0.03, 0.001", "robot.base.inertia",
               {"not symmetric", "I_xy = 0.001 but I_yx = 0.002"});
}

TEST(SceneErrors, InertiaNotPositiveDefinite) {
  expect_error(edit("inertia: [1.1e-4, 8.5e-4, 8.5e-4]", "inertia: [[1e-4, 0, 0], [0, -2e-3, 0], [0, 0, 1.3e-3]]"),
               "[[1e-4", "robot.arm.links[1].inertia",
               {"not positive definite", "eigenvalues -0.002, 0.0001, 0.0013"});
}

TEST(SceneErrors, InertiaViolatesTriangleInequality) {
  expect_error(edit("inertia: [1.0e-4, 1.3e-3, 1.3e-3]", "inertia: [1.0e-4, 1.3e-3, 1.5e-3]"),
               "[1.0e-4, 1.3e-3, 1.5e-3]", "robot.arm.links[0].inertia",
               {"triangle inequality", "0.0001 + 0.0013 < 0.0015"});
  // A thin rod sits exactly on the boundary (I1 = 0 + I2 = I3 in the limit) and is accepted.
  EXPECT_NO_THROW(parse_scene(edit("inertia: [1.0e-4, 1.3e-3, 1.3e-3]",
                                   "inertia: [1.0e-4, 1.3e-3, 1.4e-3]"),
                              kSource));
}

TEST(SceneErrors, ThrustLimits) {
  expect_error(edit("thrust: [2.0, 80.0]", "thrust: [-1.0, 80.0]"), "[-1.0, 80.0]",
               "robot.limits.thrust", {"minimum thrust must be >= 0", "got [-1, 80]"});
  expect_error(edit("thrust: [2.0, 80.0]", "thrust: [80.0, 80.0]"), "[80.0, 80.0]",
               "robot.limits.thrust", {"minimum thrust must be < maximum thrust"});
}

TEST(SceneErrors, TiltMaxOutOfRange) {
  expect_error(edit("tilt_max: 0.6", "tilt_max: 1.6"), "1.6", "robot.limits.tilt_max",
               {"must be in (0, pi/2)", "got 1.6"});
  expect_error(edit("tilt_max: 0.6", "tilt_max: 0"), "0\n    base_torque", "robot.limits.tilt_max",
               {"must be in (0, pi/2)"});
}

TEST(SceneErrors, BaseTorqueNotPositive) {
  expect_error(edit("base_torque: [4.0, 4.0, 2.0]", "base_torque: [4.0, 4.0, 0.0]"), "0.0]\n  arm:",
               "robot.limits.base_torque[2]", {"must be > 0 (got 0)"});
}

TEST(SceneErrors, JointLimitsOutOfOrder) {
  expect_error(edit("q: [-2.5, 2.6]", "q: [2.6, -2.5]"), "[2.6, -2.5]",
               "robot.arm.links[1].limits.q", {"lower limit must be < upper limit", "[2.6, -2.5]"});
}

TEST(SceneErrors, JointRateAndTorqueNotPositive) {
  expect_error(edit("dq: 4.5", "dq: 0"), "0, tau: 6.5", "robot.arm.links[1].limits.dq",
               {"must be > 0 (got 0)"});
  expect_error(edit("tau: 6.0", "tau: -6"), "-6}", "robot.arm.links[0].limits.tau",
               {"must be > 0 (got -6)"});
}

TEST(SceneErrors, WorldBoundsOutOfOrder) {
  expect_error(edit("max: [5, 5, 4]", "max: [5, -5, 4]"), "{min: [-5", "world.bounds",
               {"min must be < max on every axis", "y: min -5, max -5"});
}

TEST(SceneErrors, JointValueOutsideLimits) {
  expect_error(edit("q: [-1.1, 0.7]", "q: [-1.1, 2.7]"), "2.7]}", "task.goal.q[1]",
               {"2.7 rad is outside the joint limits [-2.5, 2.6]", "robot.arm.links[1].limits.q"});
}

TEST(SceneErrors, QLengthDoesNotMatchArm) {
  expect_error(edit("q: [-1.2, 0.6]", "q: [-1.2, 0.6, 0.1]"), "[-1.2, 0.6, 0.1]", "task.start.q",
               {"has 3 values but the arm has k = 2 links"});
  expect_error(edit(", q: [-0.3, 0.2]", ""), "{xyz: [1, 1, 1.5]", "task.via[0].q",
               {"has 0 values but the arm has k = 2 links"});
}

TEST(SceneErrors, MoreLinksThanSupported) {
  // Nine copies of the first link (q values are checked only after the arm itself).
  const std::string link = R"(      - dh: {a: 0.25, alpha: 0.0, d: 0.0, theta: 0.0}
        mass: 0.25
        com: [-0.125, 0, 0]
        inertia: [1.0e-4, 1.3e-3, 1.3e-3]
        radius: 0.02
        limits: {q: [-2.8, 2.8], dq: 4.0, tau: 6.0}
)";
  std::string nine;
  for (int i = 0; i < 9; ++i) nine += link;
  const std::size_t begin = kScene.find("      - dh:");
  const std::size_t end = kScene.find("  payload: {offset");
  const std::string yaml = kScene.substr(0, begin) + nine + kScene.substr(end);
  expect_error(yaml, "- dh:", "robot.arm.links", {"has 9 links; amflat supports at most 8"});
}

TEST(SceneErrors, QGivenWithoutArm) {
  std::string yaml = kScene.substr(0, kScene.find("  arm:")) +
                     kScene.substr(kScene.find("  payload: {offset"));
  expect_error(yaml, "[-1.2, 0.6]", "task.start.q", {"has 2 values but the arm has k = 0 links"});
}

TEST(SceneErrors, NegativeGravity) {
  expect_error(edit("gravity: 9.81", "gravity: -9.81"), "-9.81", "gravity",
               {"must be >= 0 (got -9.81)", "world z is up"});
}

TEST(SceneErrors, TaskPointOutsideWorldBounds) {
  expect_error(edit("xyz: [1, 1, 1.5]", "xyz: [1, 1, 4.5]"), "[1, 1, 4.5]", "task.via[0].xyz",
               {"(1, 1, 4.5) is outside the world bounds", "z must be in [0, 4]"});
  expect_error(edit("start: {xyz: [0, 0, 1]", "start: {xyz: [0, -6, 1]"), "[0, -6, 1]",
               "task.start.xyz", {"outside the world bounds", "y must be in [-5, 5]"});
}

// ------------------------------------------------------------------------- robustness

// Whatever the bytes, parse_scene either returns a Scene or throws SceneError.
void expect_only_scene_errors(const std::string& text) {
  try {
    parse_scene(text, kSource);
  } catch (const SceneError&) {
  } catch (const std::exception& e) {
    ADD_FAILURE() << "escaped: " << e.what() << "\n--- input ---\n" << text;
  }
}

TEST(SceneRobustness, HostileInputs) {
  for (const char* text :
       {"a: &x [*x]\n", "name: &n [*n]\nrobot: *n\n", "robot: {base: &b {mass: *b}}\n",
        "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[",
        "? [a, b]\n: 1\n", "name: x\nrobot: 3\n", "\t", "%YAML 1.1\n---\n", "*undefined\n",
        "name: x\nrobot:\n  base:\n    mass: !!binary aGVsbG8=\n", "\xff\xfe\x00", "{{{{}}}}",
        "name: x\nrobot: {base: {mass: 1, inertia: [[1, 2, 3], 4, 5]}}\n",
        "name: x\nrobot: {base: {mass: 1, inertia: [[1, 2], [3], []]}}\n"}) {
    expect_only_scene_errors(text);
  }
  expect_only_scene_errors(std::string(5000, '[') + std::string(5000, ']'));
}

// ------------------------------------------- fuzzer findings (tests/fuzz/regressions/)

// What the terminal would show of `message` is all of it: no control characters.
void expect_printable(const std::string& message) {
  for (const char c : message) {
    EXPECT_FALSE(static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
        << "control character " << int(c) << " in: " << message;
  }
}

// yaml-cpp took a lone NUL for a UTF-32 text and reported an escape made of its own
// end-of-stream byte (0x04).
TEST(SceneFuzzFindings, NulByteIsNamedWhereItIs) {
  const std::string yaml = kScene.substr(0, 20) + std::string(1, '\0') + kScene.substr(20);
  const Position where = position_of(kScene, kScene.substr(20));
  try {
    parse_scene(yaml, kSource);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "<syntax>");
    EXPECT_EQ(e.line(), where.line);
    EXPECT_EQ(e.column(), where.column);
    EXPECT_EQ(e.problem(), "invalid YAML: a NUL byte (is this a text file?)");
  }
  EXPECT_EQ(message_of([] { parse_scene(std::string(1, '\0'), kSource); }),
            kSource + ":1:1: <syntax>: invalid YAML: a NUL byte (is this a text file?)");
}

// yaml-cpp repeats the character after a backslash as is, here a control character.
TEST(SceneFuzzFindings, YamlSyntaxMessageHasNoControlCharacters) {
  const std::string message = message_of([] { parse_scene("name: \"\\\x01\"\n", kSource); });
  EXPECT_NE(message.find("<syntax>: invalid YAML: unknown escape character: ?"), std::string::npos) << message;
  expect_printable(message);
}

// An unknown key's field path repeated the key as written: control characters and all of
// a long key. The path shows it like the problem's quote does.
TEST(SceneFuzzFindings, UnknownKeyInFieldPathIsShortenedAndPrintable) {
  const std::string control_key = "\x13: 1\n";
  try {
    parse_scene(control_key, kSource);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "?");
    EXPECT_EQ(e.problem().rfind("unknown field '?'; allowed here: name, description", 0), 0u) << e.what();
    expect_printable(e.what());
  }
  const std::string long_key(500, 'k');  // YAML limits a plain key to 1024 characters
  try {
    parse_scene(edit("    mass: 2.7", "    " + long_key + ": 2.7"), kSource);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.field(), "robot.base." + std::string(40, 'k') + "...");
    EXPECT_LT(std::string(e.what()).size(), 300u) << e.what();
  }
}

std::string with_mesh_file(const std::string& file) {
  return edit("    - {type: sphere, radius: 0.5, xyz: [0, 2, 1.5]}",
              "    - {type: mesh, file: \"" + file + "\", xyz: [0, 2, 1.5]}");
}

// Opening a FIFO named as a mesh file blocked the loader until a writer came (forever); a
// device such as /dev/zero was accepted and left for assimp.
TEST(SceneFuzzFindings, MeshFileMustBeARegularFile) {
  const std::string fifo = (std::filesystem::temp_directory_path() / "amflat_test_mesh_fifo.stl").string();
  std::remove(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_error(with_mesh_file(fifo), "\"" + fifo, "world.obstacles[1].file",
               {"cannot read the mesh file '" + fifo + "' (not a regular file)"});
  std::remove(fifo.c_str());
  expect_error(with_mesh_file("/dev/zero"), "\"/dev/zero", "world.obstacles[1].file",
               {"cannot read the mesh file '/dev/zero' (not a regular file)"});
  expect_error(with_mesh_file("/"), "\"/\"", "world.obstacles[1].file",
               {"cannot read the mesh file '/' (a directory)"});
  expect_error(with_mesh_file("/nonexistent/m.stl"), "\"/nonexistent", "world.obstacles[1].file",
               {"cannot read the mesh file '/nonexistent/m.stl' (No such file or directory)"});
}

// The mesh path went into the message as written: control characters, and all of it.
TEST(SceneFuzzFindings, MeshPathInMessageIsPrintableAndBounded) {
  const std::string message = message_of([] { parse_scene(with_mesh_file("/tmp/a\\tb\\x01.stl"), kSource); });
  EXPECT_NE(message.find("cannot read the mesh file '/tmp/a?b?.stl'"), std::string::npos) << message;
  expect_printable(message);
  const std::string long_path = "/" + std::string(5000, 'd') + "/boulder.stl";
  const std::string long_message = message_of([&] { parse_scene(with_mesh_file(long_path), kSource); });
  EXPECT_NE(long_message.find("'..." + std::string(188, 'd') + "/boulder.stl' (File name too long)"),
            std::string::npos) << long_message;
  EXPECT_LT(long_message.size(), 400u);
  expect_error(with_mesh_file("/tmp/a\\0b.stl"), "\"/tmp/a", "world.obstacles[1].file",
               {"cannot read the mesh file '/tmp/a?b.stl' (the path holds a NUL character)"});
}

// Finite but huge values passed every check and overflowed the model built next: a 1e308 kg
// base hovers on an infinite thrust, a 1e200 m link gives an infinite mass matrix.
TEST(SceneFuzzFindings, NumbersBeyondOneBillionAreRejected) {
  expect_error(edit("mass: 2.7", "mass: 1e308"), "1e308", "robot.base.mass",
               {"must be at most 1e9 in magnitude (got '1e308')", "SI quantities"});
  expect_error(edit("a: 0.25,", "a: -1e200,"), "-1e200", "robot.arm.links[0].dh.a",
               {"must be at most 1e9 in magnitude (got '-1e200')"});
  expect_error(edit("bounds: {min: [-5, -5, 0]", "bounds: {min: [-5, -1.0000001e9, 0]"), "-1.0000001e9",
               "world.bounds.min[1]", {"must be at most 1e9 in magnitude"});
  const Scene at_bound = parse_scene(edit("thrust: [2.0, 80.0]", "thrust: [2.0, 1e9]"), kSource);
  EXPECT_EQ(at_bound.robot.limits.thrust_max, 1e9);
}

TEST(SceneRobustness, TruncatedAndMutatedScenes) {
  for (std::size_t n = 0; n <= kScene.size(); n += 3) expect_only_scene_errors(kScene.substr(0, n));
  std::mt19937 random(12345);  // fixed seed: failures must reproduce
  const std::string alphabet = "[]{}:,-&*!|>'\"#?\n .0123456789eaxyz";
  for (int round = 0; round < 1500; ++round) {
    std::string text = kScene;
    for (int edits = 0; edits < 3; ++edits) {
      const std::size_t at = random() % text.size();
      text[at] = alphabet[random() % alphabet.size()];
    }
    expect_only_scene_errors(text);
  }
}

}  // namespace
}  // namespace amflat
