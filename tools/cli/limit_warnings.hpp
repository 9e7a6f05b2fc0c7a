// Warnings for inputs or attitudes beyond the scene's actuator limits: the commands that
// take motions as given (simulate, flatmap) still run, but tell the user, once per kind,
// where it first happens.
#pragma once

#include "amflat/model/control_input.hpp"
#include "amflat/model/model.hpp"

namespace amflat::cli {

class LimitWarnings {
 public:
  explicit LimitWarnings(const Model& model) : model_(model) {}
  void check_inputs(double t, const ControlInput& u);
  void check_tilt(double t, double roll, double pitch);  // rad

 private:
  const Model& model_;
  bool thrust_ = false, base_ = false, joint_ = false, tilt_ = false;
};

}  // namespace amflat::cli
