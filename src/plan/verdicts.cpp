#include "amflat/plan/plan.hpp"
#include "plan_detail.hpp"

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
namespace plan_detail {

std::string format(double value, int digits) {
  std::ostringstream out;
  out.precision(digits);
  out << value;
  return out.str();
}

// Two numbers compared in a message, with enough digits (from 4) that unequal ones read
// unequal: "needs 1.4222 N m, beyond 1.4219", never "1.422, beyond 1.422".
std::pair<std::string, std::string> format_apart(double a, double b) {
  for (int digits = 4; digits < 17; ++digits)
    if (a == b || format(a, digits) != format(b, digits)) return {format(a, digits), format(b, digits)};
  return {format(a, 17), format(b, 17)};
}

namespace {

std::string describe_violation(const BoundViolation& v) {
  if (v.constraint == "singularity")
    return "the trajectory reaches a singularity of the flatness map (free fall or a tilt of pi/2) at t = " +
           format(v.time) + " s";
  const auto [value, bound] = format_apart(v.value, v.bound);
  return v.constraint + ": reaches " + value + " at t = " + format(v.time) + " s, beyond its bound " + bound +
         " (with the reserve)";
}

}  // namespace

std::string place_in_plan(const Scene& scene, const std::vector<TrajectoryKnot>& knots, const std::vector<double>& times,
                          double t) {
  if (knots.size() < 2 || times.size() != knots.size()) return "";
  const int legs = static_cast<int>(scene.task.via.size()) + 1;
  auto task_point = [&](int boundary) {
    return boundary <= 0 ? std::string("task.start")
                         : boundary >= legs ? std::string("task.goal") : "task.via[" + std::to_string(boundary - 1) + "]";
  };
  // The goal's knots: from the first that has the last one's configuration (a payload change
  // at the goal adds a hover knot after it), the rest of the plan is at the goal.
  std::size_t goal = knots.size() - 1;
  while (goal > 1 && same_configuration(knots[goal - 1], knots.back())) --goal;
  const double tolerance = 1e-6 * std::max(1.0, std::abs(t));
  if (t >= times[goal] - tolerance) return "at task.goal";
  for (std::size_t i = 0; i < goal; ++i)
    if (knots[i].exact && std::abs(t - times[i]) <= tolerance) return "at " + task_point(knots[i].leg);
  const auto after = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t segment =
      std::min<std::size_t>(after == times.begin() ? 0 : static_cast<std::size_t>(after - times.begin()) - 1, goal - 1);
  const int leg = knots[segment].leg;
  return "on leg " + std::to_string(leg + 1) + " (" + task_point(leg) + " to " + task_point(leg + 1) + ")";
}

std::string optimization_failure(const Scene& scene, const OptimizationResult& opt, double max_segment_time) {
  std::string failure = (opt.solver == "sqp" ? "SQP: " : "Ipopt: ") + opt.status;
  if (!opt.violations.empty()) {
    const auto worst = std::max_element(opt.violations.begin(), opt.violations.end(), [](const auto& a, const auto& b) {
      return a.slack > b.slack;
    });
    const std::string place = place_in_plan(scene, opt.knots, opt.knot_times, worst->time);
    failure = describe_violation(*worst) + (place.empty() ? "" : " " + place) + " (" + failure + ")";
  } else if (!opt.tightest.constraint.empty()) {
    // Stopped within every bound: the constraint with the least room is what held it.
    const BoundViolation& t = opt.tightest;
    const std::string place = place_in_plan(scene, opt.knots, opt.knot_times, t.time);
    failure += " at a trajectory within every bound; its tightest, " + t.constraint + ", reaches " + format(t.value) +
               " at t = " + format(t.time) + " s" + (place.empty() ? "" : " " + place) + ", against its bound " +
               format(t.bound) + " (with the reserve)";
  }
  // Slowing down is the optimizer's only freedom: say when it ran out of it.
  const std::vector<double>& T = opt.trajectory->com().durations();
  if (!T.empty() && *std::min_element(T.begin(), T.end()) >= max_segment_time * (1.0 - 1e-6))
    failure += "; every segment is at its longest allowed duration (" + format(max_segment_time) + " s)";
  return failure;
}

std::string collision_failure(const Scene& scene, const std::vector<CollisionRound>& rounds) {
  const CollisionRound& last = rounds.back();
  if (last.segments.empty()) return "";
  return "the motion comes within " + format(last.min_clearance) + " m (clearance " + format(scene.world.clearance) +
         " m) at t = " + format(last.time) + " s: " + last.closest + ", after " + std::to_string(rounds.size() - 1) +
         " refinement rounds";
}

}  // namespace plan_detail

using namespace plan_detail;

// Below the reserved bounds no trajectory exists: the optimizer plans within them.
std::vector<std::string> hover_failures(const Scene& scene, const LimitReserves& reserves, HoverPoints which) {
  Model model = make_model(scene);
  const LimitSet limits(scene, reserves);
  std::vector<std::string> failures;
  auto check = [&](const TaskPoint& point, const std::string& name, double payload) {
    set_payload_mass(model, payload);
    const LimitSample sample = hover_sample(static_hover_input(model, point.q), point.xyz_W, point.q);
    Eigen::VectorXd values;
    limits.evaluate(sample, true, values);
    for (int i : limits.violated(values, true)) {
      const Limit& l = limits.limits()[static_cast<std::size_t>(i)];
      const double value = values[i], bound = limits.signed_bound(i, value, true);
      const char* relation = l.side == BoundSide::Lower ? ", below " : l.side == BoundSide::Upper ? ", above " : ", beyond ";
      const auto [value_text, bound_text] = format_apart(value, bound);
      std::string text = l.name + ": hovering at " + name + " (payload " + format(payload) + " kg) needs " +
                         value_text + " " + l.unit + relation + bound_text + " " + l.unit;
      if (l.bound != l.limit) {
        // A magnitude bound is stated as one: "the limit +-6 N m less the reserve".
        const double limit = limits.signed_bound(i, value, false);
        text += " (the limit " + (l.side == BoundSide::Magnitude ? "+-" + format(std::abs(limit)) : format(limit)) + " " +
                l.unit + (l.side == BoundSide::Lower ? " raised by the " : " less the ") + reserve_name(l.reserve) +
                " reserve of " + format(100.0 * reserve_fraction(reserves, l.reserve)) + " %, " +
                reserve_option(l.reserve) + ")";
      }
      failures.push_back(text);
    }
  };
  double payload = scene.task.payload;
  check(scene.task.start, "task.start", payload);
  for (std::size_t v = 0; v < scene.task.via.size(); ++v) {
    const TaskPoint& via = scene.task.via[v];
    const std::string name = "task.via[" + std::to_string(v) + "]";
    const bool change = via.payload && *via.payload != payload, stop = via.stops(payload);
    if (change) check(via, name, payload);  // arriving with the old payload
    if (change) payload = *via.payload;
    if (stop || which == HoverPoints::EveryTaskPoint) check(via, name, payload);
  }
  check(scene.task.goal, "task.goal", payload);
  return failures;
}

}  // namespace amflat
