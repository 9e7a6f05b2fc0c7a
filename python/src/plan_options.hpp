// amflat.plan's keywords as PlanOptions: the names, defaults and ranges of `amflat plan`'s
// options (--planner-time-limit is planner_time_limit, --no-track is track=False).
#pragma once

#include "bindings.hpp"

#include "amflat/report/plan_report.hpp"

#include <memory>

namespace amflat::python {

struct PlanCall {
  PlanReportInfo info;          // info.options: the plan's options; info.scene_file: the scene's
  double trajectory_dt = 0.005; // s between the rows of .trajectory and .flat (plan --dt)
  // progress=callable(stage): held here, so that the plan's copies of the options share it
  // without touching Python's reference counts while the GIL is released.
  std::shared_ptr<py::function> progress;
};

// Raises TypeError for an unknown keyword or a wrong type, ValueError for a value out of range.
PlanCall plan_call(const PyScene& scene, const py::kwargs& kwargs);

}  // namespace amflat::python
