// libFuzzer target for the scene loader: the input bytes are scene text.
//
// A finding is anything a user must never see from a scene file, whatever its bytes:
// - an exception other than SceneError, a crash, a sanitizer report, a hang, a huge allocation;
// - a SceneError whose message is not one readable line of bounded length;
// - an accepted scene that breaks what scenes/README.md promises (finite numbers, positive
//   masses and sizes, ordered limits, task points in bounds), checked here independently of
//   scene_validation.cpp so that a check it forgets is caught;
// - an accepted scene whose model (what `amflat check-scene` builds next) is not finite.
// Each finding prints what broke and aborts, so libFuzzer keeps the input as a crash and the
// replay test (replay_main.cpp) fails on it.
#include "amflat/model/hover.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

namespace {

using namespace amflat;

// Relative mesh paths resolve next to this (nonexistent) file, so the shipped scenes' meshes
// (scenes/meshes/) are found and the fuzzer gets past their obstacles.
const std::string kSource = std::string(AMFLAT_SOURCE_DIR) + "/scenes/fuzz_input.yaml";

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "scene_loader_fuzzer finding: %s\n", what.c_str());
  std::abort();
}

void require(bool holds, const std::string& what) {
  if (!holds) finding(what);
}

// ------------------------------------------------------------------- rejected scenes

// One line a terminal shows as is: the loader quotes and shortens every piece of input it
// repeats, so neither control characters nor a megabyte of input can reach the message.
void check_error_message(const SceneError& error) {
  const std::string message = error.what();
  constexpr std::size_t kMaxMessage = 1000;
  require(!message.empty() && !error.problem().empty(), "empty SceneError");
  require(message.size() <= kSource.size() + kMaxMessage,
          "SceneError message of " + std::to_string(message.size()) + " bytes");
  for (const char c : message) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      finding("control character in SceneError message: " + message);
    }
  }
  require(error.line() >= 0 && error.column() >= 0, "negative position: " + message);
}

// ------------------------------------------------------------------- accepted scenes

void check_finite(const Eigen::MatrixXd& values, const std::string& what) {
  require(values.allFinite(), what + " is not finite");
}

void check_positive(double value, const std::string& what) {
  require(value > 0.0 && std::isfinite(value), what + " = " + std::to_string(value) + " is not > 0");
}

void check_inertia(const Eigen::Matrix3d& inertia, const std::string& what) {
  check_finite(inertia, what);
  require(inertia.isApprox(inertia.transpose()), what + " is not symmetric");
  for (int i = 0; i < 3; ++i) check_positive(inertia(i, i), what + " diagonal");
}

void check_shape(const Shape& shape, const std::string& what) {
  switch (shape.type) {
    case Shape::Type::Box:
      for (int i = 0; i < 3; ++i) check_positive(shape.box_size(i), what + ".size");
      return;
    case Shape::Type::Mesh:
      // Only a regular file can be parsed later without blocking (FIFO) or never ending (device).
      require(std::filesystem::is_regular_file(shape.mesh_file), what + " mesh is not a regular file");
      for (int i = 0; i < 3; ++i) check_positive(shape.mesh_scale(i), what + ".scale");
      return;
    case Shape::Type::Sphere:
      check_positive(shape.radius, what + ".radius");
      return;
    case Shape::Type::Cylinder:
    case Shape::Type::Capsule:
      check_positive(shape.radius, what + ".radius");
      check_positive(shape.length, what + ".length");
      return;
  }
  finding(what + " has no known shape type");
}

void check_robot(const RobotDescription& robot) {
  check_positive(robot.base.mass, "robot.base.mass");
  check_inertia(robot.base.inertia_B, "robot.base.inertia");
  require(robot.base.collision.type != Shape::Type::Mesh, "a mesh as the base collision shape");
  check_shape(robot.base.collision, "robot.base.collision");

  const ActuatorLimits& limits = robot.limits;
  require(limits.thrust_min >= 0.0 && limits.thrust_min < limits.thrust_max &&
              std::isfinite(limits.thrust_max),
          "robot.limits.thrust out of order");
  require(limits.tilt_max > 0.0 && limits.tilt_max < M_PI / 2, "robot.limits.tilt_max out of range");
  for (int i = 0; i < 3; ++i) check_positive(limits.base_torque_max(i), "robot.limits.base_torque");

  check_finite(robot.arm.mount.xyz, "robot.arm.mount.xyz");
  check_finite(robot.arm.mount.rpy, "robot.arm.mount.rpy");
  check_finite(robot.payload_offset_k, "robot.payload.offset");
  require(robot.dof() <= kMaxArmJoints, "more than kMaxArmJoints links");
  for (const LinkDescription& link : robot.arm.links) {
    check_finite(Eigen::Vector4d(link.dh.a, link.dh.alpha, link.dh.d, link.dh.theta), "link dh");
    check_positive(link.mass, "link mass");
    check_finite(link.com_i, "link com");
    check_inertia(link.inertia_i, "link inertia");
    check_positive(link.radius, "link radius");
    require(link.limits.q_min < link.limits.q_max && std::isfinite(link.limits.q_min) &&
                std::isfinite(link.limits.q_max),
            "link limits.q out of order");
    check_positive(link.limits.dq_max, "link limits.dq");
    check_positive(link.limits.tau_max, "link limits.tau");
  }
}

