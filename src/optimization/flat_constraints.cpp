#include "flat_constraints.hpp"

#include "amflat/optimization/trajectory_optimizer.hpp"

namespace amflat::detail {

int constraint_rows(int dof) { return 9 + 3 * dof; }

std::vector<std::string> constraint_names(int dof) {
  std::vector<std::string> names = {"thrust", "roll", "pitch", "tau_x", "tau_y", "tau_z"};
  for (const char* prefix : {"tau", "q", "dq"})
    for (int i = 1; i <= dof; ++i) names.push_back(prefix + std::to_string(i));
  for (const char* axis : {"x", "y", "z"}) names.push_back(axis);
  return names;
}

ConstraintBounds constraint_bounds(const Scene& scene, double reserve) {
  const RobotDescription& robot = scene.robot;
  const int k = robot.dof();
  const ReservedActuatorBounds actuators = reserved_actuator_bounds(scene, reserve);
  ConstraintBounds b;
  b.lower.resize(constraint_rows(k));
  b.upper.resize(constraint_rows(k));
  b.lower[0] = actuators.thrust_min;
  b.upper[0] = actuators.thrust_max;
  b.lower.segment(1, 2).setConstant(-robot.limits.tilt_max);
  b.upper.segment(1, 2).setConstant(robot.limits.tilt_max);
  b.upper.segment(3, 3) = actuators.base_torque_max;
  b.lower.segment(3, 3) = -b.upper.segment(3, 3);
  for (int i = 0; i < k; ++i) {
    const JointLimits& l = robot.arm.links[i].limits;
    b.upper[6 + i] = actuators.joint_torque_max[i];
    b.lower[6 + i] = -b.upper[6 + i];
    b.lower[6 + k + i] = l.q_min;
    b.upper[6 + k + i] = l.q_max;
    b.upper[6 + 2 * k + i] = l.dq_max;
    b.lower[6 + 2 * k + i] = -l.dq_max;
  }
  b.lower.tail(3) = scene.world.bounds_min;
  b.upper.tail(3) = scene.world.bounds_max;
  return b;
}

}  // namespace amflat::detail

namespace amflat {

ReservedActuatorBounds reserved_actuator_bounds(const Scene& scene, double reserve) {
  const ActuatorLimits& limits = scene.robot.limits;
  ReservedActuatorBounds b;
  const double range = limits.thrust_max - limits.thrust_min;
  b.thrust_min = limits.thrust_min + reserve * range;
  b.thrust_max = limits.thrust_max - reserve * range;
  b.base_torque_max = (1.0 - reserve) * limits.base_torque_max;
  b.joint_torque_max.resize(scene.robot.dof());
  for (int i = 0; i < scene.robot.dof(); ++i) b.joint_torque_max[i] = (1.0 - reserve) * scene.robot.arm.links[i].limits.tau_max;
  return b;
}

}  // namespace amflat

namespace amflat::detail {

bool constraint_values(const Model& model, const FlatOutputs& sigma, Eigen::VectorXd& values,
                       Eigen::MatrixXd* jacobian_sigma) {
  const int k = model.dof();
  values.resize(constraint_rows(k));
  FlatnessJacobian with;
  if (jacobian_sigma) with = flatness_map_with_jacobian(model, sigma);
  else with.value = flatness_map(model, sigma);
  const FlatnessMap& m = with.value;
  if (m.singularity != Singularity::None) return false;
  values << m.thrust, m.rpy[0], m.rpy[1], m.tau_B, m.tau_joints, sigma.eta[0], sigma.eta[1], m.p_WB;
  if (jacobian_sigma) {
    using J = FlatnessJacobian;
    Eigen::MatrixXd& D = *jacobian_sigma;
    D.setZero(constraint_rows(k), flat_output_count(k));
    D.row(0) = with.jacobian.row(J::kThrust);
    D.middleRows(1, 2) = with.jacobian.middleRows(J::kRollPitchYaw, 2);
    D.middleRows(3, 3) = with.jacobian.middleRows(J::kBaseTorque, 3);
    D.middleRows(6, k) = with.jacobian.middleRows(J::kJointTorque, k);
    for (int i = 0; i < k; ++i) {
      D(6 + k + i, 18 + i) = 1.0;          // eta
      D(6 + 2 * k + i, 18 + k + i) = 1.0;  // deta
    }
    D.bottomRows(3) = with.jacobian.middleRows(J::kPosition, 3);
  }
  return true;
}

}  // namespace amflat::detail
