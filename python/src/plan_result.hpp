// amflat.PlanResult: a plan's verdict and arrays; track() flies its polynomials again.
#pragma once

#include "pybind.hpp"

#include "amflat/plan/plan.hpp"

#include <memory>

namespace amflat::python {

struct PyPlanResult {
  std::shared_ptr<const PlanResult> result;
  py::object trajectory = py::none();  // dict of trajectory.csv's columns, or None
  py::object flat = py::none();        // dict of flat.csv's columns, or None
  py::object tracking = py::none();    // dict of tracking.csv's columns, or None
  py::object report;                   // report.json as a dict
};

}  // namespace amflat::python
