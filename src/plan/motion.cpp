#include "amflat/plan/plan.hpp"
#include "plan_detail.hpp"

#include "amflat/parallel/parallel_for.hpp"

#include "amflat/collision/collision_checker.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/limits/limit_set.hpp"
#include "amflat/model/hover.hpp"
#include "amflat/model/rotation.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>


namespace amflat {

using namespace plan_detail;

namespace {

RobotConfiguration configuration(const FlatnessMap& map) {
  return {map.p_WB, map.R_WB, map.q};
}

}  // namespace

namespace plan_detail {

// The dynamic motion against the obstacles and itself at dt.
CollisionRound check_motion(const Scene& scene, CollisionChecker& checker, const PolynomialFlatTrajectory& trajectory,
                            double dt) {
  Model model = make_model(scene);
  CollisionRound round;
  round.min_clearance = std::numeric_limits<double>::infinity();
  const double clearance = scene.world.clearance;
  const std::vector<double>& knots = trajectory.com().knots();
  const std::vector<double>& durations = trajectory.com().durations();
  std::map<int, std::pair<double, double>> too_close;  // segment -> (smallest distance, its u)
  const int steps = std::max(1, static_cast<int>(std::ceil(trajectory.end_time() / dt)));
  for (int i = 0; i <= steps; ++i) {
    const double t = std::min(trajectory.end_time(), i * dt);
    set_payload_mass(model, trajectory.payload_at(t));
    const FlatnessMap map = flatness_pose(model, trajectory.at(t));
    if (map.singularity != Singularity::None) continue;  // the audit names it
    const RobotConfiguration x = configuration(map);
    // Overlaps (the checker's -1 markers) count as distance 0: no penetration depth is computed.
    const double obstacle = checker.obstacle_count() > 0 ? std::max(0.0, checker.obstacle_separation(x))
                                                         : std::numeric_limits<double>::infinity();
    const double self = checker.self_separation(x);
    const double distance = std::min(obstacle, self < 0.0 ? 0.0 : std::numeric_limits<double>::infinity());
    if (distance < round.min_clearance) {
      round.min_clearance = distance;
      round.time = t;
      if (self < 0.0) round.closest = "a self-collision of the robot";
      else if (obstacle > 0.0) round.closest = describe(checker.closest_obstacle(x), scene);
      else round.closest = describe(checker.first_contact(x), scene) + " in contact";
    }
    if (distance < clearance) {
      const int segment = trajectory.com().segment_at(t);
      // A sample on a knot belongs to both segments that meet there.
      for (int s : {segment, std::abs(t - knots[segment]) < 1e-12 && segment > 0 ? segment - 1 : segment}) {
        const double u = std::clamp((t - knots[s]) / durations[s], 0.0, 1.0);
        auto [it, inserted] = too_close.try_emplace(s, distance, u);
        if (!inserted && distance < it->second.first) it->second = {distance, u};
      }
    }
  }
  for (const auto& [segment, closest] : too_close) {
    round.segments.push_back(segment);
    round.closest_u.push_back(closest.second);
  }
  return round;
}

}  // namespace plan_detail

std::vector<TrajectorySample> sample_trajectory(const Scene& scene, const FlatTrajectory& trajectory, double dt,
                                               int threads) {
  if (!(dt > 0.0)) throw std::invalid_argument("the sampling interval must be positive");
  const Model model = make_model(scene);
  const double t0 = trajectory.start_time(), t1 = trajectory.end_time();
  // Uniform intervals that end at the end (the trajectory file's grid, which the optimizer's
  // fine check samples too).
  const long steps = uniform_steps(t1 - t0, dt);
  const double step = (t1 - t0) / static_cast<double>(steps);
  std::vector<TrajectorySample> samples(static_cast<std::size_t>(steps) + 1);
  parallel_for(samples.size(), thread_count(threads, samples.size()), [&](std::size_t begin, std::size_t end, int) {
    Model own = model;  // set_payload_mass changes it
    for (std::size_t i = begin; i < end; ++i) {
      const double t = static_cast<long>(i) == steps ? t1 : t0 + static_cast<double>(i) * step;
      const double payload = trajectory.payload_at(t);
      set_payload_mass(own, payload);
      const FlatnessMap map = flatness_map(own, trajectory.at(t));
      if (map.singularity != Singularity::None)
        throw std::runtime_error("the trajectory is singular (" + std::string(to_string(map.singularity)) + ") at t = " +
                                 format(t) + " s");
      samples[i] = to_trajectory_sample(map, t, payload);
    }
  });
  if (!scene.robot.rotors.empty()) fill_rotor_thrusts(LimitSet(scene), samples);
  return samples;
}

}  // namespace amflat
