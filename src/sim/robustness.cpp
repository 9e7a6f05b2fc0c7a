#include "amflat/sim/robustness.hpp"

#include "number_text.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <exception>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <thread>

namespace amflat {
namespace {

using detail::general;

void check_range(const char* name, double value, double low, double high) {
  if (!(value >= low && value <= high))
    throw std::invalid_argument(std::string(name) + " must be in [" + general(low) + ", " + general(high) + "], not " +
                                general(value));
}

}  // namespace

void check_robustness_options(const RobustnessOptions& o) {
  if (o.trials < 0 || o.trials > kMaxTrials)
    throw std::invalid_argument("trials must be in [0, " + std::to_string(kMaxTrials) + "], not " +
                                std::to_string(o.trials));
  const DisturbanceRanges& r = o.ranges;
  check_range("the mass error", r.mass_error, 0.0, 0.9);
  check_range("the CoM offset", r.com_offset, 0.0, 1.0);
  for (double noise : r.noise.values()) check_range("a noise level", noise, 0.0, 10.0);
  check_range("the wind", r.wind, 0.0, 50.0);
  check_range("the turbulence intensity", r.turbulence, 0.0, 2.0);
  check_range("the gust's correlation time", r.gust_time, 1e-3, 1e3);
  if (r.drag_area >= 0.0) check_range("the drag area", r.drag_area, 0.0, 100.0);
  else if (!std::isfinite(r.drag_area)) throw std::invalid_argument("the drag area must be finite");
  check_range("the motor lag", r.motor_lag, 0.0, 1.0);
  check_range("the joint drives' lag", r.joint_lag, 0.0, 1.0);
  check_range("the minimum success rate", o.min_success, 0.0, 1.0);
  check_range("the settle time", o.settle_time, 0.0, 1e4);
  if (o.jobs < 0 || o.jobs > 1024) throw std::invalid_argument("jobs must be in [0, 1024]");
}

Disturbances draw_trial(const Model& model, const DisturbanceRanges& r, unsigned seed) {
  // Its own stream per trial; the noise and the gust get theirs from d.seed.
  std::mt19937_64 rng(static_cast<std::uint64_t>(seed) * 0xD1B54A32D192ED03ULL + 0x74726961ULL);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Disturbances d;
  d.seed = seed;
  for (std::size_t i = 0; i < model.bare_bodies.size(); ++i) {
    d.body_mass_errors.push_back(r.mass_error * unit(rng));
    d.body_inertia_errors.push_back(r.mass_error * unit(rng));
  }
  d.payload_mass_error = r.mass_error * unit(rng);
  for (int i = 0; i < 3; ++i) d.base_com_offset_B[i] = r.com_offset * unit(rng);
  d.noise = r.noise;
  const double heading = M_PI * unit(rng);
  d.wind.mean_W = r.wind * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0.0);
  d.wind.gust_std = r.turbulence * r.wind;
  d.wind.gust_time = r.gust_time;
  d.wind.drag_area = r.drag_area;
  d.motor_lag = r.motor_lag;
  d.joint_lag = r.joint_lag;
  d.control_delay = r.control_delay;
  return d;
}

double base_drag_area(const Scene& scene) {
  const Shape& s = scene.robot.base.collision;
  switch (s.type) {
    case Shape::Type::Box: return std::max(s.box_size.x(), s.box_size.y()) * s.box_size.z();
    case Shape::Type::Sphere: return M_PI * s.radius * s.radius;
    case Shape::Type::Cylinder: return 2.0 * s.radius * s.length;
    case Shape::Type::Capsule: return 2.0 * s.radius * s.length + M_PI * s.radius * s.radius;
    case Shape::Type::Mesh: break;
  }
  return 0.0;
}

double trial_hold_time(const FlatTrajectory& desired, double settle_time, double hold_time) {
  double checked_from = desired.start_time() + settle_time;
  for (double e : desired.payload_events()) checked_from = std::max(checked_from, e + settle_time);
  return std::max(hold_time, checked_from + 0.5 - desired.end_time());
}

