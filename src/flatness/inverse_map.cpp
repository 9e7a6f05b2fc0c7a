#include "amflat/flatness/inverse_map.hpp"

#include "amflat/flatness/dynamic_extension.hpp"

#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/model/state_conversion.hpp"

#include <cmath>

namespace amflat {

ExtendedState extended_state(const FlatnessMap& m) {
  ExtendedState x;
  x.state = rigid_body_state(m);
  x.dw_B = m.dw_B;
  x.ddq = m.ddq;
  x.thrust = m.thrust;
  x.thrust_dot = m.thrust_dot;
  x.thrust_ddot = m.thrust_ddot;
  return x;
}

InverseFlatness inverse_flatness_map(const Model& model, const ExtendedState& x, double yaw_reference) {
  ReducedTerms terms;
  compute_reduced_terms(model, x.state.q, terms);
  return inverse_flatness_map(model, terms, x, yaw_reference);
}

InverseFlatness inverse_flatness_map(const Model& model, const ReducedTerms& terms, const ExtendedState& x,
                                     double yaw_reference) {
  const RigidBodyState& s = x.state;
  const double m = model.total_mass(), g = model.gravity;
  const int k = model.dof();
  InverseFlatness out;
  FlatOutputs& f = out.sigma;
  const Eigen::Vector3d rpy = rpy_from_rotation(s.R_WB);
  out.singularity = classify_singularity(s.R_WB.col(2), rpy[2], x.thrust, m * g);
  if (out.singularity.kind != Singularity::None) {
    for (auto& c : f.c) c.setZero();
    f.yaw = {0.0, 0.0, 0.0};
    for (auto& e : f.eta) e = Eigen::VectorXd::Zero(k);
    return out;
  }
  // The body momenta alone (reduced_from_rigid would also convert the attitude and copy the
  // joints: this runs at every control update).
  Eigen::Vector3d p_B, l_B;
  body_momenta(terms, {s.v_B, s.w_B}, s.dq, p_B, l_B);

  const Eigen::Matrix3d& R = s.R_WB;
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d& w = s.w_B;
  const Eigen::Vector3d w_e3 = w.cross(e3);
  f.c[0] = s.p_WB + R * terms.Delta_B / m;
  f.c[1] = R * p_B / m;
  f.c[2] = x.thrust * R * e3 / m - g * e3;
  f.c[3] = (x.thrust_dot * R * e3 + x.thrust * R * w_e3) / m;
  f.c[4] = thrust_vector_second_derivative(R, w, x.dw_B, x.thrust, x.thrust_dot, x.thrust_ddot) / m;

  const double yaw = yaw_reference + std::remainder(rpy[2] - yaw_reference, 2.0 * M_PI);
  f.yaw = {yaw, body_rate_to_euler_rate(rpy, w)[2], euler_acceleration(rpy, w, x.dw_B)[2]};
  f.eta = {s.q, s.dq, x.ddq};
  return out;
}

}  // namespace amflat
