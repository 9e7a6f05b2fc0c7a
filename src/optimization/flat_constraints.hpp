// The bounded quantities of a flat trajectory at one instant (internal): what the NLP
// constrains at its collocation points and the fine check evaluates along the whole
// trajectory, from one definition.
//
// Rows: thrust, roll, pitch, tau_x, tau_y, tau_z, tau1..tauk, q1..qk, dq1..dqk, x, y, z
// (the base origin).
#pragma once

#include "amflat/flatness/flatness_map.hpp"
#include "amflat/model/model.hpp"
#include "amflat/scene/scene.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace amflat::detail {

int constraint_rows(int dof);
std::vector<std::string> constraint_names(int dof);

struct ConstraintBounds {
  Eigen::VectorXd lower, upper;
};
// The limits with the actuator reserve taken off the thrust range and the torque limits.
ConstraintBounds constraint_bounds(const Scene& scene, double actuator_reserve);

// Values of the rows from the flatness map, and (when given) their Jacobian with respect to
// the flat outputs. Returns false at a singularity of the map (values then unusable).
bool constraint_values(const Model& model, const FlatOutputs& sigma, Eigen::VectorXd& values,
                       Eigen::MatrixXd* jacobian_sigma = nullptr);

}  // namespace amflat::detail
