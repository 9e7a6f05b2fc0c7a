// The library's files as dicts of numpy arrays: the same columns, names and values (full
// precision) as trajectory.csv, flat.csv and tracking.csv. Call with the GIL held.
#pragma once

#include "pybind.hpp"

#include "amflat/flatness/flat_output_file.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/sim/closed_loop.hpp"

#include <vector>

namespace amflat::python {

// trajectory.csv: the trajectory-file columns, rotor1..rotorN when the samples have them,
// then the extra columns.
py::dict trajectory_dict(const std::vector<TrajectorySample>& samples, const ExtraColumns& extra = {});
py::dict flat_output_dict(const std::vector<FlatOutputSample>& samples, int dof);
py::dict tracking_dict(const ClosedLoopResult& result);

}  // namespace amflat::python
