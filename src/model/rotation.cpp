#include "amflat/model/rotation.hpp"

#include "amflat/math/jet.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace amflat {

Eigen::Matrix3d rotation_from_rpy(const Eigen::Vector3d& rpy) {
  using Eigen::AngleAxisd;
  return (AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) * AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
          AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double cos_tilt_from_rpy(const Eigen::Vector3d& rpy) { return std::cos(rpy[0]) * std::cos(rpy[1]); }

double tilt_from_cos(double cos_tilt) { return std::acos(std::clamp(cos_tilt, -1.0, 1.0)); }

namespace {

// R(1,0) = cos(pitch) sin(yaw), R(0,0) = cos(pitch) cos(yaw): both vanish at gimbal lock.
bool gimbal_locked(const Eigen::Matrix3d& R) { return std::hypot(R(0, 0), R(1, 0)) < 1e-12; }

}  // namespace

double yaw_from_rotation(const Eigen::Matrix3d& R) {
  // Gimbal lock: only roll -/+ yaw is defined; it is all put into yaw.
  return gimbal_locked(R) ? std::atan2(-R(0, 1), R(1, 1)) : std::atan2(R(1, 0), R(0, 0));
}

Eigen::Vector3d rpy_from_rotation(const Eigen::Matrix3d& R) {
  // R(2,0) = -sin(pitch); R(2,1) = cos(pitch) sin(roll); R(2,2) = cos(pitch) cos(roll).
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2)));
  const double yaw = yaw_from_rotation(R);
  if (gimbal_locked(R)) return {0.0, pitch, yaw};
  // Roll from Rz(yaw)^T R = Ry Rx, whose row 1 is [0, cos(roll), -sin(roll)]: unlike
  // atan2(R21, R22) this keeps full precision close to |pitch| = pi/2.
  const double sy = std::sin(yaw), cy = std::cos(yaw);
  return {std::atan2(sy * R(0, 2) - cy * R(1, 2), cy * R(1, 1) - sy * R(0, 1)), pitch, yaw};
}

Eigen::Matrix3d euler_rate_to_body_rate(const Eigen::Vector3d& rpy) {
  const double sr = std::sin(rpy[0]), cr = std::cos(rpy[0]);
  const double sp = std::sin(rpy[1]), cp = std::cos(rpy[1]);
  Eigen::Matrix3d xi;
  xi << 1.0, 0.0, -sp,  //
      0.0, cr, sr * cp,  //
      0.0, -sr, cr * cp;
  return xi;
}

Eigen::Vector3d euler_acceleration(const Eigen::Vector3d& rpy, const Eigen::Vector3d& w_B, const Eigen::Vector3d& dw_B) {
  using J1 = Jet<double, 1>;
  const Eigen::Vector3d rpy_dot = body_rate_to_euler_rate(rpy, w_B);
  Eigen::Matrix<J1, 3, 1> rpy_jet, w_jet;
  for (int i = 0; i < 3; ++i) {
    rpy_jet[i] = J1::from_derivatives(rpy[i], rpy_dot[i]);
    w_jet[i] = J1::from_derivatives(w_B[i], dw_B[i]);
  }
  const Eigen::Matrix<J1, 3, 1> rates = body_rate_to_euler_rate(rpy_jet, w_jet);
  return {rates[0].derivative(1), rates[1].derivative(1), rates[2].derivative(1)};
}

}  // namespace amflat
