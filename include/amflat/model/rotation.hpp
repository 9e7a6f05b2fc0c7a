// Rotations: roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)), skew matrices, Euler-rate maps.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace amflat {

// S(w) with S(w) b = w x b.
template <class S>
Eigen::Matrix<S, 3, 3> skew(const Eigen::Matrix<S, 3, 1>& w) {
  Eigen::Matrix<S, 3, 3> m;
  m << S(0), -w.z(), w.y(), w.z(), S(0), -w.x(), -w.y(), w.x(), S(0);
  return m;
}

// R_parent_child = Rz(rpy[2]) Ry(rpy[1]) Rx(rpy[0]).
Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy);

// Inverse of rotation_from_rpy with pitch in [-pi/2, pi/2]; at |pitch| = pi/2 roll is set to 0.
Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R);
// rpy_from_rotation(R)[2] without the roll and pitch (the tracking errors need only the yaw).
double yaw_from_rotation(const Eigen::Matrix3d& R);

// The total tilt's cosine, z_B . e_z = (R_WB)_zz = cos(roll) cos(pitch) for R = Rz Ry Rx, and
// the tilt itself (the angle between z_B and the vertical, what tilt_max bounds).
double cos_tilt_from_rpy(const Eigen::Vector3d& rpy);
double tilt_from_cos(double cos_tilt);  // acos, clamped against rounding beyond [-1, 1]
inline double tilt_from_rpy(const Eigen::Vector3d& rpy) { return tilt_from_cos(cos_tilt_from_rpy(rpy)); }

// The paper's Xi(xi) (eq. rollpitchyaw_eq): omega_B = Xi(rpy) * d(rpy)/dt.
Eigen::Matrix3d euler_rate_to_body_rate(const Eigen::Vector3d& rpy);

// Xi^{-1}: d(rpy)/dt from omega_B. Singular at |pitch| = pi/2 (checked by the caller).
// Templated so that Taylor jets carry it to the Euler-angle accelerations.
template <class S>
Eigen::Matrix<S, 3, 1> body_rate_to_euler_rate(const Eigen::Matrix<S, 3, 1>& rpy, const Eigen::Matrix<S, 3, 1>& w) {
  using std::cos;
  using std::sin;
  const S sr = sin(rpy[0]), cr = cos(rpy[0]);
  const S sp = sin(rpy[1]), cp = cos(rpy[1]);
  const S yaw_rate = (sr * w.y() + cr * w.z()) / cp;
  return {w.x() + yaw_rate * sp, cr * w.y() - sr * w.z(), yaw_rate};
}

// d^2(rpy)/dt^2: Xi^{-1}(rpy) w_B differentiated in time, from the body rates and their rate.
Eigen::Vector3d euler_acceleration(const Eigen::Vector3d& rpy, const Eigen::Vector3d& w_B, const Eigen::Vector3d& dw_B);

}  // namespace amflat
