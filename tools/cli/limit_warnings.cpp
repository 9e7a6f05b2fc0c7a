#include "limit_warnings.hpp"

#include <cmath>
#include <cstdio>

namespace amflat::cli {

void LimitWarnings::check_inputs(double t, const ControlInput& u) {
  const ActuatorLimits& lim = model_.limits;
  if (!thrust_ && (u.thrust < lim.thrust_min || u.thrust > lim.thrust_max)) {
    std::fprintf(stderr, "warning: t = %g s: thrust %g N is outside the limits [%g, %g] N\n", t, u.thrust,
                 lim.thrust_min, lim.thrust_max);
    thrust_ = true;
  }
  for (int a = 0; a < 3 && !base_; ++a) {
    if (std::abs(u.tau_B[a]) > lim.base_torque_max[a]) {
      std::fprintf(stderr, "warning: t = %g s: base torque tau_%c = %g N m exceeds its limit %g N m\n", t, "xyz"[a],
                   u.tau_B[a], lim.base_torque_max[a]);
      base_ = true;
    }
  }
  for (int i = 0; i < model_.dof() && !joint_; ++i) {
    if (std::abs(u.tau_joints[i]) > model_.joints[i].limits.tau_max) {
      std::fprintf(stderr, "warning: t = %g s: joint %d torque %g N m exceeds its limit %g N m\n", t, i + 1,
                   u.tau_joints[i], model_.joints[i].limits.tau_max);
      joint_ = true;
    }
  }
}

void LimitWarnings::check_tilt(double t, double roll, double pitch) {
  const double tilt = std::max(std::abs(roll), std::abs(pitch));
  if (!tilt_ && tilt > model_.limits.tilt_max) {
    std::fprintf(stderr, "warning: t = %g s: tilt %g rad exceeds tilt_max %g rad\n", t, tilt, model_.limits.tilt_max);
    tilt_ = true;
  }
}

}  // namespace amflat::cli
