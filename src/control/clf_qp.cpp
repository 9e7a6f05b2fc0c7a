#include "amflat/control/clf_qp.hpp"

#include "amflat/flatness/inverse_map.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/model/rotation.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace amflat {
namespace {

// The number of QP rows: CLF, delta >= 0, two per torque, two for T_ddot, two per joint limit.
int row_count(int k) { return 2 + 2 * (3 + k) + 2 + 2 * k; }

// The interval the thrust barrier (and the optional T_ddot bound) allows T_ddot.
void thrust_ddot_interval(const ActuatorLimits& limits, const ClfQpOptions& options, double T, double T_dot,
                          double& lower, double& upper) {
  const double l = options.thrust_barrier_rate;
  upper = l * l * (limits.thrust_max - T) - 2.0 * l * T_dot;
  lower = -l * l * (T - limits.thrust_min) - 2.0 * l * T_dot;
  const double cap = options.thrust_ddot_max;
  // The T_ddot bound is the actuator's and wins; the barrier then holds as far as it can.
  if (lower > cap) lower = upper = cap;
  else if (upper < -cap) lower = upper = -cap;
  else lower = std::max(lower, -cap), upper = std::min(upper, cap);
}

}  // namespace

const char* to_string(QpObjective objective) {
  switch (objective) {
    case QpObjective::MinimumNormV: return "paper";
    case QpObjective::Feedforward: return "feedforward";
    case QpObjective::FeedbackLinearizing: return "feedback";
  }
  return "?";
}

ClfQpOptions paper_clf_qp_options() {
  ClfQpOptions o;
  o.clf.output = TrackedOutput::Momentum;
  o.clf.epsilon = 1.0;
  o.objective = QpObjective::MinimumNormV;
  o.error_saturation = 0.0;  // the paper's form, as printed
  return o;
}

ClfQpOptions default_clf_qp_options() {
  ClfQpOptions o;
  o.clf.output = TrackedOutput::Position;
  o.clf.epsilon = 0.1;
  o.objective = QpObjective::FeedbackLinearizing;
  return o;
}

ExtendedInputVector feedforward_input(const FlatnessMap& map) {
  return extended_input_vector(map.tau_joints, map.thrust_ddot, map.tau_B);
}

Eigen::Vector3d thrust_com_acceleration(const Model& model, const Eigen::Matrix3d& R_WB, double thrust) {
  return thrust * R_WB.col(2) / model.total_mass() - model.gravity * Eigen::Vector3d::UnitZ();
}

const Eigen::Vector3d& AccelerationBiasObserver::update(double dt, const Eigen::Vector3d& v,
                                                        const Eigen::Vector3d& a_model) {
  if (!started_) {
    started_ = true;
    v_hat_ = v;
    a_model_ = a_model;
    return bias_;
  }
  // Predict with the trapezoid of the model acceleration and the held bias, then correct
  // with the continuous gains over the step (both poles at -w).
  v_hat_ += dt * (0.5 * (a_model_ + a_model) + bias_);
  const Eigen::Vector3d innovation = v - v_hat_;
  v_hat_ += 2.0 * w_ * dt * innovation;
  bias_ += w_ * w_ * dt * innovation;
  a_model_ = a_model;
  return bias_;
}

const Eigen::VectorXd& VBiasObserver::update(double dt, const Eigen::VectorXd& x, const Eigen::VectorXd& v_model) {
  if (x_hat_.size() != x.size() || v_model.size() != x.size()) {
    x_hat_ = x;
    bias_ = Eigen::VectorXd::Zero(x.size());
    return bias_;
  }
  x_hat_ += dt * (v_model + bias_);
  const Eigen::VectorXd innovation = x - x_hat_;
  x_hat_ += 2.0 * w_ * dt * innovation;
  bias_ += w_ * w_ * dt * innovation;
  return bias_;
}

ClfQpController::ClfQpController(const Model& model, const ClfQpOptions& options)
    : model_(model), options_(options), clf_(make_clf(model.dof(), options.clf)) {
  if (!clf_.valid) throw std::invalid_argument("the CLF's Riccati equation did not converge");
  if (!(options.slack_weight > 0.0) || !(options.slack_regularization > 0.0) ||
      !(options.thrust_barrier_rate > 0.0) || !(options.thrust_ddot_max > 0.0))
    throw std::invalid_argument("CLF-QP weights, barrier rate and T_ddot bound must be > 0");
  if (!(options.error_saturation >= 0.0) || !std::isfinite(options.error_saturation))
    throw std::invalid_argument("the CLF-QP's error saturation must be finite and >= 0 m (0: off)");
  const int k = model.dof(), n = 5 + k;
  if (!model.rotors.empty()) rotors_.emplace(model.rotors);
  const int rows = row_count(k) + (rotors_ ? static_cast<int>(rotors_->polytope().h.size()) : 0);
  H_.setZero(n, n);
  g_.setZero(n);
  C_.setZero(rows, n);
  d_.setZero(rows);
}