TrialOutcome trial_outcome(const ClosedLoopResult& run, unsigned seed, double settle_from, const TrackingTolerances& tube) {
  TrialOutcome out;
  out.seed = seed;
  const TrackingSummary& s = run.summary;
  std::string tube_failure;
  // A payload change is a new start for its mass error: the tube waits as long after it.
  const double settle = settle_from - (run.updates.empty() ? 0.0 : run.updates.front().t);
  double checked_from = settle_from;
  for (const UpdateRecord& u : run.updates) {
    const double com = u.errors.com.cwiseAbs().maxCoeff();
    out.max_com_error = std::max(out.max_com_error, com);
    if (u.payload_event) checked_from = std::max(checked_from, u.t + settle);
    if (u.t < checked_from) continue;
    const double joint = u.errors.joints.size() ? u.errors.joints.cwiseAbs().maxCoeff() : 0.0;
    out.com_error = std::max(out.com_error, com);
    out.yaw_error = std::max(out.yaw_error, std::abs(u.errors.yaw));
    out.joint_error = std::max(out.joint_error, joint);
    if (tube_failure.empty() && (!(com <= tube.position) || !(std::abs(u.errors.yaw) <= tube.angle) || !(joint <= tube.angle)))
      tube_failure = "the tube (" + general(tube.position) + " m, " + general(tube.angle) + " rad) is left at t = " +
                     general(u.t) + " s (CoM " + general(com) + " m, yaw " + general(std::abs(u.errors.yaw)) + " rad, joints " +
                     general(joint) + " rad)";
  }
  for (const std::vector<InputPeak>* list : {&s.peaks, &s.state_limits})
    for (const InputPeak& p : *list)
      if (std::isfinite(p.limit)) out.limits.push_back({p.name, p.unit, p.usage, p.peak, p.limit, p.time, seed});

  // The first reason in the order a user fixes them: the run, the limits, the tube.
  if (!s.completed) out.failure = s.failure;
  else if (!s.feasible_limits || s.thrust_clipped_updates > 0 || s.rotor_saturated_updates > 0 || s.relaxed_updates > 0) {
    for (const std::string& f : s.findings)
      if (f.find("beyond its limit") != std::string::npos || f.find("clipped") != std::string::npos ||
          f.find("could not be met") != std::string::npos) {
        out.failure = f;
        break;
      }
    if (out.failure.empty()) out.failure = "a limit was exceeded";
  } else if (!tube_failure.empty()) out.failure = tube_failure;
  out.success = out.failure.empty();
  // The kind, for counting: the failure without its times and counts.
  if (!s.completed) out.category = "the run ended early";
  else if (!tube_failure.empty() && out.failure == tube_failure) out.category = "the tube left";
  else if (!out.success) {
    const std::size_t colon = out.failure.find(':'), on = out.failure.find(" on ");
    out.category = colon != std::string::npos && colon < 20 ? out.failure.substr(0, colon)
                   : on != std::string::npos                ? out.failure.substr(0, on)
                                                            : out.failure;
  }
  return out;
}

