// The inverse of the flatness map: from the full state to the flat outputs and derivatives.
#pragma once

#include "amflat/flatness/flatness_map.hpp"
#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"

namespace amflat {

// The extended state of the dynamic extension (Section V-B): the rigid-body state with the
// thrust and its first two time derivatives, and the accelerations that carry c^(4).
struct ExtendedState {
  RigidBodyState state;
  Eigen::Vector3d dw_B = Eigen::Vector3d::Zero();  // rad/s^2, body angular acceleration in B
  JointVectorXd ddq;                               // rad/s^2
  double thrust = 0.0;                             // N
  double thrust_dot = 0.0;                         // N/s
  double thrust_ddot = 0.0;                        // N/s^2
};

struct InverseFlatness {
  FlatOutputs sigma;             // zero when singular
  SingularityCheck singularity;  // as the forward map: T = 0, |roll| or |pitch| = pi/2
};

// The extended state of the map's motion.
ExtendedState extended_state(const FlatnessMap& map);

// c = s + R Delta / m_t, p_e = R p = m_t c_dot, m_t c_ddot = T R e3 - m_t g e3 and its two
// derivatives, yaw and its rates from the body rates. The yaw is returned within pi of
// `yaw_reference` (pass the previous or desired yaw: the flat yaw is continuous, not wrapped).
InverseFlatness inverse_flatness_map(const Model& model, const ExtendedState& x, double yaw_reference = 0.0);
// The same with `terms` computed at x.state.q by the caller (who may need them again).
InverseFlatness inverse_flatness_map(const Model& model, const ReducedTerms& terms, const ExtendedState& x,
                                     double yaw_reference);

}  // namespace amflat