void ClfQpController::set_payload_mass(double payload_kg) { amflat::set_payload_mass(model_, payload_kg); }

ExtendedInputVector ClfQpController::model_v(const ExtendedInputVector& u_de) const {
  if (f_v_model_.size() == 0 || u_de.size() != G_v_.cols()) return {};
  return f_v_model_ + G_v_ * u_de;
}

TrackingErrors tracking_errors(const Model& model, const RigidBodyState& state, const FlatOutputs& desired) {
  TrackingErrors e;
  Eigen::Vector3d com;
  SystemMomentum momentum;
  system_com_and_momentum(model, state, com, momentum);
  e.com = com - desired.c[0];
  e.momentum = momentum.linear_W - model.total_mass() * desired.c[1];
  const double yaw = yaw_from_rotation(state.R_WB);
  e.yaw = std::remainder(yaw - desired.yaw[0], 2.0 * M_PI);
  e.joints = state.q - desired.eta[0];
  return e;
}

ClfQpCommand ClfQpController::update(const ExtendedMeasurement& x, const FlatOutputs& desired,
                                     const FlatnessMap& desired_map) {
  const int k = model_.dof(), m = 4 + k;
  ClfQpCommand cmd;
  cmd.u_ff = desired_map.singularity == Singularity::None ? feedforward_input(desired_map)
                                                          : ExtendedInputVector::Zero(m);
  cmd.u_de = cmd.u_ff;

  // The measured flat outputs up to c''' (no accelerations needed) and the extension.
  xs_.state = x.state;
  xs_.ddq.setZero(k);
  xs_.thrust = x.thrust;
  xs_.thrust_dot = x.thrust_dot;
  compute_reduced_terms(model_, x.state.q, terms_);  // one evaluation for both
  const InverseFlatness inv = inverse_flatness_map(model_, terms_, xs_, desired.yaw[0]);
  DynamicExtension ext = dynamic_extension(model_, terms_, x.state, x.thrust, x.thrust_dot);
  cmd.singularity = inv.singularity.kind != Singularity::None ? inv.singularity.kind : ext.singularity.kind;
  if (cmd.singularity == Singularity::None && desired_map.singularity != Singularity::None)
    cmd.singularity = desired_map.singularity;
  double lower = 0.0, upper = 0.0;
  thrust_ddot_interval(model_.limits, options_, x.thrust, x.thrust_dot, lower, upper);
  // Without a solution, the feedforward within the limits.
  auto clip_to_limits = [&](ExtendedInputVector& u) {
    for (int i = 0; i < k; ++i) u[i] = std::clamp(u[i], -model_.joints[i].limits.tau_max, model_.joints[i].limits.tau_max);
    u[k] = std::clamp(u[k], lower, upper);
    for (int i = 0; i < 3; ++i)
      u[k + 1 + i] = std::clamp(u[k + 1 + i], -model_.limits.base_torque_max[i], model_.limits.base_torque_max[i]);
  };
  if (cmd.singularity != Singularity::None) {
    clip_to_limits(cmd.u_de);
    return cmd;
  }

  // h from the error derivatives; the p channel is m_t c (position) or m_t c_dot (momentum).
  const double m_t = model_.total_mass();
  const int r_p = p_channel_degree(clf_.output), first = clf_.output == TrackedOutput::Position ? 0 : 1;
  std::array<Eigen::Vector3d, 4> measured_c = {inv.sigma.c[0], inv.sigma.c[1], inv.sigma.c[2] + x.com_acceleration_bias,
                                               inv.sigma.c[3]};
  std::array<Eigen::Vector3d, 4> p;
  for (int j = 0; j < 4; ++j)
    p[j] = j < r_p ? Eigen::Vector3d(m_t * (measured_c[first + j] - desired.c[first + j])) : Eigen::Vector3d::Zero();
  // A large error is closed as if the reference stood error_saturation away (the reference
  // translated towards the robot): the CLF's gains are for small errors, and a step of many
  // tube widths would command a flip.
  if (options_.error_saturation > 0.0) {
    const double limit = m_t * options_.error_saturation;
    const double norm = p[0].norm();
    if (norm > limit) p[0] *= limit / norm;
  }
  std::array<YawJointVector, 2> e2;
  for (int j = 0; j < 2; ++j) {
    e2[j].resize(1 + k);
    e2[j][0] = inv.sigma.yaw[j] - desired.yaw[j];
    e2[j].tail(k) = inv.sigma.eta[j] - desired.eta[j];
  }
  cmd.h = stack_error(clf_.output, p, e2);
  const ExtendedInputVector f_v_model = ext.f_v;  // the observer predicts with the model alone
  if (x.v_bias.size() == m) ext.f_v += x.v_bias;
  const ClfTerms terms = clf_terms(clf_, cmd.h);
  cmd.V = terms.V;

  ExtendedInputVector sigma_r(m);
  sigma_r << m_t * desired.c[4], desired.yaw[2], desired.eta[2];

  // Objective over z = [u, delta].
  H_.setZero();
  g_.setZero();
  if (options_.objective == QpObjective::Feedforward) {
    H_.topLeftCorner(m, m).setIdentity();
    g_.head(m) = -cmd.u_ff;
  } else if (options_.objective == QpObjective::FeedbackLinearizing) {
    const ExtendedInputVector mu = clf_nominal_feedback(clf_, cmd.h);
    H_.topLeftCorner(m, m).setIdentity();
    lu_.compute(ext.G_v);
    g_.head(m) = -lu_.solve(sigma_r + mu - ext.f_v);
  } else {
    H_.topLeftCorner(m, m) = ext.G_v.transpose() * ext.G_v;
    g_.head(m) = ext.G_v.transpose() * ext.f_v;
  }
  H_(m, m) = options_.slack_regularization;
  g_[m] = options_.slack_weight;

  // The CLF row, normalized: (a u + b) / nu <= delta.
  C_.setZero();
  d_.setZero();
  const Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, 4 + kMaxArmJoints> a = terms.LgV * ext.G_v;
  const double b = terms.LfV + terms.LgV.dot(ext.f_v - sigma_r) + clf_.rate * terms.V;
  const double nu = a.norm() > 1e-12 ? a.norm() : 1.0;
  int row = 0;
  C_.block(row, 0, 1, m) = a / nu;
  C_(row, m) = -1.0;
  d_[row++] = -b / nu;
  C_(row, m) = -1.0;  // delta >= 0
  d_[row++] = 0.0;
  auto bound = [&](int column, double lo, double hi) {
    C_(row, column) = 1.0;
    d_[row++] = hi;
    C_(row, column) = -1.0;
    d_[row++] = -lo;
  };
  for (int i = 0; i < k; ++i) {
    const double limit = model_.joints[i].limits.tau_max;
    bound(i, -limit, limit);
  }
  for (int i = 0; i < 3; ++i) bound(k + 1 + i, -model_.limits.base_torque_max[i], model_.limits.base_torque_max[i]);
  bound(k, lower, upper);
  // The rotors' reachable set at the measured thrust, H_T T + H_tau tau_B <= h, as rows on
  // tau_B. A facet the thrust alone already crosses is relaxed to tau_B's side of zero
  // (right-hand side >= 0), so that the QP stays feasible; the thrust barrier pulls T back.
  if (rotors_) {
    const WrenchPolytope& reach = rotors_->polytope();
    for (Eigen::Index j = 0; j < reach.h.size(); ++j) {
      C_.block(row, k + 1, 1, 3) = reach.H.block<1, 3>(j, 1);
      d_[row++] = std::max(reach.h[j] - reach.H(j, 0) * x.thrust, 0.0);
    }
  }
  // Joint limits: q_ddot = (f_v + G_v u)[4 + i] <= l^2 (q_max - q) - 2 l q_dot, and the mirror.
  const double l = options_.joint_barrier_rate;
  for (int i = 0; i < k; ++i) {
    const JointLimits& lim = model_.joints[i].limits;
    const double q = x.state.q[i], dq = x.state.dq[i];
    C_.block(row, 0, 1, m) = ext.G_v.row(4 + i);
    d_[row++] = l * l * (lim.q_max - q) - 2.0 * l * dq - ext.f_v[4 + i];
    C_.block(row, 0, 1, m) = -ext.G_v.row(4 + i);
    d_[row++] = l * l * (q - lim.q_min) + 2.0 * l * dq + ext.f_v[4 + i];
  }

  solve_dense_qp(H_, g_, C_, d_, qp_work_, qp_);
  const QpResult& qp = qp_;
  cmd.qp_status = qp.status;
  if (qp.status != QpResult::Status::Optimal || !qp.x.allFinite()) {
    clip_to_limits(cmd.u_de);  // keep flying on the feedforward; the caller reports the failure
    return cmd;
  }
  cmd.ok = true;
  cmd.u_de = qp.x.head(m);
  clip_to_limits(cmd.u_de);  // the boxes are hard: no solver rounding beyond them
  const double delta = std::max(0.0, qp.x[m]);
  cmd.slack = nu * delta;
  cmd.V_dot = terms.LfV + terms.LgV.dot(ext.f_v + ext.G_v * cmd.u_de - sigma_r);
  cmd.v_model = f_v_model + ext.G_v * cmd.u_de;
  f_v_model_ = f_v_model;
  G_v_ = ext.G_v;
  cmd.v_integral.resize(m);
  cmd.v_integral << m_t * measured_c[first + r_p - 1], inv.sigma.yaw[1], inv.sigma.eta[1];
  cmd.clf_active = qp.multipliers[0] > 0.0;
  for (int i = 2; i < row; ++i) cmd.saturated = cmd.saturated || qp.multipliers[i] > 0.0;
  return cmd;
}

}  // namespace amflat
