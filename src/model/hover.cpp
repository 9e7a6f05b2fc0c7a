#include "amflat/model/hover.hpp"

#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rotation.hpp"

namespace amflat {

ControlInput static_hover_input(const Model& model, Eigen::Ref<const Eigen::VectorXd> q) {
  ReducedTerms terms;
  compute_first_moment(model, q, terms);  // no mass matrix: a hover has no accelerations
  const double g = model.gravity;
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  ControlInput u;
  u.thrust = terms.total_mass * g;
  u.tau_B = g * terms.Delta_B.cross(e3);
  u.tau_joints = g * terms.dDelta_deta.transpose() * e3;
  return u;
}

RigidBodyState hover_state(const TaskPoint& point) {
  RigidBodyState s;
  s.p_WB = point.xyz_W;
  s.R_WB = rotation_from_rpy({0.0, 0.0, point.yaw});
  s.q = point.q;
  s.dq = Eigen::VectorXd::Zero(point.q.size());
  return s;
}

}  // namespace amflat
