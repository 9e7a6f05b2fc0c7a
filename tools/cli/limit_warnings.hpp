// Warnings for motions beyond the scene's limits: the commands that take motions as given
// (simulate, flatmap) still run, but tell the user, once per limit (by the LimitSet's name),
// where it is first exceeded.
#pragma once

#include "amflat/flatness/flatness_map.hpp"
#include "amflat/limits/limit_set.hpp"
#include "amflat/model/control_input.hpp"
#include "amflat/model/model.hpp"

#include <vector>

namespace amflat::cli {

class LimitWarnings {
 public:
  explicit LimitWarnings(const Model& model);
  // The input limits alone (thrust, rotors, base and joint torques).
  void check_inputs(double t, const ControlInput& u);
  // Every limit of the robot at a point of a motion.
  void check_motion(double t, const FlatnessMap& map);

 private:
  void check(double t, const LimitSample& sample, bool inputs_only);
  LimitSet limits_;
  int dof_ = 0;
  std::vector<bool> warned_;
};

}  // namespace amflat::cli
