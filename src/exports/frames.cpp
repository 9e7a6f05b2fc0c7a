#include "amflat/exports/frames.hpp"

#include <cmath>

namespace amflat::exports {

double wrap_angle(double angle) {
  const double wrapped = std::remainder(angle, 2.0 * M_PI);  // [-pi, pi]
  return wrapped <= -M_PI ? wrapped + 2.0 * M_PI : wrapped;
}

double yaw_ned_from_enu(double yaw_W) { return wrap_angle(M_PI / 2.0 - yaw_W); }

double yawspeed_ned(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& w_B) { return -(R_WB.row(2).dot(w_B)) + 0.0; }

Eigen::Quaterniond continuous_quaternion(const Eigen::Matrix3d& R_WB, const Eigen::Quaterniond& previous) {
  Eigen::Quaterniond q(R_WB);
  q.normalize();
  if (q.coeffs().dot(previous.coeffs()) < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

}  // namespace amflat::exports
