// An independent floating-base rigid-body model (Featherstone's spatial algebra: recursive
// Newton-Euler for the bias forces, composite rigid body for the mass matrix), on rotation
// matrices with no Euler angles. It is the simulation plant and the oracle against which the
// paper's reduced equations are tested; it shares no dynamics code with them.
//
// Generalized velocity nu = [v_B, w_B, dq] (size 6 + k): v_B = R_WB^T d/dt(p_WB) is the base
// origin velocity in B, w_B the base angular velocity in B. Its time derivative
// nu_dot = [dv_B, dw_B, ddq] holds the derivatives of these components; the classical
// acceleration of the base origin in W is a_W = R_WB (dv_B + w_B x v_B).
#pragma once

#include "amflat/model/control_input.hpp"
#include "amflat/model/model.hpp"

#include <Eigen/Core>

namespace amflat {

struct RigidBodyState {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  // m, base origin in W
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  JointVectorXd q;                                 // rad
  Eigen::Vector3d v_B = Eigen::Vector3d::Zero();   // m/s, base origin velocity in B
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();   // rad/s, body rates in B
  JointVectorXd dq;                                // rad/s
};

struct RigidBodyAcceleration {
  Eigen::Vector3d dv_B = Eigen::Vector3d::Zero();  // d/dt of v_B's components, m/s^2
  Eigen::Vector3d dw_B = Eigen::Vector3d::Zero();  // rad/s^2
  JointVectorXd ddq;                               // rad/s^2
};

// Classical acceleration of the base origin in W: a_W = R_WB (dv_B + w_B x v_B), and back.
Eigen::Vector3d base_acceleration_W(const RigidBodyState& state, const RigidBodyAcceleration& accel);
Eigen::Vector3d base_velocity_rate_B(const RigidBodyState& state, const Eigen::Vector3d& a_W);

// Generalized force [f_B, n_B, tau] in the same ordering as nu: force and moment on the base
// about its origin in B, then joint torques.
Eigen::VectorXd generalized_force(const ControlInput& u);

// Mass matrix H(q) in the ordering of nu.
Eigen::MatrixXd rigid_body_mass_matrix(const Model& model, Eigen::Ref<const Eigen::VectorXd> q);

// Generalized forces needed for nu_dot at `state` under gravity (inverse dynamics).
Eigen::VectorXd rigid_body_inverse_dynamics(const Model& model, const RigidBodyState& state,
                                            const RigidBodyAcceleration& accel);

// Accelerations under the actuator inputs (forward dynamics).
RigidBodyAcceleration rigid_body_forward_dynamics(const Model& model, const RigidBodyState& state,
                                                  const ControlInput& u);
// The same with an external force f_W (N, in W) on the base at its origin.
RigidBodyAcceleration rigid_body_forward_dynamics(const Model& model, const RigidBodyState& state,
                                                  const ControlInput& u, const Eigen::Vector3d& f_W);
// The same into `out`, whose ddq keeps its storage (the plant's integrator stages, four per
// step).
void rigid_body_forward_dynamics(const Model& model, const RigidBodyState& state, const ControlInput& u,
                                 const Eigen::Vector3d& f_W, RigidBodyAcceleration& out);

struct SystemMomentum {
  Eigen::Vector3d linear_W = Eigen::Vector3d::Zero();   // kg m/s
  Eigen::Vector3d angular_W = Eigen::Vector3d::Zero();  // kg m^2/s, about the world origin
};

double kinetic_energy(const Model& model, const RigidBodyState& state);
double potential_energy(const Model& model, const RigidBodyState& state);  // zero at z_W = 0
SystemMomentum system_momentum(const Model& model, const RigidBodyState& state);
Eigen::Vector3d system_com_W(const Model& model, const RigidBodyState& state);
// Both from one kinematic tree (the tracking errors need both at every control update).
void system_com_and_momentum(const Model& model, const RigidBodyState& state, Eigen::Vector3d& com_W,
                             SystemMomentum& momentum);

}  // namespace amflat
