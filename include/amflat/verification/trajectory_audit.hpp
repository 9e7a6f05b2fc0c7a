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
  std::string name;   // "thrust_min", "thrust_max", "tilt_roll", "tilt_pitch", "tau_x", "tau_y", "tau_z",
                      // "tau1".., "q1_min", "q1_max", .., "dq1", .., "clearance", "self_clearance"
  std::string unit;   // "N", "rad", "N m", "rad/s", "m"
  double worst = 0.0;  // the value at the worst sample (signed: e.g. tau_y = -3.9)
  double limit = 0.0;  // the bound it is measured against (signed like worst)
  double margin = 0.0; // distance inside the bound; < 0 violates it
  double time = 0.0;   // s, where the worst sample is
  // Fraction of the limit used, |worst| / |limit| for symmetric bounds (the report's "97 %").
  double usage = 0.0;
};

struct DynamicsConsistency {
  // max over samples of |H nu_dot + C - B u| / (m_t g + |B u|), the rigid-body inverse
  // dynamics of the file's state and accelerations against its inputs (dimensionless).
  double max_relative_residual = 0.0;
  double time = 0.0;
  // max over interior samples of the difference between a central finite difference of the
  // positions (p_WB, q) and the file's velocities, relative to max(1, |velocity|) (these
  // test that the file's columns describe one motion; a file at coarse dt has O(dt^2) here).
  double max_velocity_mismatch = 0.0;
  double max_acceleration_mismatch = 0.0;  // the same for velocities against accelerations
};

struct AuditOptions {
  double clearance = -1.0;        // m required from obstacles; < 0: the scene's world.clearance
  double residual_tolerance = 1e-6;     // relative dynamics residual that counts as consistent
  double derivative_tolerance = 1e-2;   // relative finite-difference mismatch that counts as consistent
  int clearance_stride = 1;       // check the clearance every n-th sample (>= 1)
  double limit_tolerance = 1e-9;  // a margin >= -limit_tolerance (relative to the limit) passes
};

struct TrajectoryAudit {
  std::vector<ConstraintMargin> constraints;  // in the order listed in ConstraintMargin::name
  // The closest obstacle pair at the clearance's worst sample, described ("link 2 and
  // obstacle 3 (box at (2, 0, 1))"); empty without obstacles.
  std::string closest;
  double min_thrust = 0.0;                    // N: the distance from free fall
  double max_abs_roll = 0.0, max_abs_pitch = 0.0;  // rad: pi/2 minus these are the singularity margins
  DynamicsConsistency dynamics;
  bool within_limits = false;   // every margin >= 0 (within limit_tolerance)
  bool collision_free = false;  // clearance and self-clearance margins >= 0
  bool consistent = false;      // residual and derivative mismatches within tolerance
  std::vector<std::string> findings;  // human-readable: each violation, and notable usages (>= 90 %)
  // The constraint with the smallest margin relative to its limit, by name.
  std::string binding_constraint;
};

// Samples must be at increasing times, with the scene's joint count, payload column in kg
// (the model's payload is set per sample). Throws std::invalid_argument naming the problem
// (fewer than 2 samples, times not increasing, joint count, non-finite values).
TrajectoryAudit audit_trajectory(const Scene& scene, const std::vector<TrajectorySample>& samples,
                                 const AuditOptions& options = {});

}  // namespace amflat
