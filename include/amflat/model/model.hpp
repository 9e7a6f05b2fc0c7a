// The robot's constant description, built once from a scene (Pinocchio's `Model`).
//
// Bodies: 0 = base (frame B, origin at the base CoM), i = 1..k = arm link i (frame i).
// Joints in one general form, that of DH and URDF alike: frame i = frame (i-1) Rz(q_i + q_offset)
// X_JF, a turn about z_{i-1} then a fixed placement (Pinocchio's revolute-z joint with its
// placement on the other side). A URDF axis other than z is turned onto z by the choice of
// frame i-1 (src/scene/urdf_reader.cpp), so that the joint axis in frame i-1 is always z.
// The payload is a point mass rigidly attached to frame k (to B when k = 0); its mass is the
// one parameter that changes during a task (grasp / release events).
#pragma once

#include "amflat/scene/rigid_body_inertia.hpp"
#include "amflat/scene/scene.hpp"

#include <Eigen/Core>

#include <vector>

namespace amflat {

// A body as the rigid-body algorithms see it (src/model/rigid_body_dynamics.cpp): body i >= 1
// in its joint frame J_i, frame i-1 turned by q_i about z_{i-1}, so that frame i = J_i F_i
// with the fixed F_i = T_{i-1,i}(0); the base (i = 0) in B.
struct JointFrameBody {
  Eigen::Matrix3d R_JF = Eigen::Matrix3d::Identity();  // F_i: frame i in J_i (identity for the base)
  Eigen::Vector3d p_JF = Eigen::Vector3d::Zero();
  RigidBodyInertia body;  // in J_i (B for the base)
  Eigen::Matrix<double, 6, 6> spatial_inertia = Eigen::Matrix<double, 6, 6>::Zero();  // about J_i's origin, [angular; linear]
};

struct ArmJoint {
  double q_offset = 0.0;                               // rad, added to q (DH theta)
  Eigen::Matrix3d R_JF = Eigen::Matrix3d::Identity();  // frame i in the turned joint frame J_i
  Eigen::Vector3d p_JF = Eigen::Vector3d::Zero();      // m
  // R_JF = Rx(angle) and p_JF.y() = 0, as for every DH joint: the kinematics then skip the
  // products with R_JF's zeros and ones (they are on the optimizer's and simulator's hot path).
  bool dh_form = false;
  JointLimits limits;
  double capsule_radius = 0.0;  // m, about the segment from origin i-1 to origin i
  // The link's real collision shapes in frame i (URDF arms), inside the capsule; empty: the
  // capsule is the link's shape.
  std::vector<PartShape> shapes;
};

// The general form of a DH joint, exactly: q_offset = theta, X_JF = Tz(d) Tx(a) Rx(alpha).
ArmJoint joint_from_dh(const DhParameters& dh);
// A joint placed by any rigid transform (R_JF orthonormal): the general form as given.
ArmJoint joint_from_placement(const Eigen::Matrix3d& R_JF, const Eigen::Vector3d& p_JF);
// |p_JF|: the length of link i's capsule axis (origin i-1 to origin i); for DH, hypot(a, d).
double link_length(const ArmJoint& joint);

struct Model {
  double gravity = 9.81;  // m/s^2, along -z_W
  Eigen::Matrix3d R_B0 = Eigen::Matrix3d::Identity();  // arm mount: frame 0 in B
  Eigen::Vector3d p_B0 = Eigen::Vector3d::Zero();      // m, origin of frame 0 in B
  std::vector<ArmJoint> joints;                         // k entries
  Eigen::Vector3d payload_offset_k = Eigen::Vector3d::Zero();  // m, in frame k (B when k = 0)
  ActuatorLimits limits;
  std::vector<RotorDescription> rotors;  // empty: the limits' boxes alone
  // The base's collision: its real shapes in B (URDF robots), or empty and then base_collision
  // centred at B; with shapes, base_collision bounds them.
  Shape base_collision;
  std::vector<PartShape> base_shapes;

  // Bodies without payload: [0] base in B, [i] link i in frame i.
  std::vector<RigidBodyInertia> bare_bodies;
  // Derived, kept in step with payload_mass by set_payload_mass: bare bodies with the payload
  // folded into body k. Algorithms read these.
  std::vector<RigidBodyInertia> bodies;
  // Derived as well, by set_payload_mass: `bodies` in the joint frames with their spatial
  // inertias, constant in q, so that the rigid-body algorithms need not redo them per call.
  std::vector<JointFrameBody> joint_frame_bodies;
  double payload_mass = 0.0;  // kg

  int dof() const { return static_cast<int>(joints.size()); }
  double total_mass() const;
};

Model make_model(const Scene& scene);

// Changes the payload mass (>= 0) and refreshes the derived `bodies` and `joint_frame_bodies`
// (call it after building or editing the rest of a Model by hand).
void set_payload_mass(Model& model, double payload_mass);

}  // namespace amflat
