// The actuator inputs shared by every dynamics model.
#pragma once

#include "amflat/model/joint_vector.hpp"

#include <Eigen/Core>

namespace amflat {

struct ControlInput {
  double thrust = 0.0;                            // N, along +z_B at the base origin
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();  // N m, body moments about the base axes
  JointVectorXd tau_joints;                       // N m, joint i acts on link i, reaction on i-1
};

// The paper's input vector u = [tau_L, T, tau_x, tau_y, tau_z] (size 4 + k).
Eigen::VectorXd to_paper_input_vector(const ControlInput& u);
ControlInput from_paper_input_vector(const Eigen::VectorXd& u, int dof);

}  // namespace amflat
