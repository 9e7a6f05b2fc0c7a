// The trajectory audit: the scene's bounds on every sample, the clearances through the
// collision checker (separations only, never a penetration depth), the file's consistency
// (dynamics_consistency.cpp), and the verdicts and findings drawn from them.
#include "amflat/verification/trajectory_audit.hpp"
#include "amflat/collision/separation_sweep.hpp"

#include "amflat/limits/limit_set.hpp"
#include "amflat/parallel/parallel_for.hpp"
#include "amflat/scene/rotor_layout.hpp"  // base_wrench
#include "amflat/model/model.hpp"
#include "amflat/model/rotation.hpp"
#include "audit_detail.hpp"

#include <algorithm>
#include <future>
#include <cmath>
#include <limits>
#include <locale>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace amflat {
namespace {

constexpr double kNotableUsage = 0.9;            // findings name the constraints using this much
constexpr double kFallbackDistanceScale = 0.05;  // m, the usage scale of a zero clearance
constexpr double kTinyScale = 1e-12;             // keeps a degenerate bound from dividing by zero

// Findings' numbers: 3 significant digits for values ("6.24 of 6 N m"), 6 for times.
std::string general(double v, int digits = 3) {
  std::ostringstream s;
  s.imbue(std::locale::classic());  // "12.5", never "12,5"
  s.precision(digits);
  s << v;
  return s.str();
}
std::string percent(double fraction) { return general(std::round(100.0 * fraction), 6) + " %"; }
std::string at_time(double t) { return "t = " + general(t, 6) + " s"; }

// ---- Input checks

std::string sample_name(std::size_t i, double t) {
  return "trajectory sample " + std::to_string(i) + " (" + at_time(t) + ")";
}

void check_size(const Eigen::VectorXd& v, const char* column, int dof, std::size_t i, double t) {
  if (v.size() == dof) return;
  throw std::invalid_argument(sample_name(i, t) + ": " + column + " has " + std::to_string(v.size()) +
                              " entries, but the scene's robot has " + std::to_string(dof) + " joints");
}

void check_samples(const Scene& scene, const std::vector<TrajectorySample>& samples) {
  if (samples.size() < 2)
    throw std::invalid_argument("trajectory audit: " + std::to_string(samples.size()) +
                                " samples given, at least 2 are needed");
  const int dof = scene.robot.dof();
  const std::vector<std::string> columns = trajectory_columns(dof);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const TrajectorySample& s = samples[i];
    check_size(s.q, "q", dof, i, s.t);
    check_size(s.dq, "dq", dof, i, s.t);
    check_size(s.ddq, "ddq", dof, i, s.t);
    check_size(s.tau_joints, "tau_joints", dof, i, s.t);
    const std::vector<double> row = trajectory_row(s);  // in the order of `columns`
    for (std::size_t c = 0; c < row.size(); ++c)
      if (!std::isfinite(row[c]))
        throw std::invalid_argument(sample_name(i, s.t) + ": column " + columns[c] + " is not finite (" +
                                    general(row[c]) + ")");
    // A repeated time is a payload change at an instant (the state before it and after it).
    if (i > 0 && !(s.t > samples[i - 1].t) && !(s.t == samples[i - 1].t && s.payload != samples[i - 1].payload))
      throw std::invalid_argument(sample_name(i, s.t) + ": times must increase (the previous sample is at " +
                                  at_time(samples[i - 1].t) + "; a time repeats only at a payload change)");
    if (i > 0 && s.t == samples[i - 1].t && changed_state(samples[i - 1], s))
      throw std::invalid_argument(sample_name(i, s.t) + ": a payload change at an instant must keep the state " +
                                  "(position, attitude, joints and their rates) of the sample before it");
    if (s.payload < 0.0)
      throw std::invalid_argument(sample_name(i, s.t) + ": payload " + general(s.payload) + " kg is negative");
    if (s.rotors.size() != 0 && s.rotors.size() != static_cast<Eigen::Index>(scene.robot.rotors.size()))
      throw std::invalid_argument(sample_name(i, s.t) + ": " + std::to_string(s.rotors.size()) +
                                  " rotor columns, but the scene's robot has " +
                                  std::to_string(scene.robot.rotors.size()) + " rotors");
    for (Eigen::Index r = 0; r < s.rotors.size(); ++r)
      if (!std::isfinite(s.rotors[r]))
        throw std::invalid_argument(sample_name(i, s.t) + ": column rotor" + std::to_string(r + 1) + " is not finite (" +
                                    general(s.rotors[r]) + ")");
  }
}

