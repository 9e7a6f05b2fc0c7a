// A row of the trajectory file as the rigid-body model's state and accelerations: the one
// conversion every reader of trajectory files uses (the plant, the audit, the tests).
#pragma once

#include "amflat/io/trajectory_file.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"

namespace amflat {

// v_B = R_WB^T v_W; w_B, q and dq as they are.
RigidBodyState rigid_body_state(const TrajectorySample& sample);
// dv_B from the classical a_W (base_velocity_rate_B); dw_B and ddq as they are.
RigidBodyAcceleration rigid_body_acceleration(const TrajectorySample& sample);

}  // namespace amflat
