// Spatial (6D) vector algebra after Featherstone, "Rigid Body Dynamics Algorithms" (2008).
// Internal to the rigid-body model. Spatial vectors are [angular; linear].
#pragma once

#include "amflat/model/model.hpp"
#include "amflat/model/rotation.hpp"

#include <Eigen/Core>

namespace amflat::spatial {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// Pose of a child frame in its parent: R = R_parent_child, p = child origin in parent coords.
struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

// A motion vector (velocity, acceleration) from parent to child coordinates.
inline Vec6 motion_to_child(const Pose& X, const Vec6& m) {
  Vec6 out;
  out.head<3>() = X.R.transpose() * m.head<3>();
  out.tail<3>() = X.R.transpose() * (m.tail<3>() + m.head<3>().cross(X.p));
  return out;
}

// A force vector (moment; force) from child to parent coordinates.
inline Vec6 force_to_parent(const Pose& X, const Vec6& f) {
  Vec6 out;
  out.tail<3>() = X.R * f.tail<3>();
  out.head<3>() = X.R * f.head<3>() + X.p.cross(out.tail<3>());
  return out;
}

// v x m for motion vectors.
inline Vec6 cross_motion(const Vec6& v, const Vec6& m) {
  Vec6 out;
  out.head<3>() = v.head<3>().cross(m.head<3>());
  out.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return out;
}

// v x* f for force vectors.
inline Vec6 cross_force(const Vec6& v, const Vec6& f) {
  Vec6 out;
  out.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  out.tail<3>() = v.head<3>().cross(f.tail<3>());
  return out;
}

// A body given in a child frame, expressed in the parent frame.
inline RigidBodyInertia to_parent(const Pose& X, const RigidBodyInertia& body) {
  return {body.mass, X.R * body.com + X.p, X.R * body.inertia_com * X.R.transpose()};
}

// The rotational inertia about the frame origin of a body given in that frame (parallel axes):
// the spatial inertia's top-left block.
inline Eigen::Matrix3d inertia_about_origin(const RigidBodyInertia& body, const Eigen::Matrix3d& c) {
  return body.inertia_com + body.mass * c * c.transpose();
}

// Spatial inertia about the frame origin of a body given in that frame.
inline Mat6 spatial_inertia(const RigidBodyInertia& body) {
  const Eigen::Matrix3d c = skew<double>(body.com);
  Mat6 I;
  I.topLeftCorner<3, 3>() = inertia_about_origin(body, c);
  I.topRightCorner<3, 3>() = body.mass * c;
  I.bottomLeftCorner<3, 3>() = body.mass * c.transpose();
  I.bottomRightCorner<3, 3>() = body.mass * Eigen::Matrix3d::Identity();
  return I;
}

// Its column 2 alone, the same numbers: the momentum of a unit rotation about z (the
// composite-rigid-body algorithm needs only that, per joint and integrator stage).
inline Vec6 spatial_inertia_z_column(const RigidBodyInertia& body) {
  const Eigen::Matrix3d c = skew<double>(body.com);
  Vec6 column;
  column.head<3>() = inertia_about_origin(body, c).col(2);
  column.tail<3>() = body.mass * c.row(2).transpose();  // (m c^T)'s column 2
  return column;
}

}  // namespace amflat::spatial
