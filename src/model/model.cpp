#include "amflat/model/model.hpp"

#include "amflat/model/kinematics.hpp"
#include "amflat/model/rotation.hpp"
#include "spatial.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace amflat {

ArmJoint joint_from_dh(const DhParameters& dh) {
  ArmJoint joint;
  joint.q_offset = dh.theta;
  const double ca = std::cos(dh.alpha), sa = std::sin(dh.alpha);
  joint.R_JF << 1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca;
  joint.p_JF = Eigen::Vector3d(dh.a, 0.0, dh.d);
  joint.dh_form = true;
  return joint;
}

ArmJoint joint_from_placement(const Eigen::Matrix3d& R_JF, const Eigen::Vector3d& p_JF) {
  ArmJoint joint;
  joint.R_JF = R_JF;
  joint.p_JF = p_JF;
  return joint;
}

// hypot(|p_x|, p_z) when p_y = 0: the DH links' hypot(a, d), to the bit.
double link_length(const ArmJoint& joint) {
  const Eigen::Vector3d& p = joint.p_JF;
  return std::hypot(std::hypot(p.x(), p.y()), p.z());
}

double Model::total_mass() const {
  double m = 0.0;
  for (const auto& body : bodies) m += body.mass;
  return m;
}

Model make_model(const Scene& scene) {
  const RobotDescription& robot = scene.robot;
  if (robot.dof() > kMaxArmJoints)
    throw std::invalid_argument("the arm has " + std::to_string(robot.dof()) + " links; at most " +
                                std::to_string(kMaxArmJoints) + " are supported");
  Model model;
  model.gravity = scene.gravity;
  model.R_B0 = robot.arm.R_B0 ? *robot.arm.R_B0 : rotation_from_rpy(robot.arm.mount.rpy);
  model.p_B0 = robot.arm.mount.xyz;
  model.payload_offset_k = robot.payload_offset_k;
  model.limits = robot.limits;
  model.rotors = robot.rotors;
  model.base_collision = robot.base.collision;
  model.base_shapes = robot.base.shapes;

  RigidBodyInertia base;
  base.mass = robot.base.mass;
  base.inertia_com = robot.base.inertia_B;
  model.bare_bodies.push_back(base);
  for (const LinkDescription& link : robot.arm.links) {
    ArmJoint joint = link.placement ? joint_from_placement(link.placement->R_JF, link.placement->p_JF)
                                    : joint_from_dh(link.dh);
    joint.limits = link.limits;
    joint.capsule_radius = link.radius;
    joint.shapes = link.shapes;
    model.joints.push_back(joint);
    model.bare_bodies.push_back({link.mass, link.com_i, link.inertia_i});
  }
  set_payload_mass(model, scene.task.payload);
  return model;
}

void set_payload_mass(Model& model, double payload_mass) {
  if (!(payload_mass >= 0.0)) throw std::invalid_argument("payload mass must be >= 0");
  model.payload_mass = payload_mass;
  model.bodies = model.bare_bodies;
  RigidBodyInertia payload;
  payload.mass = payload_mass;
  payload.com = model.payload_offset_k;
  RigidBodyInertia& carrier = model.bodies.back();  // link k, or the base when k = 0
  carrier = combine(carrier, payload);

  model.joint_frame_bodies.resize(model.bodies.size());
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    JointFrameBody& b = model.joint_frame_bodies[i];
    spatial::Pose F;  // frame i in J_i: the joint at q = 0
    if (i > 0) joint_transform<double>(model.joints[i - 1], 0.0, F.R, F.p);
    b.R_JF = F.R;
    b.p_JF = F.p;
    b.body = i > 0 ? spatial::to_parent(F, model.bodies[i]) : model.bodies[0];
    b.spatial_inertia = spatial::spatial_inertia(b.body);
  }
}

}  // namespace amflat