void check_options(const AuditOptions& o) {
  auto non_negative = [](double v, const char* name) {
    if (!(v >= 0.0))
      throw std::invalid_argument(std::string("trajectory audit: ") + name + " must be >= 0 (got " + general(v) + ")");
  };
  non_negative(o.residual_tolerance, "residual_tolerance");
  non_negative(o.derivative_tolerance, "derivative_tolerance");
  non_negative(o.limit_tolerance, "limit_tolerance");
  non_negative(o.rotor_tolerance, "rotor_tolerance");
  if (std::isnan(o.clearance)) throw std::invalid_argument("trajectory audit: clearance is NaN");
  if (o.clearance_stride < 1)
    throw std::invalid_argument("trajectory audit: clearance_stride must be >= 1 (got " +
                                std::to_string(o.clearance_stride) + ")");
}

// ---- Constraints

// |x| <= limit, x >= limit or x <= limit.
enum class Bound { Symmetric, Lower, Upper };

// One constraint while the samples go by: the worst sample so far (the smallest margin).
struct Tracked {
  ConstraintMargin result;
  Bound bound = Bound::Symmetric;
  double limit = 0.0;  // the bound (positive for a symmetric one)
  double scale = 1.0;  // see ConstraintMargin::usage
  std::string label;   // in findings: "joint 2 torque"
  bool seen = false;
  bool can_bind = true;  // the world bounds are the planner's box, not a limit of the robot
};

Tracked make_tracked(std::string name, std::string unit, std::string label, Bound bound, double limit, double scale) {
  Tracked c;
  c.result.name = std::move(name);
  c.result.unit = std::move(unit);
  c.label = std::move(label);
  c.bound = bound;
  c.limit = limit;
  c.scale = std::max(scale, kTinyScale);
  return c;
}

void offer(Tracked& c, double value, double t) {
  double margin = 0.0, signed_limit = c.limit;
  switch (c.bound) {
    case Bound::Symmetric:
      margin = c.limit - std::abs(value);
      signed_limit = value < 0.0 ? -c.limit : c.limit;
      break;
    case Bound::Lower:
      margin = value - c.limit;
      break;
    case Bound::Upper:
      margin = c.limit - value;
      break;
  }
  if (c.seen && !(margin < c.result.margin)) return;  // the first of equal worsts stays
  c.seen = true;
  c.result.worst = value;
  c.result.limit = signed_limit;
  c.result.margin = margin;
  c.result.time = t;
  c.result.usage = std::max(0.0, 1.0 - margin / c.scale);
}

// The scene's limits (LimitSet, without reserves), in its order.
std::vector<Tracked> limit_constraints(const LimitSet& set) {
  std::vector<Tracked> c;
  for (const Limit& l : set.limits()) {
    const Bound bound = l.side == BoundSide::Lower ? Bound::Lower : l.side == BoundSide::Upper ? Bound::Upper
                                                                                             : Bound::Symmetric;
    c.push_back(make_tracked(l.name, l.unit, l.label, bound, l.limit, l.scale));
    c.back().can_bind = !is_world_limit(l.id.kind);
  }
  return c;
}

// ---- Clearance

RobotConfiguration configuration_of(const TrajectorySample& s) { return {s.p_WB, rotation_from_rpy(s.rpy), s.q}; }

