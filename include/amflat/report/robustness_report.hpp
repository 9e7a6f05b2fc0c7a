// The robustness stage's files within a plan's folder: robustness.csv (per recorded instant,
// the largest CoM, yaw and joint errors over the trials) and report.json's
// stages.robustness (schema in README.md).
#pragma once

#include "amflat/sim/robustness.hpp"

#include <string>

namespace amflat {

// t, e_com_max (m, the largest per-axis CoM error over the trials), e_yaw_max, e_q_max (rad).
void write_robustness_csv(const std::string& path, const RobustnessResult& result);

// stages.robustness as JSON text: status, trials, success_rate, the worst errors, the worst
// use of each limit, failed_seeds, the ranges drawn from, and each trial's outcome.
std::string robustness_json(const RobustnessResult& result);

// What a plan's trials ran with, read back from its report.json (stages.robustness), so that
// `track --trial` re-flies a trial exactly: the ranges drawn from, the settle time and the
// tube. Throws std::invalid_argument naming the file and field when the report has no such
// stage or a field is missing or not a number.
struct PlannedTrials {
  RobustnessOptions options;
  TrackingTolerances tube;
};
PlannedTrials read_planned_trials(const std::string& report_json_path);

}  // namespace amflat
