#include "amflat/model/control_input.hpp"

namespace amflat {

Eigen::VectorXd to_paper_input_vector(const ControlInput& u) {
  const int k = static_cast<int>(u.tau_joints.size());
  Eigen::VectorXd v(4 + k);
  v << u.tau_joints, u.thrust, u.tau_B;
  return v;
}

ControlInput from_paper_input_vector(const Eigen::VectorXd& v, int dof) {
  ControlInput u;
  u.tau_joints = v.head(dof);
  u.thrust = v[dof];
  u.tau_B = v.segment<3>(dof + 1);
  return u;
}

}  // namespace amflat
