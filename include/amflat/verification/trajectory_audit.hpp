// Audit of a trajectory file against a scene: every actuator and joint limit, the tilt bound,
// the clearance to the obstacles and self-collision, the singularity margins, and the
// consistency of the file itself (its velocities and accelerations are the derivatives of its
// positions, and its inputs produce its accelerations on the rigid-body dynamics). It is how
// `amflat verify` judges any trajectory file, and how `amflat plan` certifies its own
// (sampled at 1 ms from the polynomials): one implementation of the checks for both.
#pragma once

#include "amflat/collision/collision_checker.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/scene/scene.hpp"

#include <string>
#include <vector>

namespace amflat {

// One constraint over the whole trajectory: its worst value, the bound it approaches and the
// margin (>= 0 inside the limit, in the constraint's unit), and when.
struct ConstraintMargin {
  std::string name;     // the LimitSet's names ("thrust_min", "rotor3_max", "tilt", "tau_x", "tau1",
                        // "q1_min", "dq1", "x_min", ..), then "clearance", "self_clearance"
  std::string unit;     // "N", "rad", "N m", "rad/s", "m"
  double worst = 0.0;   // the value at the worst sample (signed: e.g. tau_y = -3.9)
  double limit = 0.0;   // the bound it is measured against (signed like worst)
  double margin = 0.0;  // distance inside the bound; < 0 violates it
  double time = 0.0;    // s, where the worst sample is
  // Fraction of the limit used (the report's "97 %"): 1 - margin / scale, >= 0, where the
  // scale is the distance from the bound to where the constraint is unloaded: |limit| for
  // symmetric bounds (so usage = |worst| / |limit|), half the range for the thrust and joint
  // position bounds (0 in the middle of the range), and for the distances the required
  // clearance (the scene's world.clearance for self_clearance; 0.05 m when that is 0), so
  // 0 at twice the required clearance. The binding constraint is the one with the largest.
  double usage = 0.0;
};

struct DynamicsConsistency {
  // max over samples of |H nu_dot + C - B u| / (m_t g + |B u|), the rigid-body inverse
  // dynamics of the file's state and accelerations against its inputs (dimensionless).
  double max_relative_residual = 0.0;
  double time = 0.0;
  // max over the intervals between samples of the difference between the central finite
  // difference of the positions (p_WB, rpy, q) at the interval's midpoint and the mean of the
  // file's velocities at its ends, relative to max(1, |mean velocity|) (these test that the
  // file's columns describe one motion; a file at coarse dt has O(dt^2) here, also across
  // steps of the accelerations at a sample, and dt |step| / 8 at most for a step between
  // samples). The attitude is checked through the Euler-rate map, Xi(rpy) d(rpy)/dt against
  // w_B, with 2 pi jumps of the angles removed. Where the worst mismatch is: its velocity
  // column ("dq1", "wx") and the time of the interval's first sample.
  double max_velocity_mismatch = 0.0;
  std::string velocity_mismatch_column;
  double velocity_mismatch_time = 0.0;
  // Velocities against accelerations ("ax", "dwz", "ddq2"), on the intervals the same way,
  // and at every sample the smallest mismatch of its two intervals and of Simpson's rule
  // across both: the accelerations may step (inputs held between rows, a payload change) or
  // kink (dw_B at the end of a move, c^(4) being only continuous), which spoils the one
  // interval across the break, or curve fast (dw_B next to a knot), which spoils the
  // trapezoids by dt^2 |a''| / 12, while a wrong acceleration spoils all three. Time: that
  // sample's. Breaks one interval apart, or in the first or last interval, show as mismatch.
  double max_acceleration_mismatch = 0.0;
  std::string acceleration_mismatch_column;
  double acceleration_mismatch_time = 0.0;
};

// The file's own rotor columns (rotor1 .. rotorN), when it has them: each within its range,
// and together producing the file's (thrust, tau_B), A f = w to 1e-9 relative.
struct RotorColumnCheck {
  bool present = false;
  double max_relative_mismatch = 0.0;  // max |A f - w| / max(1, |w|)
  double mismatch_time = 0.0;
  int outside_samples = 0;  // samples with a rotor column outside its range
  std::string first_outside;  // in words, the first such sample
};

struct AuditOptions {
  double clearance = -1.0;             // m required from obstacles; < 0: the scene's world.clearance
  double residual_tolerance = 1e-6;    // relative dynamics residual that counts as consistent
  double derivative_tolerance = 1e-2;  // relative finite-difference mismatch that counts as consistent
  int clearance_stride = 1;            // check the clearance every n-th sample (>= 1)
  double limit_tolerance = 1e-9;       // a margin >= -limit_tolerance (relative to the limit) passes
  double rotor_tolerance = 1e-9;       // relative |A f - (thrust, tau_B)| of the rotor columns that counts as consistent
  int threads = 0;                     // 1: one thread; else the clearance beside the limits where there are cores
};

struct TrajectoryAudit {
  std::vector<ConstraintMargin> constraints;  // in the order listed in ConstraintMargin::name
  // The closest obstacle pair at the clearance's worst sample, described ("link 2 and
  // obstacle 3 (box at (2, 0, 1))"); at a contact, the first overlapping pair found; empty
  // without obstacles.
  std::string closest;
  // Checked samples where a part overlaps an obstacle, or two parts overlap. Penetration
  // depths are never computed (libccd's EPA can abort inside Debian's libfcl), so an overlap
  // is reported as a separation of 0 (worst = 0) and counted here; any makes the trajectory
  // neither within limits nor collision-free, even where the margin alone reads 0.
  int obstacle_contact_samples = 0;
  int self_contact_samples = 0;
  double min_thrust = 0.0;                         // N: the distance from free fall
  double max_abs_roll = 0.0, max_abs_pitch = 0.0;  // rad: pi/2 minus these are the singularity margins
  DynamicsConsistency dynamics;
  RotorColumnCheck rotor_columns;
  bool within_limits = false;         // every margin >= 0 (within limit_tolerance)
  bool collision_free = false;        // clearance and self-clearance margins >= 0, and no contact
  bool consistent = false;            // residual and derivative mismatches within tolerance
  std::vector<std::string> findings;  // human-readable: each violation, and notable usages (>= 90 %)
  // The constraint with the smallest margin relative to its limit, by name: the largest usage
  // (margin over the scale of ConstraintMargin::usage).
  std::string binding_constraint;
};

// Samples must be at increasing times, with the scene's joint count, payload column in kg
// (the model's payload is set per sample). Throws std::invalid_argument naming the problem
// (fewer than 2 samples, times not increasing, joint count, non-finite values, a negative
// payload, options out of range).
//
// The constraints omit clearance when the scene has no obstacles and self_clearance when
// the robot has no self pairs to check. Roll and pitch are taken modulo 2 pi (files keep roll
// and yaw unwrapped) for the tilt bound.
TrajectoryAudit audit_trajectory(const Scene& scene, const std::vector<TrajectorySample>& samples,
                                 const AuditOptions& options = {});
// The same with a collision world built for the scene already (a plan's, built once).
TrajectoryAudit audit_trajectory(const Scene& scene, CollisionChecker& checker, const std::vector<TrajectorySample>& samples,
                                 const AuditOptions& options = {});

// The names audit_trajectory can report for the scene's robot, in its order: the limits
// (thrust_min .. dqk), then clearance and self_clearance.
std::vector<std::string> audited_constraint_names(const Scene& scene);

}  // namespace amflat
