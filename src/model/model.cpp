#include "amflat/model/model.hpp"

#include "amflat/model/kinematics.hpp"
#include "amflat/model/rotation.hpp"
#include "spatial.hpp"

#include <stdexcept>
#include <string>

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
  model.R_B0 = rotation_from_rpy(robot.arm.mount.rpy);
  model.p_B0 = robot.arm.mount.xyz;
  model.payload_offset_k = robot.payload_offset_k;
  model.limits = robot.limits;
  model.rotors = robot.rotors;

  RigidBodyInertia base;
  base.mass = robot.base.mass;
  base.inertia_com = robot.base.inertia_B;
  model.bare_bodies.push_back(base);
  for (const LinkDescription& link : robot.arm.links) {
    model.joints.push_back({link.dh, link.limits, link.radius});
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
    spatial::Pose F;  // frame i in J_i: DH at q = 0
    if (i > 0) dh_transform<double>(model.joints[i - 1].dh, 0.0, F.R, F.p);
    b.R_JF = F.R;
    b.p_JF = F.p;
    b.body = i > 0 ? spatial::to_parent(F, model.bodies[i]) : model.bodies[0];
    b.spatial_inertia = spatial::spatial_inertia(b.body);
  }
}

}  // namespace amflat
