// The rotor layout's linear map from rotor thrusts to the base wrench, the one definition
// every stage uses (scene validation, the actuation model, files and reports).
#pragma once

#include "amflat/scene/scene.hpp"

#include <Eigen/Core>

#include <vector>

namespace amflat {

// A (4 x n): w = (T, tau_x, tau_y, tau_z) in B = A f. Column i is (1, y_i, -x_i, s_i c_i):
// the thrust f_i along +z_B at p_i gives the moment p_i x (0, 0, f_i), and the drag twists
// the base against the propeller (s_i = +1 for cw, -1 for ccw).
Eigen::Matrix<double, 4, Eigen::Dynamic> rotor_allocation_matrix(const std::vector<RotorDescription>& rotors);

// The wrench w = (T, tau_x, tau_y, tau_z) in B that A maps rotor thrusts to.
inline Eigen::Vector4d base_wrench(double thrust, const Eigen::Vector3d& tau_B) {
  return {thrust, tau_B[0], tau_B[1], tau_B[2]};
}

// The box around the reachable wrenches: the sum of the thrust ranges, and per torque axis
// the largest |tau_a| any thrusts within the ranges give (outer bounds, not the limit).
struct RotorWrenchExtents {
  double thrust_min = 0.0, thrust_max = 0.0;                   // N
  Eigen::Vector3d base_torque_max = Eigen::Vector3d::Zero();   // N m
};
RotorWrenchExtents rotor_wrench_extents(const std::vector<RotorDescription>& rotors);

}  // namespace amflat
