#include "limit_warnings.hpp"

#include <cmath>
#include <cstdio>

namespace amflat::cli {

LimitWarnings::LimitWarnings(const Model& model)
    : limits_(model, LimitReserves{0.0, 0.0, 0.0}), dof_(model.dof()), warned_(limits_.limits().size(), false) {}

void LimitWarnings::check_inputs(double t, const ControlInput& u) {
  check(t, hover_sample(u, Eigen::Vector3d::Zero(), Eigen::VectorXd::Zero(dof_)), true);
}

void LimitWarnings::check_motion(double t, const FlatnessMap& map) { check(t, limit_sample(map), false); }

void LimitWarnings::check(double t, const LimitSample& sample, bool inputs_only) {
  Eigen::VectorXd values;
  limits_.evaluate(sample, false, values);
  for (int i = 0; i < static_cast<int>(warned_.size()); ++i) {
    const Limit& l = limits_.limits()[static_cast<std::size_t>(i)];
    const bool input = is_input_limit(l.id.kind);
    if (warned_[static_cast<std::size_t>(i)] || (inputs_only && !input)) continue;
    if (limits_.margin(i, values[i], false) >= -limits_.tolerance(i, false)) continue;
    std::fprintf(stderr, "warning: t = %g s: %s: %s %g %s is beyond its limit %g %s\n", t, l.name.c_str(),
                 l.label.c_str(), values[i], l.unit, limits_.signed_bound(i, values[i], false), l.unit);
    warned_[static_cast<std::size_t>(i)] = true;
  }
}

}  // namespace amflat::cli
