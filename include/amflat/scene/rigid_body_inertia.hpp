// Mass properties of a rigid body, and their sum: what the model's bodies are made of and how
// a URDF body's links (and a payload) are merged into one.
#pragma once

#include <Eigen/Core>

namespace amflat {

// Mass properties of one rigid body in its own frame.
struct RigidBodyInertia {
  double mass = 0.0;                                    // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();        // m, in the body frame
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  // kg m^2, about the CoM, body axes
};

// Sum of two bodies given in the same frame (parallel-axis theorem).
RigidBodyInertia combine(const RigidBodyInertia& a, const RigidBodyInertia& b);

}  // namespace amflat
