// Arm forward kinematics relative to the base, templated on the scalar so that the same code
// serves doubles and automatic differentiation (Eigen AutoDiff) alike.
#pragma once

#include "amflat/model/model.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <vector>

namespace amflat {

template <class S>
using Vector3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Matrix3 = Eigen::Matrix<S, 3, 3>;

// Frames 0..k of the arm expressed in the base frame B: R_B_i[i], p_B_i[i].
template <class S>
struct ArmFrames {
  std::vector<Matrix3<S>> R_B_i;
  std::vector<Vector3<S>> p_B_i;
};

// Pose of DH frame i in frame i-1 for joint angle q:
// T_{i-1,i} = Rz(q + theta) Tz(d) Tx(a) Rx(alpha).
template <class S>
void dh_transform(const DhParameters& dh, const S& q, Matrix3<S>& R, Vector3<S>& p) {
  using std::cos;
  using std::sin;
  const S angle = q + S(dh.theta);
  const S ct = cos(angle), st = sin(angle);
  const double ca = std::cos(dh.alpha), sa = std::sin(dh.alpha);
  R << ct, -st * ca, st * sa,  //
      st, ct * ca, -ct * sa,   //
      S(0), S(sa), S(ca);
  p << S(dh.a) * ct, S(dh.a) * st, S(dh.d);
}

template <class S>
void arm_frames(const Model& model, const Eigen::Matrix<S, Eigen::Dynamic, 1>& q, ArmFrames<S>& frames) {
  const int k = model.dof();
  frames.R_B_i.resize(k + 1);
  frames.p_B_i.resize(k + 1);
  frames.R_B_i[0] = model.R_B0.template cast<S>();
  frames.p_B_i[0] = model.p_B0.template cast<S>();
  Matrix3<S> R;
  Vector3<S> p;
  for (int i = 1; i <= k; ++i) {
    dh_transform<S>(model.joints[i - 1].dh, q[i - 1], R, p);
    frames.p_B_i[i] = frames.p_B_i[i - 1] + frames.R_B_i[i - 1] * p;
    frames.R_B_i[i] = frames.R_B_i[i - 1] * R;
  }
}

// Position in B of the CoM of body i (0 = base) and its rotation R_B_body.
template <class S>
void body_pose_in_base(const Model& model, const ArmFrames<S>& frames, int i, Matrix3<S>& R_B_body,
                       Vector3<S>& com_B) {
  if (i == 0) {
    R_B_body.setIdentity();
    com_B = model.bodies[0].com.template cast<S>();
    return;
  }
  R_B_body = frames.R_B_i[i];
  com_B = frames.p_B_i[i] + frames.R_B_i[i] * model.bodies[i].com.template cast<S>();
}

}  // namespace amflat
