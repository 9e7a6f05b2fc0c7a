#include "amflat/plan/plan.hpp"
#include "plan_detail.hpp"

#include "amflat/parallel/parallel_for.hpp"

#include "amflat/collision/collision_checker.hpp"
#include "amflat/collision/separation_sweep.hpp"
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
  const std::size_t count = static_cast<std::size_t>(std::max(1, static_cast<int>(std::ceil(trajectory.end_time() / dt)))) + 1;
  std::vector<double> t(count);
  std::vector<RobotConfiguration> x(count);
  std::vector<char> regular(count, 0);
  for (std::size_t i = 0; i < count; ++i) {
    t[i] = std::min(trajectory.end_time(), static_cast<double>(i) * dt);
    set_payload_mass(model, trajectory.payload_at(t[i]));
    const FlatnessMap map = flatness_pose(model, trajectory.at(t[i]));
    regular[i] = map.singularity == Singularity::None;  // the audit names a singular one
    if (regular[i]) x[i] = configuration(map);
  }
  // The segments a sample belongs to (one on a knot belongs to both that meet there).
  auto segments_of = [&](std::size_t i) {
    const int segment = trajectory.com().segment_at(t[i]);
    return std::array<int, 2>{segment, std::abs(t[i] - knots[segment]) < 1e-12 && segment > 0 ? segment - 1 : segment};
  };
  const double reach = robot_reach(scene, model);
  const double inf = std::numeric_limits<double>::infinity();
  // A singular sample is never measured, and bounds nothing: as if infinitely far.
  auto between = [&](std::size_t m, std::size_t i, bool self) {
    if (!regular[m] || !regular[i]) return inf;
    return self ? self_displacement_bound(x[m], x[i], reach) : displacement_bound(x[m], x[i], reach);
  };
  // Self overlaps first (each counts as distance 0), then the obstacles where they can change
  // the minimum or a segment's closest sample below the clearance.
  std::vector<double> self(count, inf), obstacle(count, inf);
  if (regular[0] && !std::isinf(checker.self_separation(x[0])))
    sweep_separations(
        count, [&](std::size_t i) { return regular[i] ? self[i] = checker.self_separation(x[i]) : inf; },
        [&](std::size_t m, std::size_t i) { return between(m, i, true); },
        [&](std::size_t i, double lower) { return regular[i] && lower <= 0.0; });
  double best = inf;
  std::vector<double> segment_best(durations.size(), inf);
  auto record = [&](std::size_t i, double distance) {
    best = std::min(best, distance);
    if (distance < clearance)
      for (int s : segments_of(i)) segment_best[static_cast<std::size_t>(s)] = std::min(segment_best[static_cast<std::size_t>(s)], distance);
  };
  for (std::size_t i = 0; i < count; ++i)
    if (self[i] < 0.0) record(i, 0.0);
  const std::vector<char> measured = sweep_separations(
      count,
      [&](std::size_t i) {
        if (!regular[i] || self[i] < 0.0) return inf;
        // Overlaps (the checker's -1 markers) count as distance 0: no penetration depth is computed.
        obstacle[i] = checker.obstacle_count() > 0 ? std::max(0.0, checker.obstacle_separation(x[i])) : inf;
        record(i, obstacle[i]);
        return obstacle[i];
      },
      [&](std::size_t m, std::size_t i) { return between(m, i, false); },
      [&](std::size_t i, double lower) {
        if (!regular[i] || self[i] < 0.0) return false;
        if (lower <= best) return true;
        if (!(lower < clearance)) return false;
        for (int s : segments_of(i))
          if (lower <= segment_best[static_cast<std::size_t>(s)]) return true;
        return false;
      });
  std::map<int, std::pair<double, double>> too_close;  // segment -> (smallest distance, its u)
  for (std::size_t i = 0; i < count; ++i) {
    if (!regular[i] || !(measured[i] || self[i] < 0.0)) continue;  // a skipped sample changes nothing below
    const double distance = std::min(obstacle[i], self[i] < 0.0 ? 0.0 : inf);
    if (distance < round.min_clearance) {
      round.min_clearance = distance;
      round.time = t[i];
      if (self[i] < 0.0) round.closest = "a self-collision of the robot";
      else if (obstacle[i] > 0.0) round.closest = describe(checker.closest_obstacle(x[i]), scene);
      else round.closest = describe(checker.first_contact(x[i]), scene) + " in contact";
    }
    if (distance < clearance)
      for (int s : segments_of(i)) {
        const double u = std::clamp((t[i] - knots[s]) / durations[s], 0.0, 1.0);
        auto [it, inserted] = too_close.try_emplace(s, distance, u);
        if (!inserted && distance < it->second.first) it->second = {distance, u};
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
