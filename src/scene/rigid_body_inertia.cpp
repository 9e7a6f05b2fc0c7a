#include "amflat/scene/rigid_body_inertia.hpp"

namespace amflat {

RigidBodyInertia combine(const RigidBodyInertia& a, const RigidBodyInertia& b) {
  RigidBodyInertia sum;
  sum.mass = a.mass + b.mass;
  if (sum.mass <= 0.0) return sum;
  sum.com = (a.mass * a.com + b.mass * b.com) / sum.mass;
  // Parallel axis: I_about_c = I_com + m (|d|^2 1 - d d^T), d = body CoM - c.
  auto shifted = [&](const RigidBodyInertia& body) -> Eigen::Matrix3d {
    const Eigen::Vector3d d = body.com - sum.com;
    return body.inertia_com + body.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  };
  sum.inertia_com = shifted(a) + shifted(b);
  return sum;
}

}  // namespace amflat
