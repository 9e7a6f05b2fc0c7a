#include "commands.hpp"

#include "amflat/plan/plan.hpp"

#include "amflat/model/model.hpp"
#include "amflat/collision/collision_checker.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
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
  std::printf("task          start, %zu via points, goal\n", scene.task.via.size());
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
  try {
    CollisionChecker world(scene);
  } catch (const std::runtime_error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  Model model = make_model(scene);
  print_summary(scene, model);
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
