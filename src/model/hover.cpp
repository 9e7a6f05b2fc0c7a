#include "amflat/model/hover.hpp"

#include "amflat/model/reduced_dynamics.hpp"

namespace amflat {

ControlInput static_hover_input(const Model& model, const Eigen::VectorXd& q) {
  ReducedTerms terms;
  compute_reduced_terms(model, q, terms);
  const double g = model.gravity;
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  ControlInput u;
  u.thrust = terms.total_mass * g;
  u.tau_B = g * terms.Delta_B.cross(e3);
  u.tau_joints = g * terms.dDelta_deta.transpose() * e3;
  return u;
}

}  // namespace amflat