struct ClearanceAudit {
  std::vector<Tracked> constraints;   // clearance (with obstacles), self_clearance (with self pairs)
  std::string closest, self_closest;  // the pairs at the worst samples, described
  int obstacle_contacts = 0, self_contacts = 0;
};

// Samples 0, stride, 2 stride, ... and the last one.
std::vector<std::size_t> clearance_samples(std::size_t count, int stride) {
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < count; i += static_cast<std::size_t>(stride)) index.push_back(i);
  if (index.back() != count - 1) index.push_back(count - 1);
  return index;
}

ClearanceAudit audit_clearance(const Scene& scene, CollisionChecker& checker, const std::vector<TrajectorySample>& samples,
                               const AuditOptions& options) {
  const double required = options.clearance < 0.0 ? scene.world.clearance : options.clearance;
  const double distance_scale = scene.world.clearance > 0.0 ? scene.world.clearance : kFallbackDistanceScale;
  Tracked obstacles = make_tracked("clearance", "m", "clearance to the obstacles", Bound::Lower, required,
                                   required > 0.0 ? required : distance_scale);
  Tracked self = make_tracked("self_clearance", "m", "self-clearance", Bound::Lower, 0.0, distance_scale);
  const bool has_obstacles = checker.obstacle_count() > 0;
  bool has_self_pairs = false;
  ClearanceAudit out;
  std::size_t worst = 0, self_worst = 0;
  double worst_separation = 0.0, self_worst_separation = 0.0;
  // Measured where a sample can lower a minimum or be a contact (see sweep_separations); the
  // rest are proven farther than both.
  const std::vector<std::size_t> index = clearance_samples(samples.size(), options.clearance_stride);
  std::vector<RobotConfiguration> at(index.size());
  for (std::size_t j = 0; j < index.size(); ++j) at[j] = configuration_of(samples[index[j]]);
  const double reach = robot_reach(scene, checker.model());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> obstacle(index.size(), inf), self_value(index.size(), inf);
  std::vector<char> obstacle_measured(index.size(), 0), self_measured(index.size(), 0);
  double best = inf;
  if (has_obstacles)
    obstacle_measured = sweep_separations(
        index.size(),
        [&](std::size_t j) {
          obstacle[j] = checker.obstacle_separation(at[j]);  // -1: overlapping, no depth measured
          best = std::min(best, obstacle[j]);
          return obstacle[j];
        },
        [&](std::size_t m, std::size_t j) { return displacement_bound(at[m], at[j], reach); },
        [&](std::size_t, double lower) { return lower <= best || lower <= 0.0; });
  // Infinite: no self pairs (the same at every sample).
  if (!index.empty() && !std::isinf(checker.self_separation(at[0]))) {
    double self_best = inf;
    self_measured = sweep_separations(
        index.size(),
        [&](std::size_t j) {
          self_value[j] = checker.self_separation(at[j]);
          self_best = std::min(self_best, self_value[j]);
          return self_value[j];
        },
        [&](std::size_t m, std::size_t j) { return self_displacement_bound(at[m], at[j], reach); },
        [&](std::size_t, double lower) { return lower <= self_best || lower <= 0.0; });
  }
  for (std::size_t j = 0; j < index.size(); ++j) {
    const std::size_t i = index[j];
    const TrajectorySample& s = samples[i];
    if (obstacle_measured[j]) {
      const double d = obstacle[j];
      if (d < 0.0) ++out.obstacle_contacts;
      if (!obstacles.seen || d < worst_separation) worst = i, worst_separation = d;
      offer(obstacles, std::max(d, 0.0), s.t);
    }
    if (!self_measured[j]) continue;
    const double d = self_value[j];
    has_self_pairs = true;
    if (d < 0.0) ++out.self_contacts;
    if (!self.seen || d < self_worst_separation) self_worst = i, self_worst_separation = d;
    offer(self, std::max(d, 0.0), s.t);
  }
  // Overlaps read as separation 0, like touching: the first overlap is the worst sample.
  if (out.obstacle_contacts > 0) obstacles.result.time = samples[worst].t;
  if (out.self_contacts > 0) self.result.time = samples[self_worst].t;
  if (has_obstacles) {
    // Penetration depth (EPA) can abort inside Debian's libfcl: at an overlap, the first
    // overlapping pair instead of the closest.
    const RobotConfiguration x = configuration_of(samples[worst]);
    ClosestPair pair = worst_separation > 0.0 ? checker.closest_obstacle(x) : checker.first_contact(x);
    if (!pair.found) pair = checker.closest_obstacle(x);  // touching, no overlap: no EPA runs
    out.closest = describe(pair, scene);
    out.constraints.push_back(obstacles);
  }
  if (has_self_pairs) {
    if (self_worst_separation > 0.0)
      out.self_closest = describe(checker.closest_self(configuration_of(samples[self_worst])), scene);
    out.constraints.push_back(self);
  }
  return out;
}

