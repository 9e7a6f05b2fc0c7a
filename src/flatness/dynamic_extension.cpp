#include "amflat/flatness/dynamic_extension.hpp"

#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/model/state_conversion.hpp"

#include <Eigen/SVD>

#include <limits>

namespace amflat {

ExtendedInputVector extended_input_vector(Eigen::Ref<const Eigen::VectorXd> tau_joints, double thrust_ddot,
                                          const Eigen::Vector3d& tau_B) {
  ExtendedInputVector u(4 + tau_joints.size());
  u << tau_joints, thrust_ddot, tau_B;
  return u;
}

Eigen::Vector3d thrust_vector_second_derivative(const Eigen::Matrix3d& R, const Eigen::Vector3d& w,
                                                const Eigen::Vector3d& dw, double T, double T_dot, double T_ddot) {
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d w_e3 = w.cross(e3);
  return T_ddot * R * e3 + 2.0 * T_dot * R * w_e3 + T * R * (w.cross(w_e3) + dw.cross(e3));
}

DynamicExtension dynamic_extension(const Model& model, const RigidBodyState& s, double T, double T_dot) {
  ReducedTerms terms;
  compute_reduced_terms(model, s.q, terms);
  return dynamic_extension(model, terms, s, T, T_dot);
}

DynamicExtension dynamic_extension(const Model& model, const ReducedTerms& terms, const RigidBodyState& s, double T,
                                   double T_dot) {
  const int k = model.dof(), n = 6 + k;
  DynamicExtension out;
  out.f_v = Eigen::VectorXd::Zero(4 + k);
  out.G_v = Eigen::MatrixXd::Zero(4 + k, 4 + k);
  const Eigen::Vector3d rpy = rpy_from_rotation(s.R_WB);
  out.singularity =
      classify_singularity(s.R_WB.col(2), rpy[2], T, model.total_mass() * model.gravity);
  if (out.singularity.kind != Singularity::None) return out;

  // Accelerations with the thrust (a state now) and no moments; the moments act through
  // M^{-1}'s columns 3.. (base moments, then joint torques).
  ControlInput thrust_only;
  thrust_only.thrust = T;
  thrust_only.tau_joints = Eigen::VectorXd::Zero(k);
  const Eigen::Vector3d gamma = s.R_WB.row(2).transpose();
  const auto x_ddot0 =
      momentum_rates(model, terms, gamma, {s.v_B, s.w_B}, s.q, s.dq, thrust_only).x_ddot;
  // d x_ddot / d [tau_L, T_ddot, tau_B]: the columns of M^{-1} for the joint torques and the
  // base moments, one solve each (T_ddot does not reach the accelerations).
  // Fixed capacity: this runs at every control update.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6 + kMaxArmJoints, 4 + kMaxArmJoints> B =
      Eigen::MatrixXd::Zero(n, 4 + k);
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6 + kMaxArmJoints, 1> unit_force = Eigen::VectorXd::Zero(n);
  for (int c = 0; c < 4 + k; ++c) {
    if (c == k) continue;
    const int force = c < k ? 6 + c : 3 + (c - k - 1);  // tau_L,c, or the base moment c - k - 1
    unit_force[force] = 1.0;
    B.col(c) = terms.M_ldlt.solve(unit_force);
    unit_force[force] = 0.0;
  }
  const Eigen::Vector3d dw0 = x_ddot0.segment<3>(3);
  const Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 4 + kMaxArmJoints> dw_du = B.middleRows<3>(3);

  // p_e^(3): its drift with T_ddot = 0 and w_dot = dw0; w_dot x e3 = -S(e3) w_dot.
  const Eigen::Matrix3d& R = s.R_WB;
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d& w = s.w_B;
  const Eigen::Matrix3d T_R_skew_e3 = T * R * skew<double>(e3);
  out.f_v.head<3>() = thrust_vector_second_derivative(R, w, dw0, T, T_dot, 0.0);
  out.G_v.topRows<3>() = -T_R_skew_e3 * dw_du;
  out.G_v.block<3, 1>(0, k) = R * e3;

  // yaw^(2) = d/dt [Xi^{-1}(rpy) w]_z, affine in w_dot with weights [Xi^{-1}]_z.
  out.f_v[3] = euler_acceleration(rpy, w, dw0)[2];
  Eigen::RowVector3d yaw_weights;
  for (int i = 0; i < 3; ++i) yaw_weights[i] = body_rate_to_euler_rate(rpy, Eigen::Vector3d::Unit(i).eval())[2];
  out.G_v.row(3) = yaw_weights * dw_du;

  // eta^(2) straight from the shape dynamics.
  out.f_v.tail(k) = x_ddot0.tail(k);
  out.G_v.bottomRows(k) = B.bottomRows(k);

  return out;
}

Conditioning conditioning(const Eigen::MatrixXd& G_v) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(G_v);
  const Eigen::VectorXd& sv = svd.singularValues();
  Conditioning c;
  c.rank = static_cast<int>((sv.array() > 1e-12 * sv[0]).count());
  c.condition_number = sv[sv.size() - 1] > 0.0 ? sv[0] / sv[sv.size() - 1] : std::numeric_limits<double>::infinity();
  return c;
}

}  // namespace amflat
