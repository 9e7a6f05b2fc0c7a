#include "commands.hpp"

#include "amflat/plan/plan.hpp"

#include "amflat/model/model.hpp"
#include "amflat/collision/collision_checker.hpp"
#include "amflat/planning/waypoint_planner.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace amflat::cli {
namespace {

void print_summary(const Scene& scene, const Model& model) {
  const double g = scene.gravity;
  const double bare_mass = model.total_mass() - model.payload_mass;
  std::printf("scene         %s (%s)\n", scene.name.c_str(), scene.source.c_str());
  std::printf("arm           k = %d joints\n", model.dof());
  std::printf("mass          %.4f kg (base %.4f kg, arm %.4f kg), payload at start %.4f kg\n", bare_mass,
              model.bare_bodies[0].mass, bare_mass - model.bare_bodies[0].mass, model.payload_mass);
  const ActuatorLimits& l = scene.robot.limits;
  const char* from_rotors = " (the rotors' extents)";
  std::printf("thrust        [%.3f, %.3f] N%s; hover at start %.3f N; thrust-to-weight %.3f\n", l.thrust_min,
              l.thrust_max, l.thrust_given ? "" : from_rotors, model.total_mass() * g,
              g > 0 ? l.thrust_max / (model.total_mass() * g) : INFINITY);
  for (std::size_t i = 0; i < scene.robot.rotors.size(); ++i) {
    const RotorDescription& r = scene.robot.rotors[i];
    std::printf("rotor %zu       at [%.4f, %.4f, %.4f] m, %s, thrust [%.3f, %.3f] N, torque coefficient %.4f m\n", i + 1,
                r.xyz_B.x(), r.xyz_B.y(), r.xyz_B.z(), r.spin == RotorDescription::Spin::Cw ? "cw" : "ccw",
                r.thrust_min, r.thrust_max, r.torque_coefficient);
  }
  std::printf("tilt_max      %.4f rad (%.2f deg), the total tilt\n", l.tilt_max, l.tilt_max * 180.0 / M_PI);
  std::printf("base torque   |tau| <= [%.3f, %.3f, %.3f] N m%s\n", l.base_torque_max.x(), l.base_torque_max.y(),
              l.base_torque_max.z(), l.base_torque_given ? "" : from_rotors);
  if (std::isfinite(l.speed_max)) std::printf("speed         |v| <= %.3f m/s\n", l.speed_max);
  if (std::isfinite(l.body_rate_roll_pitch_max) || std::isfinite(l.body_rate_yaw_max))
    std::printf("body rates    |(w_x, w_y)| <= %.3f rad/s, |w_z| <= %.3f rad/s\n", l.body_rate_roll_pitch_max,
                l.body_rate_yaw_max);
  for (int i = 0; i < model.dof(); ++i) {
    const JointLimits& j = model.joints[i].limits;
    std::printf("joint %d       q in [%.4f, %.4f] rad, |dq| <= %.3f rad/s, |tau| <= %.3f N m", i + 1, j.q_min, j.q_max,
                j.dq_max, j.tau_max);
    if (std::isfinite(j.ddq_max)) std::printf(", |ddq| <= %.3f rad/s^2", j.ddq_max);
    std::printf("\n");
  }
  std::printf("world         %zu obstacles in [%.2f, %.2f, %.2f] .. [%.2f, %.2f, %.2f] m\n",
              scene.world.obstacles.size(), scene.world.bounds_min.x(), scene.world.bounds_min.y(),
              scene.world.bounds_min.z(), scene.world.bounds_max.x(), scene.world.bounds_max.y(),
              scene.world.bounds_max.z());
  for (const auto& map : scene.world.maps)
    std::printf("map           %s: %zu occupied voxels (%zu points) at %.3f m, in [%.2f, %.2f, %.2f] .. [%.2f, %.2f, %.2f] m\n",
                map->field.c_str(), map->voxels.size(), map->points_W.size(), map->resolution, map->min_W.x(),
                map->min_W.y(), map->min_W.z(), map->max_W.x(), map->max_W.y(), map->max_W.z());
  std::printf("task          start, %zu via points, goal\n", scene.task.via.size());
}

// Likely unit mistakes: values that are valid but almost certainly not meant.
std::vector<std::string> unit_warnings(const Scene& scene, const Model& model) {
  std::vector<std::string> out;
  constexpr double kTurn = 2.0 * M_PI;
  for (int i = 0; i < model.dof(); ++i) {
    const ArmJoint& joint = model.joints[static_cast<std::size_t>(i)];
    const std::string link = "robot.arm.links[" + std::to_string(i) + "]";
    if (std::abs(joint.limits.q_min) > kTurn || std::abs(joint.limits.q_max) > kTurn)
      out.push_back(link + ".limits.q: [" + short_number(joint.limits.q_min) + ", " + short_number(joint.limits.q_max) +
                    "] goes beyond 2 pi: degrees where radians are meant?");
    const LinkDescription& given = scene.robot.arm.links[static_cast<std::size_t>(i)];
    if (given.placement) continue;  // a URDF joint: no DH angles written
    for (const auto& [name, value] : {std::pair{"theta", given.dh.theta}, {"alpha", given.dh.alpha}})
      if (std::abs(value) > kTurn)
        out.push_back(link + ".dh." + name + ": " + short_number(value) + " rad is beyond 2 pi: degrees where radians are meant?");
  }
  const Eigen::Vector3d world = scene.world.bounds_max - scene.world.bounds_min;
  for (std::size_t i = 0; i < scene.world.obstacles.size(); ++i) {
    const Shape& s = scene.world.obstacles[i].shape;
    const double smallest = s.type == Shape::Type::Box       ? s.box_size.minCoeff()
                            : s.type == Shape::Type::Sphere  ? 2.0 * s.radius
                            : s.type == Shape::Type::Mesh    ? 0.0
                                                             : std::min(2.0 * s.radius, s.length);
    if (smallest > world.maxCoeff())
      out.push_back("world.obstacles[" + std::to_string(i) + "] (line " + std::to_string(scene.world.obstacles[i].line) +
                    "): even its smallest extent, " + short_number(smallest) + " m, is larger than the world (" +
                    short_number(world.maxCoeff()) + " m): millimetres where metres are meant?");
  }
  const double weight = model.total_mass() * scene.gravity;
  if (weight > 100.0 * scene.robot.limits.thrust_max)
    out.push_back("the robot weighs " + short_number(weight) + " N, over 100 times the thrust limit of " +
                  short_number(scene.robot.limits.thrust_max) + " N: grams where kilograms are meant?");
  return out;
}

// Each task point's hover: its base and, with an arm, its end effector (the last link's tip).
void print_task_points(const Scene& scene, const Model& model) {
  std::vector<std::pair<std::string, const TaskPoint*>> points = {{"task.start", &scene.task.start}};
  for (std::size_t i = 0; i < scene.task.via.size(); ++i) points.push_back({"task.via[" + std::to_string(i) + "]", &scene.task.via[i]});
  points.push_back({"task.goal", &scene.task.goal});
  for (const auto& [name, point] : points) {
    std::printf("%-13s base at [%.4f, %.4f, %.4f] m, yaw %.4f rad", name.c_str(), point->xyz_W.x(), point->xyz_W.y(),
                point->xyz_W.z(), point->yaw);
    if (model.dof() > 0) {
      const Eigen::Vector3d tip = link_capsules(model, hover_configuration(point->xyz_W, point->yaw, point->q)).back().b_W;
      std::printf(", end effector at [%.4f, %.4f, %.4f] m", tip.x(), tip.y(), tip.z());
    }
    std::printf("\n");
  }
}

}  // namespace

