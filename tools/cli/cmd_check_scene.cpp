#include "commands.hpp"

#include "amflat/model/hover.hpp"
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

struct NamedPoint {
  std::string name;
  const TaskPoint* point;
  double payload;  // kg in effect while hovering there
};

std::vector<NamedPoint> task_points(const Scene& scene) {
  std::vector<NamedPoint> points{{"start", &scene.task.start, scene.task.payload}};
  double payload = scene.task.payload;
  for (std::size_t i = 0; i < scene.task.via.size(); ++i) {
    if (scene.task.via[i].payload) payload = *scene.task.via[i].payload;
    points.push_back({"via[" + std::to_string(i) + "]", &scene.task.via[i], payload});
  }
  points.push_back({"goal", &scene.task.goal, payload});
  return points;
}

// Static-hover inputs at a task point against the actuator limits; returns the findings.
std::vector<std::string> hover_findings(Model& model, const NamedPoint& p) {
  set_payload_mass(model, p.payload);
  const ControlInput u = static_hover_input(model, p.point->q);
  const ActuatorLimits& lim = model.limits;
  std::vector<std::string> findings;
  char line[256];
  if (u.thrust > lim.thrust_max || u.thrust < lim.thrust_min) {
    std::snprintf(line, sizeof line, "%s: hover thrust %.3f N is outside the thrust limits [%.3f, %.3f] N",
                  p.name.c_str(), u.thrust, lim.thrust_min, lim.thrust_max);
    findings.push_back(line);
  }
  const char* axis = "xyz";
  for (int a = 0; a < 3; ++a) {
    if (std::abs(u.tau_B[a]) > lim.base_torque_max[a]) {
      std::snprintf(line, sizeof line, "%s: hover needs base torque tau_%c = %.4f N m, limit %.4f N m",
                    p.name.c_str(), axis[a], u.tau_B[a], lim.base_torque_max[a]);
      findings.push_back(line);
    }
  }
  for (int i = 0; i < model.dof(); ++i) {
    if (std::abs(u.tau_joints[i]) > model.joints[i].limits.tau_max) {
      std::snprintf(line, sizeof line, "%s: hover needs joint %d torque %.4f N m, limit %.4f N m", p.name.c_str(),
                    i + 1, u.tau_joints[i], model.joints[i].limits.tau_max);
      findings.push_back(line);
    }
  }
  return findings;
}

void print_summary(const Scene& scene, const Model& model) {
  const double g = scene.gravity;
  const double bare_mass = model.total_mass() - model.payload_mass;
  std::printf("scene         %s (%s)\n", scene.name.c_str(), scene.source.c_str());
  std::printf("arm           k = %d joints\n", model.dof());
  std::printf("mass          %.4f kg (base %.4f kg, arm %.4f kg), payload at start %.4f kg\n", bare_mass,
              model.bare_bodies[0].mass, bare_mass - model.bare_bodies[0].mass, model.payload_mass);
  std::printf("thrust        [%.3f, %.3f] N; hover at start %.3f N; thrust-to-weight %.3f\n",
              model.limits.thrust_min, model.limits.thrust_max, model.total_mass() * g,
              g > 0 ? model.limits.thrust_max / (model.total_mass() * g) : INFINITY);
  std::printf("tilt_max      %.4f rad (%.2f deg)\n", model.limits.tilt_max, model.limits.tilt_max * 180.0 / M_PI);
  std::printf("base torque   |tau| <= [%.3f, %.3f, %.3f] N m\n", model.limits.base_torque_max.x(),
              model.limits.base_torque_max.y(), model.limits.base_torque_max.z());
  for (int i = 0; i < model.dof(); ++i) {
    const JointLimits& j = model.joints[i].limits;
    std::printf("joint %d       q in [%.4f, %.4f] rad, |dq| <= %.3f rad/s, |tau| <= %.3f N m\n", i + 1, j.q_min,
                j.q_max, j.dq_max, j.tau_max);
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
  std::vector<std::string> findings;
  for (const NamedPoint& p : task_points(scene)) {
    const auto more = hover_findings(model, p);
    findings.insert(findings.end(), more.begin(), more.end());
  }
  if (findings.empty()) {
    std::printf("hover         feasible at start, via points and goal\n");
    return kExitOk;
  }
  for (const std::string& f : findings) std::printf("infeasible    %s\n", f.c_str());
  return kExitInfeasible;
}

}  // namespace amflat::cli
