// The dynamic extension of the paper's Section V-B: with T and T_dot as states and T_ddot as
// an input, the flat outputs have vector relative degree [3, 3, 3, 2, ..., 2] and
//   v = [p_e^(3), yaw^(2), eta^(2)] = f_v(q_de) + G_v(q_de) u_de,
//   u_de = [tau_L (k), T_ddot, tau_x, tau_y, tau_z].
// f_v and G_v are built from their definitions (the printed f_de / G_de carry index slips).
#pragma once

#include "amflat/flatness/flatness_map.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"

#include <Eigen/Core>

namespace amflat {

struct DynamicExtension {
  // Fixed capacity: built at every control update.
  ExtendedInputVector f_v;  // size 4 + k
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4 + kMaxArmJoints, 4 + kMaxArmJoints> G_v;  // (4 + k) x (4 + k), the decoupling matrix
  SingularityCheck singularity;  // when singular (G_v loses rank), f_v and G_v are zero
};

// d^2/dt^2 (T R e3) = T_ddot R e3 + 2 T_dot R (w x e3) + T R (w x (w x e3) + w_dot x e3),
// which is p_e^(3) = m_t c^(4) (N/s^2; R = R_WB, w = w_B).
Eigen::Vector3d thrust_vector_second_derivative(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& w_B,
                                                const Eigen::Vector3d& dw_B, double thrust, double thrust_dot,
                                                double thrust_ddot);

struct Conditioning {
  int rank = 0;                 // numerical rank (singular values above 1e-12 sigma_max)
  double condition_number = 0;  // sigma_max / sigma_min, infinite when singular
};
// From a singular value decomposition: for reports, not for every control step.
Conditioning conditioning(const Eigen::MatrixXd& G_v);

// Singular where the flatness map is: T = 0 (the base moments no longer reach p_e^(3)) or
// |roll| or |pitch| = pi/2 (the yaw rate of roll-pitch-yaw).
DynamicExtension dynamic_extension(const Model& model, const RigidBodyState& state, double thrust,
                                   double thrust_dot);
// The same with `terms` computed at state.q by the caller (who may need them again).
DynamicExtension dynamic_extension(const Model& model, const ReducedTerms& terms, const RigidBodyState& state,
                                   double thrust, double thrust_dot);

// The paper's u_de from the actuator inputs and T_ddot.
ExtendedInputVector extended_input_vector(Eigen::Ref<const Eigen::VectorXd> tau_joints, double thrust_ddot,
                                      const Eigen::Vector3d& tau_B);

}  // namespace amflat