// ---- The file's rotor columns

RotorColumnCheck check_rotor_columns(const Scene& scene, const LimitSet& set, const std::vector<TrajectorySample>& samples,
                                     double tolerance) {
  RotorColumnCheck c;
  if (!set.rotors() || samples.front().rotors.size() == 0) return c;
  c.present = true;
  const Eigen::Matrix<double, 4, Eigen::Dynamic>& A = set.rotors()->A();
  for (const TrajectorySample& s : samples) {
    const Eigen::Vector4d w = base_wrench(s.thrust, s.tau_B);
    const double mismatch = (A * s.rotors - w).norm() / std::max(1.0, w.norm());
    if (mismatch > c.max_relative_mismatch) c.max_relative_mismatch = mismatch, c.mismatch_time = s.t;
    bool outside = false;
    for (std::size_t r = 0; r < scene.robot.rotors.size(); ++r) {
      const RotorDescription& d = scene.robot.rotors[r];
      const double f = s.rotors[static_cast<Eigen::Index>(r)];
      const double slack = tolerance * std::max(1.0, std::max(std::abs(d.thrust_min), std::abs(d.thrust_max)));
      if (f >= d.thrust_min - slack && f <= d.thrust_max + slack) continue;
      if (!outside && c.outside_samples == 0)
        c.first_outside = "rotor " + std::to_string(r + 1) + "'s column reads " + general(f) + " N, outside its range [" +
                          general(d.thrust_min) + ", " + general(d.thrust_max) + "] N, at " + at_time(s.t);
      outside = true;
    }
    c.outside_samples += outside;
  }
  return c;
}

// ---- Findings

bool passes(const Tracked& c, double tolerance) { return c.result.margin >= -tolerance * c.scale; }

std::string magnitude(const Tracked& c) {
  return general(std::abs(c.result.worst)) + " of " + general(std::abs(c.result.limit)) + " " + c.result.unit;
}

// A violated (or, with `violated` false, nearly binding) bound, in words, after its name.
std::string describe_limit_words(const Tracked& c, bool violated);
std::string describe_limit(const Tracked& c, bool violated) {
  return c.result.name + ": " + describe_limit_words(c, violated);
}
std::string describe_limit_words(const Tracked& c, bool violated) {
  const ConstraintMargin& m = c.result;
  const std::string value = general(m.worst) + " " + m.unit, limit = general(m.limit) + " " + m.unit;
  const std::string when = " at " + at_time(m.time);
  switch (c.bound) {
    case Bound::Symmetric:
      return c.label + (violated ? " reaches " : " uses ") + percent(m.usage) + " of its limit (" + magnitude(c) + ")" +
             when;
    case Bound::Lower:
      return violated ? c.label + " falls to " + value + ", below its minimum of " + limit + "," + when
                      : c.label + " comes down to " + value + ", " + general(m.margin) + " " + m.unit +
                            " above its minimum of " + limit + "," + when;
    case Bound::Upper:
      return violated ? c.label + " reaches " + value + ", above its maximum of " + limit + "," + when
                      : c.label + " reaches " + value + ", " + general(m.margin) + " " + m.unit +
                            " below its maximum of " + limit + "," + when;
  }
  return c.label;
}

