// Internal to amflat_verification: the consistency checks of the trajectory audit
// (dynamics_consistency.cpp), used by trajectory_audit.cpp.
#pragma once

#include "amflat/io/trajectory_file.hpp"
#include "amflat/model/model.hpp"
#include "amflat/verification/trajectory_audit.hpp"

#include <vector>

namespace amflat::verification_detail {

// The rigid-body residual and the finite-difference mismatches (see DynamicsConsistency) of
// valid samples (checked by the caller). `model` is the scene's; its payload is set per sample.
DynamicsConsistency check_dynamics_consistency(Model& model, const std::vector<TrajectorySample>& samples);

}  // namespace amflat::verification_detail