RobustnessResult run_robustness_trials(const Model& model, const FlatTrajectory& desired, const ClfQpOptions& controller,
                                       const ClosedLoopOptions& closed_loop, const RobustnessOptions& options) {
  check_robustness_options(options);
  if (options.ranges.drag_area < 0.0)
    throw std::invalid_argument("the drag area is unresolved (negative): give base_drag_area(scene)");
  RobustnessResult result;
  result.ranges = options.ranges;
  result.min_success = options.min_success;
  result.settle_time = options.settle_time;
  result.tube = closed_loop.tolerances;
  result.trials = options.trials;
  if (options.trials == 0) return result;
  const auto start = std::chrono::steady_clock::now();
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const int jobs = std::min(options.trials, options.jobs > 0 ? options.jobs : static_cast<int>(cores));
  result.jobs = jobs;
  const double settle_from = desired.start_time() + options.settle_time;
  // The tube must have instants to check: a plan shorter than the settle time, or whose last
  // payload change comes within it of the end, hovers at its end until it has some.
  ClosedLoopOptions loop = closed_loop;
  loop.hold_time = trial_hold_time(desired, options.settle_time, closed_loop.hold_time);

  // The desired outputs and their maps, the same in every trial: computed once.
  const DesiredSchedule schedule = desired_schedule(model, desired, loop);
  std::vector<TrialOutcome> outcomes(static_cast<std::size_t>(options.trials));
  // Per trial and recorded instant: t and the largest CoM, yaw and joint errors (what the
  // envelope needs, not the whole samples).
  std::vector<std::vector<std::array<double, 4>>> samples(outcomes.size());
  std::vector<std::exception_ptr> errors(outcomes.size());
  std::atomic<int> next{0};
  auto work = [&]() {
    for (int i; (i = next.fetch_add(1)) < options.trials;) {
      const unsigned seed = static_cast<unsigned>(i + 1);
      try {
        ClosedLoopResult run =
            simulate_closed_loop(model, desired, controller, loop, draw_trial(model, options.ranges, seed), &schedule);
        outcomes[static_cast<std::size_t>(i)] = trial_outcome(run, seed, settle_from, loop.tolerances);
        std::vector<std::array<double, 4>>& trial = samples[static_cast<std::size_t>(i)];
        trial.reserve(run.samples.size());
        for (const ClosedLoopSample& sample : run.samples) {
          const TrackingErrors& e = sample.errors;
          trial.push_back({sample.actual.t, e.com.cwiseAbs().maxCoeff(), std::abs(e.yaw),
                            e.joints.size() ? e.joints.cwiseAbs().maxCoeff() : 0.0});
        }
      } catch (...) {
        errors[static_cast<std::size_t>(i)] = std::current_exception();
        next = options.trials;  // the rest would fail alike: stop
      }
    }
  };
  {
    std::vector<std::thread> threads;
    struct Joiner {
      std::vector<std::thread>& threads;
      ~Joiner() {
        for (std::thread& t : threads)
          if (t.joinable()) t.join();
      }
    } joiner{threads};
    for (int j = 1; j < jobs; ++j) threads.emplace_back(work);
    work();
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);

  // The figures over the trials.
  std::map<std::string, std::size_t> limit_index;
  std::map<std::string, int> failure_count;
  for (const TrialOutcome& o : outcomes) {
    if (o.success) ++result.successes;
    else {
      result.failed_seeds.push_back(o.seed);
      ++failure_count[o.category];
    }
    if (o.com_error > result.worst_com_error) result.worst_com_error = o.com_error, result.worst_com_seed = o.seed;
    result.worst_yaw_error = std::max(result.worst_yaw_error, o.yaw_error);
    result.worst_joint_error = std::max(result.worst_joint_error, o.joint_error);
    for (const LimitUse& use : o.limits) {
      auto [it, inserted] = limit_index.emplace(use.name, result.worst_limits.size());
      if (inserted) result.worst_limits.push_back(use);
      else if (use.usage > result.worst_limits[it->second].usage) result.worst_limits[it->second] = use;
    }
  }
  result.success_rate = static_cast<double>(result.successes) / options.trials;
  result.status = result.success_rate >= options.min_success ? "passed" : "failed";

  // The envelope over the longest run's instants, each the largest over the trials that reached
  // it (a trial that diverged ends early).
  const auto longest = std::max_element(samples.begin(), samples.end(),
                                        [](const auto& a, const auto& b) { return a.size() < b.size(); });
  for (std::size_t i = 0; i < longest->size(); ++i) {
    double com = 0.0, yaw = 0.0, joint = 0.0;
    for (const auto& s : samples) {
      if (i >= s.size()) continue;
      com = std::max(com, s[i][1]);
      yaw = std::max(yaw, s[i][2]);
      joint = std::max(joint, s[i][3]);
    }
    result.envelope.t.push_back((*longest)[i][0]);
    result.envelope.com.push_back(com);
    result.envelope.yaw.push_back(yaw);
    result.envelope.joint.push_back(joint);
  }
  result.outcomes = std::move(outcomes);

  result.verdict = std::to_string(result.successes) + " of " + std::to_string(result.trials) + " trials succeed (" +
                   general(100.0 * result.success_rate) + "%, at least " + general(100.0 * options.min_success) + "% needed)";
  // The limit the trials came closest to (or beyond), with its usage: what to relax first.
  const auto most_used = std::max_element(result.worst_limits.begin(), result.worst_limits.end(),
                                          [](const LimitUse& a, const LimitUse& b) { return a.usage < b.usage; });
  if (!result.failed_seeds.empty()) {
    const auto most = std::max_element(failure_count.begin(), failure_count.end(),
                                       [](const auto& a, const auto& b) { return a.second < b.second; });
    for (const TrialOutcome& o : result.outcomes)
      if (!o.success && o.category == most->first) {
        result.verdict += "; most often " + o.failure + " (trial " + std::to_string(o.seed) + ")";
        break;
      }
    if (most_used != result.worst_limits.end())
      result.verdict += "; the limit used most: " + most_used->name + " at " + general(100.0 * most_used->usage) +
                        "% (trial " + std::to_string(most_used->seed) + ")";
    // Saturated inputs come first in the chain of causes: name each one that reached its bound.
    std::string saturated;
    for (const LimitUse& u : result.worst_limits)
      if (u.usage >= 0.999 && u.usage <= 1.0 + 1e-9) saturated += (saturated.empty() ? "" : ", ") + u.name;
    if (!saturated.empty()) result.verdict += "; at their bounds: " + saturated;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace amflat
