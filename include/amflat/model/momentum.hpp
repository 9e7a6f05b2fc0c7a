// Body Jacobians and the generalized momentum M(eta) x_dot, templated on the scalar so that
// doubles, automatic differentiation and Taylor jets in time share one implementation.
#pragma once

#include "amflat/model/kinematics.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rotation.hpp"

#include <Eigen/Core>

namespace amflat {

// Body i's CoM velocity in B is A_i x_dot = sdot_B - r_i x omega_B + J_r,i eta_dot and its
// angular velocity B_i x_dot = omega_B + J_w,i eta_dot (joint j turns about z_{j-1} through
// o_{j-1}); K = 1/2 sum_i m_i |A_i x_dot|^2 + (B_i x_dot)^T I_i (B_i x_dot) = 1/2 x_dot^T M x_dot.
// Fixed capacity: the controller forms them for every body at every update.
template <class S>
struct BodyJacobians {
  Eigen::Matrix<S, 3, Eigen::Dynamic, 0, 3, 6 + kMaxArmJoints> A, B;
  Vector3<S> com_B;
  Matrix3<S> inertia_B;  // about the CoM, base axes
};

template <class S>
void body_jacobians(const Model& model, const ArmFrames<S>& frames, int i, BodyJacobians<S>& out) {
  const int n = 6 + model.dof();
  Matrix3<S> R_B_body;
  body_pose_in_base<S>(model, frames, i, R_B_body, out.com_B);
  out.A.setZero(3, n);
  out.B.setZero(3, n);
  out.A.template leftCols<3>().setIdentity();
  out.A.template block<3, 3>(0, 3) = -skew<S>(out.com_B);
  out.B.template block<3, 3>(0, 3).setIdentity();
  for (int j = 1; j <= i; ++j) {
    const Vector3<S> z = frames.R_B_i[j - 1].col(2);
    out.A.col(5 + j) = z.cross(out.com_B - frames.p_B_i[j - 1]);
    out.B.col(5 + j) = z;
  }
  out.inertia_B = R_B_body * model.bodies[i].inertia_com.template cast<S>() * R_B_body.transpose();
}

// Velocity of body i in B: its CoM velocity v = A_i x_dot and angular velocity w = B_i x_dot,
// from the arm frames, without forming the Jacobians.
// x_dot: any vector of S (6 + k entries).
template <class S, class VelocityVector>
void body_velocity(const ArmFrames<S>& frames, int i, const Vector3<S>& com_B, const VelocityVector& x_dot,
                   Vector3<S>& v, Vector3<S>& w) {
  const Vector3<S> omega = x_dot.template segment<3>(3);
  v = x_dot.template head<3>() - com_B.cross(omega);
  w = omega;
  for (int j = 1; j <= i; ++j) {
    const Vector3<S> z = frames.R_B_i[j - 1].col(2);
    v += z.cross(com_B - frames.p_B_i[j - 1]) * x_dot[5 + j];
    w += z * x_dot[5 + j];
  }
}

// Momentum of one body in B from its CoM velocity v and angular velocity w: linear m v and
// angular I_B w about its CoM (I_B = R_B_body I R_B_body^T).
template <class S>
void body_momentum(const RigidBodyInertia& body, const Matrix3<S>& R_B_body, const Vector3<S>& v,
                   const Vector3<S>& w, Vector3<S>& linear, Vector3<S>& angular_about_com) {
  linear = v * body.mass;
  angular_about_com = R_B_body * (body.inertia_com * (R_B_body.transpose() * w));
}

// Generalized momentum h = M(eta) x_dot = sum_i A_i^T m_i v_i + B_i^T I_i w_i, body by body;
// `base_only` stops after the body momenta [p; l] (the first six entries).
// Fixed capacity: this runs per jet direction at every control update.
template <class S>
using GeneralizedVector = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, 6 + kMaxArmJoints, 1>;

template <class S, class VelocityVector>
GeneralizedVector<S> generalized_momentum(const Model& model, const ArmFrames<S>& frames, const VelocityVector& x_dot,
                                          bool base_only = false) {
  const int k = model.dof();
  GeneralizedVector<S> h = GeneralizedVector<S>::Zero(base_only ? 6 : 6 + k);
  Matrix3<S> R_B_body;
  Vector3<S> com_B, v, w, linear, angular;
  for (int i = 0; i <= k; ++i) {
    body_pose_in_base<S>(model, frames, i, R_B_body, com_B);
    body_velocity<S>(frames, i, com_B, x_dot, v, w);
    body_momentum<S>(model.bodies[i], R_B_body, v, w, linear, angular);
    h.template head<3>() += linear;
    h.template segment<3>(3) += com_B.cross(linear) + angular;
    if (base_only) continue;
    for (int j = 1; j <= i; ++j) {
      const Vector3<S> z = frames.R_B_i[j - 1].col(2);
      h[5 + j] += z.cross(com_B - frames.p_B_i[j - 1]).dot(linear) + z.dot(angular);
    }
  }
  return h;
}

template <class S>
GeneralizedVector<S> generalized_momentum(const Model& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& eta,
                                          const Eigen::Matrix<S, Eigen::Dynamic, 1>& x_dot) {
  ArmFrames<S> frames;
  arm_frames<S>(model, eta, frames);
  return generalized_momentum<S>(model, frames, x_dot);
}

}  // namespace amflat
