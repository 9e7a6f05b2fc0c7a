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

// The task point ending leg `leg` (via point or goal).
const TaskPoint& leg_end(const Scene& scene, int leg) {
  return leg < static_cast<int>(scene.task.via.size()) ? scene.task.via[leg] : scene.task.goal;
}

bool same_configuration(const TrajectoryKnot& a, const TrajectoryKnot& b) {
  return (a.p_WB - b.p_WB).norm() < 1e-9 && std::abs(a.yaw - b.yaw) < 1e-9 && (a.q - b.q).norm() < 1e-9;
}

}  // namespace plan_detail

using namespace plan_detail;

namespace {

// The straight hover motion between two knots keeps `clearance`, checked so that no robot
// point moves more than `step` between checks. The checks go coarse to fine (the ends, then
// the odd multiples of each power of two, largest first): the same points, but a motion
// through an obstacle fails after a few, as most of knot thinning's candidates do.
bool motion_clear(CollisionChecker& checker, const TrajectoryKnot& a, const TrajectoryKnot& b, double clearance,
                  double reach, double step) {
  const int n = std::max(1, static_cast<int>(std::ceil(knot_motion(a, b, reach) / step)));
  auto clear_at = [&](int i) {
    const double s = static_cast<double>(i) / n;
    return checker.clear_by(hover_configuration((1 - s) * a.p_WB + s * b.p_WB, (1 - s) * a.yaw + s * b.yaw,
                                                (1 - s) * a.q + s * b.q),
                            clearance);
  };
  if (!clear_at(0) || !clear_at(n)) return false;
  int stride = 1;
  while (stride < n) stride *= 2;
  for (; stride >= 1; stride /= 2)
    for (int i = stride; i < n; i += 2 * stride)
      if (!clear_at(i)) return false;
  return true;
}

}  // namespace

namespace plan_detail {

// A knot on the planner's motion (collision-free at hover) in each given segment, where the
// dynamic motion came closest (at that fraction of the segment's time and of its straight
// hover motion, kept within its middle 60 %); the neighbours made exact, durations split.
// The fine check's collocation points follow their segments.
void refine(std::vector<TrajectoryKnot>& knots, std::vector<double>& durations, const std::vector<int>& segments,
            const std::vector<double>& closest_u, std::vector<std::pair<int, double>>& points) {
  for (std::size_t i = segments.size(); i-- > 0;) {
    const int s = segments[i];
    const double split = std::clamp(closest_u[i], 0.2, 0.8);
    for (auto& [segment, u] : points) {
      if (segment > s) segment += 1;
      else if (segment == s && u >= split) segment += 1, u = (u - split) / (1.0 - split);
      else if (segment == s) u = u / split;
    }
    const TrajectoryKnot &a = knots[s], &b = knots[s + 1];
    TrajectoryKnot knot;
    knot.p_WB = (1.0 - split) * a.p_WB + split * b.p_WB;
    knot.yaw = (1.0 - split) * a.yaw + split * b.yaw;
    knot.q = (1.0 - split) * a.q + split * b.q;
    knot.payload = a.payload;
    knot.leg = a.leg;
    knot.exact = true;
    knots[s].exact = knots[s + 1].exact = true;
    knots.insert(knots.begin() + s + 1, knot);
    const double T = durations[s];
    durations[s] = split * T;
    durations.insert(durations.begin() + s + 1, (1.0 - split) * T);
  }
}

}  // namespace plan_detail

std::vector<TrajectoryKnot> straighten_yaw(const Scene& scene, const std::vector<TrajectoryKnot>& knots, double clearance) {
  CollisionChecker checker(scene);
  return straighten_yaw(scene, checker, knots, clearance);
}

