// Random robots and states for property tests: arbitrary DH geometry, masses and inertias.
#pragma once

#include "amflat/model/control_input.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/model/rotation.hpp"

#include <Eigen/Geometry>

#include <random>

namespace amflat::testing {

class RandomRobots {
 public:
  explicit RandomRobots(unsigned seed) : rng_(seed) {}

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  Eigen::Vector3d vector(double lo, double hi) { return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)}; }
  Eigen::VectorXd vector(int n, double lo, double hi) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = uniform(lo, hi);
    return v;
  }
  Eigen::Matrix3d rotation() {
    Eigen::Quaterniond q(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
    return q.normalized().toRotationMatrix();
  }
  // Inertia of a solid box of random size, turned arbitrarily: SPD and physically valid.
  Eigen::Matrix3d inertia(double mass) {
    const Eigen::Vector3d e = vector(0.02, 0.4);
    const Eigen::Vector3d d(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(),
                            e.x() * e.x() + e.y() * e.y());
    const Eigen::Matrix3d R = rotation();
    return R * (mass / 12.0 * d).asDiagonal() * R.transpose();
  }

  // A robot with k links; planar arms have all joint axes parallel (alpha = 0).
  Model model(int k, bool planar, double payload = 0.0, double gravity = 9.81) {
    Model m;
    m.gravity = gravity;
    m.R_B0 = planar ? rotation_from_rpy({M_PI / 2, 0, 0}) : rotation();
    m.p_B0 = vector(-0.1, 0.1);
    RigidBodyInertia base{uniform(1.0, 4.0), Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero()};
    base.inertia_com = inertia(base.mass);
    m.bare_bodies.push_back(base);
    for (int i = 0; i < k; ++i) {
      DhParameters dh;
      dh.a = uniform(0.05, 0.4);
      dh.alpha = planar ? 0.0 : uniform(-M_PI, M_PI);
      dh.d = planar ? 0.0 : uniform(-0.1, 0.1);
      dh.theta = planar ? 0.0 : uniform(-M_PI, M_PI);
      ArmJoint joint = joint_from_dh(dh);
      joint.limits = {-3.0, 3.0, 5.0, 10.0};
      m.joints.push_back(joint);
      RigidBodyInertia link{uniform(0.1, 0.6), vector(-0.15, 0.15), Eigen::Matrix3d::Zero()};
      link.inertia_com = inertia(link.mass);
      m.bare_bodies.push_back(link);
    }
    m.payload_offset_k = vector(-0.05, 0.05);
    m.limits = {1.0, 100.0, 0.6, Eigen::Vector3d(5, 5, 3)};
    set_payload_mass(m, payload);
    return m;
  }

  // The same with every joint placed by a random rigid transform (no DH form): the general
  // path of the kinematics.
  Model general_model(int k, double payload = 0.0) {
    Model m = model(k, false, payload);
    for (ArmJoint& joint : m.joints) {
      const ArmJoint general = joint_from_placement(rotation(), vector(-0.3, 0.3));
      joint.q_offset = 0.0;
      joint.R_JF = general.R_JF;
      joint.p_JF = general.p_JF;
      joint.dh_form = false;
    }
    set_payload_mass(m, payload);
    return m;
  }

  RigidBodyState state(int k) {
    RigidBodyState s;
    s.p_WB = vector(-2, 2);
    s.R_WB = rotation();
    s.q = vector(k, -2.5, 2.5);
    s.v_B = vector(-2, 2);
    s.w_B = vector(-3, 3);
    s.dq = vector(k, -3, 3);
    return s;
  }

  ControlInput input(int k) {
    ControlInput u;
    u.thrust = uniform(5, 60);
    u.tau_B = vector(-2, 2);
    u.tau_joints = vector(k, -3, 3);
    return u;
  }

 private:
  std::mt19937 rng_;
};

}  // namespace amflat::testing
