#include "amflat/flatness/inverse_map.hpp"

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

  const Eigen::Vector3d rpy = rpy_from_rotation(R);
  f.yaw = {rpy[2], body_rate_to_euler_rate(rpy, w)[2], euler_acceleration(rpy, w, x.dw_B)[2]};
  f.eta = {s.q, s.dq, x.ddq};
  return f;
}

}  // namespace amflat