void add_clearance_findings(const ClearanceAudit& clearance, double tolerance, std::vector<std::string>& findings) {
  for (const Tracked& c : clearance.constraints) {
    const bool self = c.result.name == "self_clearance";
    const int contacts = self ? clearance.self_contacts : clearance.obstacle_contacts;
    const std::string pair = self ? clearance.self_closest : clearance.closest;
    const std::string where = pair.empty() ? "" : " (" + pair + ")";
    if (contacts > 0) {
      findings.push_back((self ? "the robot collides with itself" : "the robot collides with an obstacle") +
                         std::string(" at ") + at_time(c.result.time) + where + ", on " + std::to_string(contacts) +
                         " checked samples (penetration depth not measured)");
    } else if (!passes(c, tolerance)) {
      findings.push_back(describe_limit(c, true) + where);
    } else if (c.result.usage >= kNotableUsage) {
      findings.push_back(describe_limit(c, false) + where);
    }
  }
}

// The interval that starts at sample time t, in words ("between t = 1.35 s and 1.36 s").
std::string interval_from(double t, const std::vector<TrajectorySample>& samples) {
  const auto next = std::upper_bound(samples.begin(), samples.end(), t,
                                     [](double time, const TrajectorySample& s) { return time < s.t; });
  return next == samples.end() ? "at " + at_time(t) : "between " + at_time(t) + " and " + general(next->t, 6) + " s";
}

void add_consistency_findings(const DynamicsConsistency& d, const AuditOptions& o,
                              const std::vector<TrajectorySample>& samples, std::vector<std::string>& findings) {
  if (d.max_relative_residual > o.residual_tolerance)
    findings.push_back("the inputs do not produce the accelerations on the rigid-body model: relative residual " +
                       general(d.max_relative_residual) + " at " + at_time(d.time) + " (tolerance " +
                       general(o.residual_tolerance) + ")");
  if (d.max_velocity_mismatch > o.derivative_tolerance)
    findings.push_back("the velocities are not the derivatives of the positions: " + d.velocity_mismatch_column +
                       " differs from the finite difference by " + general(d.max_velocity_mismatch) + " (relative) " +
                       interval_from(d.velocity_mismatch_time, samples) + " (tolerance " +
                       general(o.derivative_tolerance) + ")");
  if (d.max_acceleration_mismatch > o.derivative_tolerance)
    findings.push_back(
        "the accelerations are not the derivatives of the velocities: " + d.acceleration_mismatch_column +
        " differs from the finite difference by " + general(d.max_acceleration_mismatch) + " (relative) at " +
        at_time(d.acceleration_mismatch_time) + " (tolerance " + general(o.derivative_tolerance) + ")");
}

}  // namespace

std::vector<std::string> audited_constraint_names(const Scene& scene) {
  std::vector<std::string> names;
  const LimitSet set(scene, LimitReserves{0.0, 0.0, 0.0});
  for (const Limit& l : set.limits()) names.push_back(l.name);
  names.insert(names.end(), {"clearance", "self_clearance"});
  return names;
}

TrajectoryAudit audit_trajectory(const Scene& scene, const std::vector<TrajectorySample>& samples,
                                 const AuditOptions& options) {
  check_options(options);
  check_samples(scene, samples);
  CollisionChecker checker(scene);
  return audit_trajectory(scene, checker, samples, options);
}