void check_world(const WorldDescription& world) {
  check_finite(world.bounds_min, "world.bounds.min");
  check_finite(world.bounds_max, "world.bounds.max");
  require((world.bounds_min.array() < world.bounds_max.array()).all(), "world.bounds out of order");
  require(world.clearance >= 0.0 && std::isfinite(world.clearance), "world.clearance < 0");
  for (const Obstacle& obstacle : world.obstacles) {
    check_shape(obstacle.shape, "obstacle");
    check_finite(obstacle.placement.xyz, "obstacle xyz");
    check_finite(obstacle.placement.rpy, "obstacle rpy");
  }
}

void check_task_point(const Scene& scene, const TaskPoint& point, const std::string& what) {
  const WorldDescription& world = scene.world;
  require((point.xyz_W.array() >= world.bounds_min.array()).all() &&
              (point.xyz_W.array() <= world.bounds_max.array()).all(),
          what + ".xyz outside the world bounds");
  require(std::isfinite(point.yaw), what + ".yaw is not finite");
  require(point.q.size() == scene.robot.dof(), what + ".q does not match the arm");
  for (int i = 0; i < point.q.size(); ++i) {
    const JointLimits& limits = scene.robot.arm.links[static_cast<std::size_t>(i)].limits;
    require(point.q(i) >= limits.q_min && point.q(i) <= limits.q_max, what + ".q outside the joint limits");
  }
  if (point.payload) require(*point.payload >= 0.0 && std::isfinite(*point.payload), what + ".payload < 0");
}

void check_scene(const Scene& scene) {
  require(!scene.name.empty(), "empty name");
  require(scene.source == kSource, "source not kept");
  require(scene.gravity >= 0.0 && std::isfinite(scene.gravity), "gravity < 0");
  check_robot(scene.robot);
  check_world(scene.world);
  require(scene.task.payload >= 0.0 && std::isfinite(scene.task.payload), "task.payload < 0");
  check_task_point(scene, scene.task.start, "task.start");
  for (const TaskPoint& via : scene.task.via) check_task_point(scene, via, "task.via[]");
  check_task_point(scene, scene.task.goal, "task.goal");
  if (scene.expect) require(scene.expect->constraint.size() < 1000000, "expect.constraint");
}

// What `amflat check-scene` does next: the model, then the static hover at every task point
// with the payload in effect there. All of it must be finite for every accepted scene.
void check_model(const Scene& scene) {
  Model model = make_model(scene);
  double payload = scene.task.payload;
  auto check_hover = [&](const TaskPoint& point, const std::string& what) {
    if (point.payload) payload = *point.payload;
    set_payload_mass(model, payload);
    require(std::isfinite(model.total_mass()) && model.total_mass() > 0.0,
            what + ": total mass " + std::to_string(model.total_mass()));
    for (const RigidBodyInertia& body : model.bodies) {
      require(std::isfinite(body.mass) && body.com.allFinite() && body.inertia_com.allFinite(),
              what + ": a body's inertia is not finite");
    }
    ReducedTerms terms;
    compute_reduced_terms(model, point.q, terms);
    check_finite(terms.M, what + ": mass matrix");
    const ControlInput hover = static_hover_input(model, point.q);
    require(std::isfinite(hover.thrust) && hover.tau_B.allFinite() && hover.tau_joints.allFinite(),
            what + ": static hover input is not finite (thrust " + std::to_string(hover.thrust) + ")");
  };
  check_hover(scene.task.start, "task.start");
  for (const TaskPoint& via : scene.task.via) check_hover(via, "task.via[]");
  check_hover(scene.task.goal, "task.goal");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    Scene scene;
    try {
      scene = parse_scene(text, kSource);
    } catch (const SceneError& error) {
      check_error_message(error);
      return 0;
    }
    check_scene(scene);
    check_model(scene);
  } catch (const std::exception& e) {
    finding(std::string("exception escaped: ") + e.what());
  } catch (...) {
    finding("non-standard exception escaped");
  }
  return 0;
}