int run_check_scene(const CheckSceneOptions& options) {
  Scene scene;
  try {
    scene = load_scene_file(options.scene_path);
  } catch (const SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  // Mesh files are parsed when the collision world is built: build it here too.
  std::optional<CollisionChecker> world;
  try {
    world.emplace(scene);
  } catch (const std::runtime_error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  Model model = make_model(scene);
  print_summary(scene, model);
  print_task_points(scene, model);
  for (const std::string& w : unit_warnings(scene, model)) std::printf("warning       %s\n", w.c_str());
  // What plan refuses before planning: a task point in collision or closer than
  // world.clearance (plan's default; --tilt-allowance asks for more).
  const std::vector<TaskPointProblem> problems = task_point_problems(scene, *world, scene.world.clearance);
  for (const TaskPointProblem& p : problems) {
    std::string where;
    if (p.obstacle >= 0 && static_cast<std::size_t>(p.obstacle) < scene.world.obstacles.size()) where = " (obstacle " + std::to_string(p.obstacle) + " is at " + scene.source + ":" +
                                 std::to_string(scene.world.obstacles[static_cast<std::size_t>(p.obstacle)].line) + ")";
    std::printf("infeasible    %s%s\n", p.message.c_str(), where.c_str());
  }
  if (!problems.empty()) return kExitInfeasible;
  std::printf("task points   clear of the obstacles by world.clearance (%g m) and of the arm itself\n",
              scene.world.clearance);
  const std::vector<std::string> findings = hover_failures(scene, LimitReserves{0.0, 0.0, 0.0}, HoverPoints::EveryTaskPoint);
  if (!findings.empty()) {
    for (const std::string& f : findings) std::printf("infeasible    %s\n", f.c_str());
    return kExitInfeasible;
  }
  std::printf("hover         feasible at start, via points and goal\n");
  // What `amflat plan` will say at its first stage, with its default reserve.
  const LimitReserves reserves = OptimizerOptions{}.reserves;
  const double reserve = reserves.actuator;
  for (const std::string& f : hover_failures(scene, reserves))
    std::printf("plan          infeasible with the default actuator reserve of %g %%: %s\n", 100.0 * reserve, f.c_str());
  return kExitOk;
}

}  // namespace amflat::cli
