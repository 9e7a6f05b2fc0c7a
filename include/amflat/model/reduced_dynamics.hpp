// The paper's reduced equations of motion (Sections III-IV, Lagrangian reduction).
//
// Velocity coordinates x_dot = [sdot_B, omega_B, eta_dot]: sdot_B = R_WB^T d/dt(s_WB) is the
// base-origin velocity in B, omega_B the body rates in B, eta the joint angles.
// Reduced state q = [p_B, l_B, roll, pitch, yaw, eta, eta_dot] (size 9 + 2k) with the body
// momenta [p_B; l_B] = dL/d[sdot_B; omega_B] (eq. connectioneq_inv).
//
// Departures from the printed paper (see shared/paper/NOTES.md), each checked against the
// independent rigid-body model in tests:
// - the gravity moment about the base origin is -g Delta x gamma (printed: -g S(gamma) Delta);
// - the joint gravity load (dDelta/deta)^T gamma belongs to the shape dynamics, not tau_l;
// - the shape dynamics are the Euler-Lagrange equations of eta written as
//   d/dt(dL/deta_dot) = dK/deta - dV/deta + tau_L, combined with the momentum equations into
//   M x_ddot = [p_dot; l_dot; d/dt(dL/deta_dot)] - M_dot x_dot, which carries the quasi-velocity
//   (Lie-bracket) terms that the Christoffel formula (eq. coriolismatrix) misses.
#pragma once

#include "amflat/model/control_input.hpp"
#include "amflat/model/model.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <vector>

namespace amflat {

// Configuration-dependent terms of the reduced model (Pinocchio-style `Data`).
// Fixed capacity: the terms are refreshed at every control update.
using ReducedMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6 + kMaxArmJoints, 6 + kMaxArmJoints>;
struct ReducedTerms {
  ReducedMatrix M;                    // (6+k)x(6+k) mass matrix M(eta)
  Eigen::Vector3d Delta_B = Eigen::Vector3d::Zero();  // kg m, sum_i m_i r_i (first mass moment in B)
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxArmJoints> dDelta_deta;  // 3 x k
  double total_mass = 0.0;
  Eigen::LDLT<ReducedMatrix> M_ldlt;
};

// Fills M(eta), Delta(eta) and dDelta/deta.
void compute_reduced_terms(const Model& model, Eigen::Ref<const Eigen::VectorXd> eta, ReducedTerms& terms);
// Delta(eta), dDelta/deta and the total mass alone, as compute_reduced_terms computes them (M
// zero, M_ldlt not computed).
void compute_first_moment(const Model& model, Eigen::Ref<const Eigen::VectorXd> eta, ReducedTerms& terms);

// The velocity terms of the shape dynamics, exact (Taylor jets of M(eta) x_dot along eta):
// M_dot x_dot = sum_j dM/deta_j x_dot eta_dot_j, and dK/deta_j = 1/2 x_dot^T dM/deta_j x_dot.
struct ShapeRateTerms {
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6 + kMaxArmJoints, 1> M_dot_x_dot;  // size 6 + k
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1> dK_deta;          // size k
};
ShapeRateTerms shape_rate_terms(const Model& model, Eigen::Ref<const Eigen::VectorXd> eta, Eigen::Ref<const Eigen::VectorXd> x_dot);

struct ReducedState {
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();  // kg m/s, linear body momentum in B
  Eigen::Vector3d l_B = Eigen::Vector3d::Zero();  // kg m^2/s, angular body momentum about the base origin, in B
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  // rad, R_WB = Rz(yaw) Ry(pitch) Rx(roll)
  JointVectorXd eta;                              // rad
  JointVectorXd eta_dot;                          // rad/s
};

Eigen::VectorXd pack_reduced_state(const ReducedState& state);
ReducedState unpack_reduced_state(const Eigen::VectorXd& q, int dof);

struct BaseTwist {
  Eigen::Vector3d sdot_B = Eigen::Vector3d::Zero();   // m/s
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();  // rad/s
};

// Eq. connectioneq: [sdot_B; omega_B] = M_s^{-1} ([p; l] - M_sl eta_dot).
BaseTwist connection(const ReducedTerms& terms, const Eigen::Vector3d& p_B, const Eigen::Vector3d& l_B,
                     Eigen::Ref<const Eigen::VectorXd> eta_dot);

// Eq. connectioneq_inv: [p; l] = M_s [sdot_B; omega_B] + M_sl eta_dot.
void body_momenta(const ReducedTerms& terms, const BaseTwist& twist, Eigen::Ref<const Eigen::VectorXd> eta_dot,
                  Eigen::Vector3d& p_B, Eigen::Vector3d& l_B);

struct ReducedDerivative {
  Eigen::VectorXd q_dot;   // d/dt of the reduced state, size 9 + 2k
  Eigen::VectorXd x_ddot;  // [d/dt sdot_B, d/dt omega_B, eta_ddot], size 6 + k
  BaseTwist twist;         // the velocities from the connection
};

// The momentum equations and the shape dynamics from the velocities: p_dot, l_dot and
// x_ddot = M^{-1}([p_dot; l_dot; d/dt dL/deta_dot] - M_dot x_dot). gamma = R_WB^T e3.
// `terms` must have been computed at eta.
struct MomentumRates {
  Eigen::Vector3d p_dot = Eigen::Vector3d::Zero();
  Eigen::Vector3d l_dot = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6 + kMaxArmJoints, 1> x_ddot;  // fixed capacity: per control update
};
MomentumRates momentum_rates(const Model& model, const ReducedTerms& terms, const Eigen::Vector3d& gamma,
                             const BaseTwist& twist, Eigen::Ref<const Eigen::VectorXd> eta, Eigen::Ref<const Eigen::VectorXd> eta_dot,
                             const ControlInput& u);

// q_dot = f(q) + G(q) u. `terms` must have been computed at state.eta.
ReducedDerivative reduced_dynamics(const Model& model, const ReducedTerms& terms, const ReducedState& state,
                                   const ControlInput& u);

// The control-affine form (eq. control_affine_form_final): f (9+2k) and G ((9+2k)x(4+k)) with
// u = [tau_L, T, tau_x, tau_y, tau_z].
void reduced_control_affine(const Model& model, const ReducedTerms& terms, const ReducedState& state,
                            Eigen::VectorXd& f, Eigen::MatrixXd& G);

}  // namespace amflat
