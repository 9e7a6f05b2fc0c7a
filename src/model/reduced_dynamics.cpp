#include "amflat/model/reduced_dynamics.hpp"

#include "amflat/model/kinematics.hpp"
#include "amflat/model/momentum.hpp"
#include "amflat/model/rotation.hpp"

#include "amflat/math/jet.hpp"

namespace amflat {
namespace {

// The bodies' sums: the first mass moment and its Jacobian, and with `mass_matrix` M and its
// factorization (most of the cost: the hover's torques need only the moment).
void accumulate_terms(const Model& model, Eigen::Ref<const Eigen::VectorXd> eta, bool mass_matrix, ReducedTerms& terms) {
  const int k = model.dof(), n = 6 + k;
  ArmFrames<double> frames;
  arm_frames<double>(model, eta, frames);
  terms.M.setZero(n, n);
  terms.Delta_B.setZero();
  terms.dDelta_deta.setZero(3, k);
  BodyJacobians<double> J;
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 6 + kMaxArmJoints> IB(3, n);
  for (int i = 0; i <= k; ++i) {
    body_jacobians<double>(model, frames, i, J);
    const double m = model.bodies[i].mass;
    if (mass_matrix) {
      // Accumulated in place: no temporaries for the products.
      terms.M.noalias() += m * J.A.transpose() * J.A;
      IB.noalias() = J.inertia_B * J.B;
      terms.M.noalias() += J.B.transpose() * IB;
    }
    terms.Delta_B += m * J.com_B;
    terms.dDelta_deta += m * J.A.rightCols(k);  // d r_i / d eta = J_r,i
  }
  terms.total_mass = model.total_mass();
  if (mass_matrix) terms.M_ldlt.compute(terms.M);
}

}  // namespace

void compute_reduced_terms(const Model& model, Eigen::Ref<const Eigen::VectorXd> eta, ReducedTerms& terms) {
  accumulate_terms(model, eta, true, terms);
}

void compute_first_moment(const Model& model, Eigen::Ref<const Eigen::VectorXd> eta, ReducedTerms& terms) {
  accumulate_terms(model, eta, false, terms);
}

ShapeRateTerms shape_rate_terms(const Model& model, Eigen::Ref<const Eigen::VectorXd> eta, Eigen::Ref<const Eigen::VectorXd> x_dot) {
  // Directional derivatives of h(eta) = M(eta) x_dot through first-order jets: along e_j,
  // x_dot . dh/deta_j = x_dot^T dM/deta_j x_dot = 2 dK/deta_j, and sum_j eta_dot_j dh/deta_j
  // = M_dot x_dot. Fixed-capacity jets and frames: this runs at every control update.
  const int k = model.dof(), n = 6 + k;
  using J1 = Jet<double, 1>;
  const Eigen::Matrix<J1, Eigen::Dynamic, 1, 0, 6 + kMaxArmJoints, 1> x_dot_jet = x_dot.cast<J1>();
  Eigen::Matrix<J1, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1> eta_jet(k);
  ArmFrames<J1> frames;  // refilled per direction
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6 + kMaxArmJoints, 1> dh(n);
  // Along e_j: eta_j's derivative 1, the others' 0.
  auto derivative_along = [&](int direction) -> const auto& {
    for (int j = 0; j < k; ++j) eta_jet[j] = J1::from_derivatives(eta[j], j == direction ? 1.0 : 0.0);
    arm_frames<J1>(model, eta_jet, frames);
    const auto h = generalized_momentum<J1>(model, frames, x_dot_jet);
    for (int r = 0; r < n; ++r) dh[r] = h[r].derivative(1);
    return dh;
  };
  // The derivative along eta_dot is the combination of those along the e_j (it is linear in
  // the direction): k passes, not k + 1.
  ShapeRateTerms out;
  out.M_dot_x_dot.setZero(n);
  out.dK_deta.resize(k);
  for (int j = 0; j < k; ++j) {
    const auto& dh_j = derivative_along(j);  // dM/deta_j x_dot
    out.dK_deta[j] = 0.5 * x_dot.dot(dh_j);
    out.M_dot_x_dot += x_dot[6 + j] * dh_j;
  }
  return out;
}

Eigen::VectorXd pack_reduced_state(const ReducedState& s) {
  const int k = static_cast<int>(s.eta.size());
  Eigen::VectorXd q(9 + 2 * k);
  q << s.p_B, s.l_B, s.rpy, s.eta, s.eta_dot;
  return q;
}

ReducedState unpack_reduced_state(const Eigen::VectorXd& q, int dof) {
  ReducedState s;
  s.p_B = q.segment<3>(0);
  s.l_B = q.segment<3>(3);
  s.rpy = q.segment<3>(6);
  s.eta = q.segment(9, dof);
  s.eta_dot = q.segment(9 + dof, dof);
  return s;
}

BaseTwist connection(const ReducedTerms& terms, const Eigen::Vector3d& p_B, const Eigen::Vector3d& l_B,
                     Eigen::Ref<const Eigen::VectorXd> eta_dot) {
  const int k = static_cast<int>(eta_dot.size());
  Eigen::Matrix<double, 6, 1> momenta;
  momenta << p_B, l_B;
  const Eigen::Matrix<double, 6, 1> twist = terms.M.topLeftCorner<6, 6>().ldlt().solve(
      momenta - terms.M.topRightCorner(6, k) * eta_dot);
  return {twist.head<3>(), twist.tail<3>()};
}

void body_momenta(const ReducedTerms& terms, const BaseTwist& twist, Eigen::Ref<const Eigen::VectorXd> eta_dot,
                  Eigen::Vector3d& p_B, Eigen::Vector3d& l_B) {
  const int k = static_cast<int>(eta_dot.size());
  Eigen::Matrix<double, 6, 1> v;
  v << twist.sdot_B, twist.omega_B;
  const Eigen::Matrix<double, 6, 1> momenta =
      terms.M.topLeftCorner<6, 6>() * v + terms.M.topRightCorner(6, k) * eta_dot;
  p_B = momenta.head<3>();
  l_B = momenta.tail<3>();
}

MomentumRates momentum_rates(const Model& model, const ReducedTerms& terms, const Eigen::Vector3d& gamma,
                             const BaseTwist& twist, Eigen::Ref<const Eigen::VectorXd> eta, Eigen::Ref<const Eigen::VectorXd> eta_dot,
                             const ControlInput& u) {
  const int k = model.dof(), n = 6 + k;
  const double g = model.gravity;
  const Eigen::Vector3d& sdot = twist.sdot_B;
  const Eigen::Vector3d& omega = twist.omega_B;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6 + kMaxArmJoints, 1> x_dot(n);
  x_dot << sdot, omega, eta_dot;
  Eigen::Vector3d p, l;
  body_momenta(terms, twist, eta_dot, p, l);

  // Momentum equations (eq. momenta) with tau_p = -g m_t gamma and the gravity moment.
  MomentumRates out;
  out.p_dot = p.cross(omega) - terms.total_mass * g * gamma + u.thrust * Eigen::Vector3d::UnitZ();
  out.l_dot = p.cross(sdot) + l.cross(omega) - g * terms.Delta_B.cross(gamma) + u.tau_B;

  // Shape momentum d/dt(dL/deta_dot) = dK/deta - g (dDelta/deta)^T gamma + tau_L.
  const ShapeRateTerms rates = shape_rate_terms(model, eta, x_dot);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6 + kMaxArmJoints, 1> momentum_rate(n);
  momentum_rate << out.p_dot, out.l_dot, rates.dK_deta - g * terms.dDelta_deta.transpose() * gamma + u.tau_joints;
  out.x_ddot = terms.M_ldlt.solve(momentum_rate - rates.M_dot_x_dot);
  return out;
}

ReducedDerivative reduced_dynamics(const Model& model, const ReducedTerms& terms, const ReducedState& s,
                                   const ControlInput& u) {
  const int k = model.dof();
  ReducedDerivative out;
  out.twist = connection(terms, s.p_B, s.l_B, s.eta_dot);
  // Advected parameter gamma = R_WB^T e3: the world vertical seen from the base.
  const Eigen::Vector3d gamma = rotation_from_rpy(s.rpy).row(2).transpose();
  MomentumRates rates = momentum_rates(model, terms, gamma, out.twist, s.eta, s.eta_dot, u);
  out.x_ddot = rates.x_ddot;
  out.q_dot.resize(9 + 2 * k);
  out.q_dot << rates.p_dot, rates.l_dot, body_rate_to_euler_rate(s.rpy, out.twist.omega_B), s.eta_dot,
      out.x_ddot.tail(k);
  return out;
}

void reduced_control_affine(const Model& model, const ReducedTerms& terms, const ReducedState& state,
                            Eigen::VectorXd& f, Eigen::MatrixXd& G) {
  const int k = model.dof(), n = 6 + k;
  ControlInput zero;
  zero.tau_joints = Eigen::VectorXd::Zero(k);
  f = reduced_dynamics(model, terms, state, zero).q_dot;

  // X = [0 I] M^{-1}: how the generalized forces reach eta_ddot.
  const Eigen::MatrixXd X = terms.M_ldlt.solve(Eigen::MatrixXd::Identity(n, n)).bottomRows(k);
  G.setZero(9 + 2 * k, 4 + k);
  G(2, k) = 1.0;                                         // p_dot <- T e3
  G.block<3, 3>(3, k + 1).setIdentity();                 // l_dot <- tau_B
  G.block(9 + k, 0, k, k) = X.rightCols(k);              // eta_ddot <- tau_L
  G.block(9 + k, k, k, 1) = X.col(2);                    // eta_ddot <- T
  G.block(9 + k, k + 1, k, 3) = X.middleCols<3>(3);      // eta_ddot <- tau_B
}

}  // namespace amflat
