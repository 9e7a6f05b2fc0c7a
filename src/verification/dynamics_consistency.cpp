// The audit's consistency checks: do the file's inputs produce its accelerations on the
// rigid-body model, and are its velocities and accelerations the derivatives of its
// positions and velocities?
#include "audit_detail.hpp"

#include "amflat/io/trajectory_state.hpp"

#include "amflat/model/control_input.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/model/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace amflat::verification_detail {
namespace {

// A wrapped roll or yaw difference: 2 pi jumps in a file are not motion.
double angle_difference(double to, double from) { return std::remainder(to - from, 2.0 * M_PI); }

double relative_mismatch(double finite_difference, double file_value) {
  return std::abs(finite_difference - file_value) / std::max(1.0, std::abs(file_value));
}

// The largest relative mismatch seen so far, with its column and time.
struct MismatchTracker {
  double max = 0.0;
  std::string column;
  double time = 0.0;

  void offer(double relative, const std::string& name, double t) {
    if (relative > max) max = relative, column = name, time = t;
  }
};

const char* const kAxes[3] = {"x", "y", "z"};

// Velocities on the interval from sample k to k + 1: the central difference of the positions
// at its midpoint against the mean of the velocities at its ends (both are the midpoint's
// velocity to O(h^2)). Unlike the central difference at a sample, it needs no smooth
// acceleration across the samples: a step of the accelerations at a sample (held inputs, a
// payload change) leaves it O(h^2) on each side, and a changed position shows on both of
// its intervals.
// Column names in the order of each check's values (made once: thousands of samples).
std::vector<std::string> columns(const char* position_block, const char* rate_block, const char* joint, int dof) {
  std::vector<std::string> names;
  for (const char* block : {position_block, rate_block})
    for (const char* axis : kAxes) names.push_back(std::string(block) + axis);
  for (int j = 0; j < dof; ++j) names.push_back(joint + std::to_string(j + 1));
  return names;
}

void check_velocities(const TrajectorySample& a, const TrajectorySample& b, const std::vector<std::string>& names,
                      MismatchTracker& out) {
  const double h = b.t - a.t;
  if (h == 0.0) return;  // a payload change at an instant: the reader checked that the state is kept
  for (int i = 0; i < 3; ++i)
    out.offer(relative_mismatch((b.p_WB[i] - a.p_WB[i]) / h, 0.5 * (a.v_W[i] + b.v_W[i])), names[static_cast<std::size_t>(i)],
              a.t);
  // The attitude through the project's Euler-rate map, w_B = Xi(rpy) d(rpy)/dt, at the midpoint.
  Eigen::Vector3d rpy_step;
  for (int i = 0; i < 3; ++i) rpy_step[i] = angle_difference(b.rpy[i], a.rpy[i]);
  const Eigen::Vector3d w_B = euler_rate_to_body_rate(a.rpy + 0.5 * rpy_step) * rpy_step / h;
  for (int i = 0; i < 3; ++i)
    out.offer(relative_mismatch(w_B[i], 0.5 * (a.w_B[i] + b.w_B[i])), names[static_cast<std::size_t>(3 + i)], a.t);
  for (int j = 0; j < a.q.size(); ++j)
    out.offer(relative_mismatch((b.q[j] - a.q[j]) / h, 0.5 * (a.dq[j] + b.dq[j])), names[static_cast<std::size_t>(6 + j)], a.t);
}

// Accelerations on the interval from sample k to k + 1, the same way: the central
// difference of the velocities at the midpoint against the mean of the accelerations at the
// ends, one relative mismatch per acceleration column (a_W, dw_B, ddq).
std::vector<double> acceleration_mismatches(const TrajectorySample& a, const TrajectorySample& b) {
  const double h = b.t - a.t;
  std::vector<double> e;
  e.reserve(static_cast<std::size_t>(6 + a.q.size()));
  for (int i = 0; i < 3; ++i) e.push_back(relative_mismatch((b.v_W[i] - a.v_W[i]) / h, 0.5 * (a.a_W[i] + b.a_W[i])));
  for (int i = 0; i < 3; ++i) e.push_back(relative_mismatch((b.w_B[i] - a.w_B[i]) / h, 0.5 * (a.dw_B[i] + b.dw_B[i])));
  for (int j = 0; j < a.q.size(); ++j)
    e.push_back(relative_mismatch((b.dq[j] - a.dq[j]) / h, 0.5 * (a.ddq[j] + b.ddq[j])));
  return e;
}

// Across the two intervals around sample k (a to c through b), by Simpson's rule for unequal
// steps: v(c) - v(a) against the integral of the accelerations, exact for cubic accelerations
// (the trapezoid above is exact for linear ones). Where the attitude's jerk changes fast, as
// next to a knot of the flat outputs, the trapezoid's own error reaches h^2 |a''| / 12.
std::vector<double> simpson_mismatches(const TrajectorySample& a, const TrajectorySample& b, const TrajectorySample& c) {
  const double h0 = b.t - a.t, h1 = c.t - b.t, h = h0 + h1;
  const double wa = h / 6.0 * (2.0 - h1 / h0), wb = h / 6.0 * h * h / (h0 * h1), wc = h / 6.0 * (2.0 - h0 / h1);
  auto mismatch = [&](double va, double vc, double aa, double ab, double ac) {
    return relative_mismatch((vc - va) / h, (wa * aa + wb * ab + wc * ac) / h);
  };
  std::vector<double> e;
  e.reserve(static_cast<std::size_t>(6 + a.q.size()));
  for (int i = 0; i < 3; ++i) e.push_back(mismatch(a.v_W[i], c.v_W[i], a.a_W[i], b.a_W[i], c.a_W[i]));
  for (int i = 0; i < 3; ++i) e.push_back(mismatch(a.w_B[i], c.w_B[i], a.dw_B[i], b.dw_B[i], c.dw_B[i]));
  for (int j = 0; j < a.q.size(); ++j) e.push_back(mismatch(a.dq[j], c.dq[j], a.ddq[j], b.ddq[j], c.ddq[j]));
  return e;
}

// Each sample's accelerations by the best of its two intervals and Simpson's rule across
// both (the first and last samples: the triple they end): the accelerations may step (inputs
// held between rows, a payload change) or kink (dw_B at the end of a move), which spoils the
// one interval across the break, and curve fast, which spoils the trapezoids; a wrong
// acceleration spoils all three (Simpson's weighs it 2/3 in the middle, 1/6 at an end).
void check_accelerations(const std::vector<TrajectorySample>& samples, MismatchTracker& out) {
  const std::vector<std::string> names = columns("a", "dw", "ddq", static_cast<int>(samples.front().q.size()));
  std::vector<std::vector<double>> intervals;
  intervals.reserve(samples.size());
  for (std::size_t k = 0; k + 1 < samples.size(); ++k)
    intervals.push_back(samples[k + 1].t == samples[k].t  // an instant: no difference to take
                            ? std::vector<double>(names.size(), std::numeric_limits<double>::infinity())
                            : acceleration_mismatches(samples[k], samples[k + 1]));
  for (std::size_t k = 0; k < samples.size(); ++k) {
    // The first and last samples by the triple they end (a wrong value there weighs 1/6).
    const std::size_t middle = std::clamp<std::size_t>(k, 1, samples.size() >= 2 ? samples.size() - 2 : 1);
    const bool triple =
        samples.size() >= 3 && samples[middle].t > samples[middle - 1].t && samples[middle + 1].t > samples[middle].t;
    const std::vector<double> simpson =
        triple ? simpson_mismatches(samples[middle - 1], samples[middle], samples[middle + 1]) : std::vector<double>();
    for (std::size_t c = 0; c < names.size(); ++c) {
      const double before = k > 0 ? intervals[k - 1][c] : std::numeric_limits<double>::infinity();
      const double after = k < intervals.size() ? intervals[k][c] : std::numeric_limits<double>::infinity();
      double best = std::min(before, after);
      if (triple) best = std::min(best, simpson[c]);
      if (std::isfinite(best)) out.offer(best, names[c], samples[k].t);  // none for a lone instant's row
    }
  }
}


ControlInput control_input_of(const TrajectorySample& s) { return {s.thrust, s.tau_B, s.tau_joints}; }

}  // namespace

