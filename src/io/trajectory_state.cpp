#include "amflat/io/trajectory_state.hpp"

#include "amflat/model/rotation.hpp"

namespace amflat {

RigidBodyState rigid_body_state(const TrajectorySample& s) {
  RigidBodyState x;
  x.p_WB = s.p_WB;
  x.R_WB = rotation_from_rpy(s.rpy);
  x.q = s.q;
  x.v_B = x.R_WB.transpose() * s.v_W;
  x.w_B = s.w_B;
  x.dq = s.dq;
  return x;
}

RigidBodyAcceleration rigid_body_acceleration(const TrajectorySample& s) {
  return {base_velocity_rate_B(rigid_body_state(s), s.a_W), s.dw_B, s.ddq};
}

}  // namespace amflat
