// Conversions between the rigid-body state and the paper's reduced state.
#pragma once

#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"

namespace amflat {

// `terms` must be computed at the state's joint angles. The reduced state has no base
// position (it is cyclic); the Euler angles are extracted with pitch in [-pi/2, pi/2].
ReducedState reduced_from_rigid(const ReducedTerms& terms, const RigidBodyState& state);
RigidBodyState rigid_from_reduced(const ReducedTerms& terms, const ReducedState& state,
                                  const Eigen::Vector3d& p_WB);

}  // namespace amflat
