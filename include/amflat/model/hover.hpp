// Static hover: the inputs that hold the robot at rest with a level base.
#pragma once

#include "amflat/model/control_input.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace amflat {

// At rest with roll = pitch = 0 and joint angles q: T = m_t g, the base moments cancel the
// gravity moment of the arm and payload about the base origin (g Delta x e3), and the joint
// torques carry the arm's gravity load (g dDelta/deta^T e3).
ControlInput static_hover_input(const Model& model, Eigen::Ref<const Eigen::VectorXd> q);

// Hover at a task point: level base with the point's yaw and joint angles, zero velocity.
RigidBodyState hover_state(const TaskPoint& point);

}  // namespace amflat