DynamicsConsistency check_dynamics_consistency(Model& model, const std::vector<TrajectorySample>& samples) {
  DynamicsConsistency out;
  out.time = samples.front().t;
  for (const TrajectorySample& s : samples) {
    if (s.payload != model.payload_mass) set_payload_mass(model, s.payload);
    const RigidBodyState state = rigid_body_state(s);
    const Eigen::VectorXd needed = rigid_body_inverse_dynamics(model, state, rigid_body_acceleration(s));
    const Eigen::VectorXd applied = generalized_force(control_input_of(s));
    // Relative to the weight and the applied forces: a hover's residual against its thrust.
    const double scale = model.total_mass() * model.gravity + applied.norm();
    const double relative = (needed - applied).norm() / scale;
    if (relative > out.max_relative_residual) out.max_relative_residual = relative, out.time = s.t;
  }

  MismatchTracker velocity{0.0, "", samples.front().t}, acceleration{0.0, "", samples.front().t};
  const std::vector<std::string> velocity_names = columns("v", "w", "dq", static_cast<int>(samples.front().q.size()));
  for (std::size_t k = 0; k + 1 < samples.size(); ++k) check_velocities(samples[k], samples[k + 1], velocity_names, velocity);
  check_accelerations(samples, acceleration);
  out.max_velocity_mismatch = velocity.max;
  out.velocity_mismatch_column = velocity.column;
  out.velocity_mismatch_time = velocity.time;
  out.max_acceleration_mismatch = acceleration.max;
  out.acceleration_mismatch_column = acceleration.column;
  out.acceleration_mismatch_time = acceleration.time;
  return out;
}

}  // namespace amflat::verification_detail