std::vector<TrajectoryKnot> straighten_yaw(const Scene& scene, CollisionChecker& checker,
                                           const std::vector<TrajectoryKnot>& knots, double clearance) {
  const double reach = robot_reach(scene, make_model(scene));
  // Where along the leg's path the turn happens: spread over all of it first; then in its
  // first or second half (or quarter), for legs where the turn has to be done before or
  // after a narrow part (a box-shaped base lining up with a gap).
  const std::array<std::pair<double, double>, 5> turn_spans = {{{0.0, 1.0}, {0.0, 0.5}, {0.5, 1.0}, {0.0, 0.25}, {0.75, 1.0}}};
  std::vector<TrajectoryKnot> out = knots;
  double shift = 0.0;  // 2 pi multiples taken off the task points so far
  std::size_t a = 0;
  while (a + 1 < out.size()) {
    std::size_t b = a + 1;
    while (b + 1 < out.size() && !out[b].exact) ++b;
    for (std::size_t i = a + 1; i <= b; ++i) out[i].yaw -= shift;
    // The short way from the leg's start to its end, along the base's path.
    const double end_yaw = out[a].yaw + std::remainder(out[b].yaw - out[a].yaw, 2.0 * M_PI);
    std::vector<double> along = {0.0};
    for (std::size_t i = a + 1; i <= b; ++i) along.push_back(along.back() + (out[i].p_WB - out[i - 1].p_WB).norm());
    for (const auto& [s0, s1] : turn_spans) {
      std::vector<TrajectoryKnot> leg(out.begin() + a, out.begin() + b + 1);
      for (std::size_t i = 1; i < leg.size(); ++i) {
        const double s = along.back() > 0.0 ? along[i] / along.back() : static_cast<double>(i) / (leg.size() - 1);
        leg[i].yaw = out[a].yaw + std::clamp((s - s0) / (s1 - s0), 0.0, 1.0) * (end_yaw - out[a].yaw);
      }
      bool clear = true;
      for (std::size_t i = 0; clear && i + 1 < leg.size(); ++i)
        clear = motion_clear(checker, leg[i], leg[i + 1], clearance, reach, 0.01);
      if (clear) {
        shift += out[b].yaw - end_yaw;
        std::copy(leg.begin(), leg.end(), out.begin() + a);
        break;
      }
    }
    a = b;
  }
  return out;
}

std::vector<TrajectoryKnot> sparse_knots(const Scene& scene, const std::vector<TrajectoryKnot>& knots, double clearance) {
  CollisionChecker checker(scene);
  return sparse_knots(scene, checker, knots, clearance);
}

std::vector<TrajectoryKnot> sparse_knots(const Scene& scene, CollisionChecker& checker,
                                         const std::vector<TrajectoryKnot>& knots, double clearance) {
  const double reach = robot_reach(scene, make_model(scene));
  std::vector<TrajectoryKnot> kept = {knots.front()};
  std::size_t i = 0;
  while (i + 1 < knots.size()) {
    // The next task point bounds the look-ahead: task points stay.
    std::size_t last = i + 1;
    while (last + 1 < knots.size() && !knots[last].exact) ++last;
    std::size_t j = last;
    while (j > i + 1 && !motion_clear(checker, knots[i], knots[j], clearance, reach, 0.01)) --j;
    kept.push_back(knots[j]);
    i = j;
  }
  return kept;
}

std::vector<TrajectoryKnot> knots_from_waypoints(const Scene& scene, const WaypointPlan& plan) {
  std::vector<TrajectoryKnot> knots;
  double payload = scene.task.payload;
  for (std::size_t i = 0; i < plan.waypoints.size(); ++i) {
    const Waypoint& w = plan.waypoints[i];
    TrajectoryKnot knot;
    knot.p_WB = w.p_WB;
    knot.yaw = w.yaw;
    knot.q = w.q;
    const bool last_of_leg = i + 1 == plan.waypoints.size() || plan.waypoints[i + 1].leg != w.leg;
    // A knot starts the segment after it: a leg's end starts the next leg.
    knot.leg = last_of_leg && i + 1 < plan.waypoints.size() ? w.leg + 1 : w.leg;
    knot.exact = i == 0 || last_of_leg;
    knot.rest = i == 0 || i + 1 == plan.waypoints.size();
    if (last_of_leg) {
      const TaskPoint& end = leg_end(scene, w.leg);
      knot.rest = knot.rest || end.stops(payload);
      payload = end.payload.value_or(payload);
    }
    knot.payload = payload;
    if (!knots.empty() && same_configuration(knots.back(), knot) && knots.back().payload == knot.payload) {
      // A repeated configuration (a via point at the previous point): one knot with both roles.
      // With a payload change the two stay: a hover segment between them holds each payload.
      TrajectoryKnot& previous = knots.back();
      previous.rest = previous.rest || knot.rest;
      previous.exact = true;
      continue;
    }
    if (!knots.empty() && same_configuration(knots.back(), knot)) knots.back().rest = knot.rest = true;
    knots.push_back(knot);
  }
  // A hover after a payload change at the goal (the last segment carries the final payload),
  // and for a goal at the start.
  if (knots.size() == 1 || knots.back().payload != knots[knots.size() - 2].payload) {
    knots.push_back(knots.back());
    knots[knots.size() - 2].rest = true;
  }
  return knots;
}

}  // namespace amflat
