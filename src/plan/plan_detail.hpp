// Internal to the plan stage: the pieces plan.cpp lists, in knots.cpp, motion.cpp and
// verdicts.cpp.
#pragma once

#include "amflat/collision/collision_checker.hpp"
#include "amflat/plan/plan.hpp"

#include <string>
#include <utility>
#include <vector>

namespace amflat::plan_detail {

// Numbers in verdicts: `digits` significant digits.
std::string format(double value, int digits = 4);
// Two numbers compared in a message, with enough digits (from 4) that unequal ones read
// unequal: "needs 1.4222 N m, beyond 1.4219", never "1.422, beyond 1.422".
std::pair<std::string, std::string> format_apart(double a, double b);
// The task point ending leg `leg` (via point or goal).
const TaskPoint& leg_end(const Scene& scene, int leg);
// The same hover configuration (base, yaw, joints) to 1e-9.
bool same_configuration(const TrajectoryKnot& a, const TrajectoryKnot& b);

// The dynamic motion against the obstacles and itself at dt.
CollisionRound check_motion(const Scene& scene, CollisionChecker& checker, const PolynomialFlatTrajectory& trajectory,
                            double dt);
// A knot on the planner's motion in each given segment where the dynamic motion came closest;
// the fine check's collocation points follow their segments (see knots.cpp).
void refine(std::vector<TrajectoryKnot>& knots, std::vector<double>& durations, const std::vector<int>& segments,
            const std::vector<double>& closest_u, std::vector<std::pair<int, double>>& points);

// Where time t lies in the plan, for messages: "at task.goal" at a task point (the goal's
// hover after a payload change there included), else "on leg 2 (task.via[0] to task.goal)";
// "" without knots.
std::string place_in_plan(const Scene& scene, const std::vector<TrajectoryKnot>& knots, const std::vector<double>& times,
                          double t);

// The optimization stage's verdict when it did not converge: the worst violation and where
// it is, else the tightest constraint of a stop within every bound, never Ipopt's status alone.
std::string optimization_failure(const Scene& scene, const OptimizationResult& opt, double max_segment_time);
// The collision stage's verdict after the refinement rounds ("" when the motion is clear).
std::string collision_failure(const Scene& scene, const std::vector<CollisionRound>& rounds);

}  // namespace amflat::plan_detail
