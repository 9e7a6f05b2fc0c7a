// Arm forward kinematics relative to the base, templated on the scalar so that the same code
// serves doubles and automatic differentiation (Eigen AutoDiff) alike.
#pragma once

#include "amflat/model/model.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cmath>

namespace amflat {

template <class S>
using Vector3 = Eigen::Matrix<S, 3, 1>;
template <class S>
using Matrix3 = Eigen::Matrix<S, 3, 3>;

// Frames 0..k of the arm expressed in the base frame B: R_B_i[i], p_B_i[i] (entries beyond k
// unused). Fixed capacity: the dynamics fill frames at every integrator stage and control
// update, and a heap allocation there costs as much as a link's kinematics.
template <class S>
struct ArmFrames {
  std::array<Matrix3<S>, kMaxArmJoints + 1> R_B_i;
  std::array<Vector3<S>, kMaxArmJoints + 1> p_B_i;
};

// Appends one link to a frame (R_prev, p_prev): frame i = frame (i-1) Rz(q + q_offset) X_JF.
// Written on columns, so that the constant X_JF costs only scalings: with c0, c1, c2 the
// columns of R_prev, R_prev Rz = [x, y, z] = [c0 cos + c1 sin, c1 cos - c0 sin, c2], then R_JF's
// entries mix them (for a DH joint, Rx(alpha) mixes only the last two).
template <class S, class RotationPrev, class PositionPrev>
void append_link(const RotationPrev& R_prev, const PositionPrev& p_prev, const ArmJoint& joint, const S& q,
                 Matrix3<S>& R, Vector3<S>& p) {
  using std::cos;
  using std::sin;
  const S angle = q + S(joint.q_offset);
  const S ct = cos(angle), st = sin(angle);
  const Vector3<S> x = R_prev.col(0) * ct + R_prev.col(1) * st;
  const Vector3<S> y = R_prev.col(1) * ct - R_prev.col(0) * st;
  const Vector3<S> z = R_prev.col(2).template cast<S>();
  const Eigen::Matrix3d& F = joint.R_JF;
  const Eigen::Vector3d& t = joint.p_JF;
  if (joint.dh_form) {
    p = p_prev.template cast<S>() + x * t.x() + z * t.z();
    R.col(0) = x;
    R.col(1) = y * F(1, 1) + z * F(2, 1);
    R.col(2) = z * F(2, 2) + y * F(1, 2);
    return;
  }
  p = p_prev.template cast<S>() + x * t.x() + y * t.y() + z * t.z();
  for (int c = 0; c < 3; ++c) R.col(c) = x * F(0, c) + y * F(1, c) + z * F(2, c);
}

// Pose of frame i in frame i-1 for joint angle q.
template <class S>
void joint_transform(const ArmJoint& joint, const S& q, Matrix3<S>& R, Vector3<S>& p) {
  append_link<S>(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), joint, q, R, p);
}

// q: the joint angles, any vector of S (k entries).
template <class S, class JointVector>
void arm_frames(const Model& model, const JointVector& q, ArmFrames<S>& frames) {
  const int k = model.dof();
  frames.R_B_i[0] = model.R_B0.template cast<S>();
  frames.p_B_i[0] = model.p_B0.template cast<S>();
  for (int i = 1; i <= k; ++i) {
    if (i == 1)  // the mount is a constant: plain-number products are cheaper for jets
      append_link<S>(model.R_B0, model.p_B0, model.joints[0], q[0], frames.R_B_i[1], frames.p_B_i[1]);
    else
      append_link<S>(frames.R_B_i[i - 1], frames.p_B_i[i - 1], model.joints[i - 1], q[i - 1], frames.R_B_i[i],
                     frames.p_B_i[i]);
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
  com_B = frames.p_B_i[i] + frames.R_B_i[i] * model.bodies[i].com;
}

}  // namespace amflat
