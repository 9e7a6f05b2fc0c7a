#include "amflat/model/state_conversion.hpp"

#include "amflat/model/rotation.hpp"

namespace amflat {

ReducedState reduced_from_rigid(const ReducedTerms& terms, const RigidBodyState& state) {
  ReducedState out;
  out.rpy = rpy_from_rotation(state.R_WB);
  out.eta = state.q;
  out.eta_dot = state.dq;
  body_momenta(terms, {state.v_B, state.w_B}, state.dq, out.p_B, out.l_B);
  return out;
}

RigidBodyState rigid_from_reduced(const ReducedTerms& terms, const ReducedState& state,
                                  const Eigen::Vector3d& p_WB) {
  const BaseTwist twist = connection(terms, state.p_B, state.l_B, state.eta_dot);
  RigidBodyState out;
  out.p_WB = p_WB;
  out.R_WB = rotation_from_rpy(state.rpy);
  out.q = state.eta;
  out.dq = state.eta_dot;
  out.v_B = twist.sdot_B;
  out.w_B = twist.omega_B;
  return out;
}

}  // namespace amflat
