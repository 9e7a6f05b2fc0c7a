// Frame conventions of the exports. amflat's world W is z up; the exports read it as ENU
// (x east, y north, z up, REP 103) and the base frame B as FLU (x forward, y left, z up).
// PX4's local frame is NED (x north, y east, z down) with an FRD body frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace amflat::exports {

// A vector of W (ENU) in NED: (x, y, z) -> (y, x, -z). The map is its own inverse. (+ 0.0
// writes a hover's zero as 0, not -0.)
inline Eigen::Vector3d ned_from_enu(const Eigen::Vector3d& x_W) { return {x_W.y(), x_W.x(), -x_W.z() + 0.0}; }

// An angle in (-pi, pi].
double wrap_angle(double angle);

// The heading of the FRD body in NED, from the ZYX yaw of R_WB (FLU in ENU): pi/2 - yaw, in
// (-pi, pi]. Exact: R_NED_FRD = T R_WB F with T the swap above and F = diag(1, -1, -1), whose
// ZYX yaw is atan2(R_00, R_10).
double yaw_ned_from_enu(double yaw_W);

// PX4's yawspeed: the angular velocity about the NED z axis (down), -(R_WB w_B)_z. It differs
// from d(yaw)/dt by roll_dot sin(pitch).
double yawspeed_ned(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& w_B);

// R_WB as a unit quaternion on the same hemisphere as `previous` (q and -q are one rotation:
// a sign flip between samples would read as a full turn to an interpolating consumer); the
// first one of a sequence with w >= 0 (pass the identity).
Eigen::Quaterniond continuous_quaternion(const Eigen::Matrix3d& R_WB, const Eigen::Quaterniond& previous);

}  // namespace amflat::exports