TrajectoryAudit audit_trajectory(const Scene& scene, CollisionChecker& checker, const std::vector<TrajectorySample>& samples,
                                 const AuditOptions& options) {
  check_options(options);
  check_samples(scene, samples);

  // The clearance (the collision world) beside the limits and the dynamics (pure functions
  // of the samples): two threads where there are cores.
  ClearanceAudit clearance;
  std::future<ClearanceAudit> clearance_job;
  if (thread_count(options.threads, 2, 1) > 1)
    clearance_job = std::async(std::launch::async, [&] { return audit_clearance(scene, checker, samples, options); });
  else
    clearance = audit_clearance(scene, checker, samples, options);
  const LimitSet set(scene, LimitReserves{0.0, 0.0, 0.0});
  std::vector<Tracked> limits = limit_constraints(set);
  Eigen::VectorXd values;
  TrajectoryAudit audit;
  audit.min_thrust = std::numeric_limits<double>::infinity();
  for (const TrajectorySample& s : samples) {
    set.evaluate(limit_sample(s), false, values);
    for (std::size_t i = 0; i < limits.size(); ++i) offer(limits[i], values[static_cast<Eigen::Index>(i)], s.t);
    // Files keep roll unwrapped: the singularity margins take it modulo 2 pi.
    audit.min_thrust = std::min(audit.min_thrust, s.thrust);
    audit.max_abs_roll = std::max(audit.max_abs_roll, std::abs(std::remainder(s.rpy[0], 2.0 * M_PI)));
    audit.max_abs_pitch = std::max(audit.max_abs_pitch, std::abs(std::remainder(s.rpy[1], 2.0 * M_PI)));
  }
  Model model = make_model(scene);

  audit.dynamics = verification_detail::check_dynamics_consistency(model, samples);
  audit.rotor_columns = check_rotor_columns(scene, set, samples, options.limit_tolerance);
  if (clearance_job.valid()) clearance = clearance_job.get();
  audit.closest = clearance.closest;
  audit.obstacle_contact_samples = clearance.obstacle_contacts;
  audit.self_contact_samples = clearance.self_contacts;

  const int contacts = clearance.obstacle_contacts + clearance.self_contacts;
  bool limits_pass = true, clearance_pass = true;
  for (const Tracked& c : limits) {
    limits_pass = limits_pass && passes(c, options.limit_tolerance);
    if (!passes(c, options.limit_tolerance))
      audit.findings.push_back(describe_limit(c, true));
    else if (c.can_bind && c.result.usage >= kNotableUsage)  // nearing a world bound is no finding
      audit.findings.push_back(describe_limit(c, false));
  }
  for (const Tracked& c : clearance.constraints) clearance_pass = clearance_pass && passes(c, options.limit_tolerance);
  add_clearance_findings(clearance, options.limit_tolerance, audit.findings);
  add_consistency_findings(audit.dynamics, options, samples, audit.findings);
  const RotorColumnCheck& rotors = audit.rotor_columns;
  if (rotors.max_relative_mismatch > options.rotor_tolerance)
    audit.findings.push_back("the rotor columns do not produce the thrust and torques: |A f - (thrust, tau_B)| is " +
                             general(rotors.max_relative_mismatch) + " (relative) at " + at_time(rotors.mismatch_time) +
                             " (tolerance " + general(options.rotor_tolerance) + ")");
  if (rotors.outside_samples > 0)
    audit.findings.push_back(rotors.first_outside + " (" + std::to_string(rotors.outside_samples) + " samples)");

  audit.collision_free = clearance_pass && contacts == 0;
  audit.within_limits = limits_pass && audit.collision_free && rotors.outside_samples == 0;
  audit.consistent = rotors.max_relative_mismatch <= options.rotor_tolerance &&
                     audit.dynamics.max_relative_residual <= options.residual_tolerance &&
                     audit.dynamics.max_velocity_mismatch <= options.derivative_tolerance &&
                     audit.dynamics.max_acceleration_mismatch <= options.derivative_tolerance;

  double binding_usage = -1.0;
  const ClearanceAudit& audited = clearance;
  for (const std::vector<Tracked>* group : {&std::as_const(limits), &audited.constraints})
    for (const Tracked& c : *group) {
      audit.constraints.push_back(c.result);
      if (c.can_bind && c.result.usage > binding_usage) binding_usage = c.result.usage, audit.binding_constraint = c.result.name;
    }
  return audit;
}

}  // namespace amflat
