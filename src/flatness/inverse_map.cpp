#include "amflat/flatness/inverse_map.hpp"

#include "amflat/math/jet.hpp"
#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/model/state_conversion.hpp"

namespace amflat {

FlatOutputs inverse_flatness_map(const Model& model, const ExtendedState& x) {
  const RigidBodyState& s = x.state;
  const double m = model.total_mass(), g = model.gravity;
  ReducedTerms terms;
  compute_reduced_terms(model, s.q, terms);
  const ReducedState reduced = reduced_from_rigid(terms, s);

  const Eigen::Matrix3d& R = s.R_WB;
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d& w = s.w_B;
  const Eigen::Vector3d w_e3 = w.cross(e3);
  FlatOutputs f;
  f.c[0] = s.p_WB + R * terms.Delta_B / m;
  f.c[1] = R * reduced.p_B / m;
  f.c[2] = x.thrust * R * e3 / m - g * e3;
  f.c[3] = (x.thrust_dot * R * e3 + x.thrust * R * w_e3) / m;
  f.c[4] = (x.thrust_ddot * R * e3 + 2.0 * x.thrust_dot * R * w_e3 +
            x.thrust * R * (w.cross(w_e3) + x.dw_B.cross(e3))) / m;

  // Yaw rate and acceleration: Xi^{-1} omega carried through a first-order jet.
  using J1 = Jet<double, 1>;
  const Eigen::Vector3d rpy = rpy_from_rotation(R);
  const Eigen::Vector3d rpy_dot = body_rate_to_euler_rate(rpy, w);
  Eigen::Matrix<J1, 3, 1> rpy_jet, w_jet;
  for (int i = 0; i < 3; ++i) {
    rpy_jet[i] = J1::from_derivatives(rpy[i], rpy_dot[i]);
    w_jet[i] = J1::from_derivatives(w[i], x.dw_B[i]);
  }
  const J1 yaw_rate = body_rate_to_euler_rate(rpy_jet, w_jet)[2];
  f.yaw = {rpy[2], yaw_rate.derivative(0), yaw_rate.derivative(1)};
  f.eta = {s.q, s.dq, x.ddq};
  return f;
}

}  // namespace amflat
