// Joint-space vectors of fixed capacity: the state, input and accelerations of the arm are
// copied at every integrator stage and control update, and a heap allocation there costs as
// much as a link's dynamics.
#pragma once

#include "amflat/scene/scene.hpp"

#include <Eigen/Core>

namespace amflat {

using JointVectorXd = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1>;
// The dynamic extension's input u_de = [tau_L, T_ddot, tau_B] and its output v (4 + k).
using ExtendedInputVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4 + kMaxArmJoints, 1>;

}  // namespace amflat
