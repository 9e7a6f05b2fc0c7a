// amflat.track's keywords: `amflat track`'s options (--rate is rate, --input-hold is
// input_hold, --unknown-payload is unknown_payload=True), mapped as run_track maps them.
#pragma once

#include "pybind.hpp"

#include "amflat/model/model.hpp"
#include "amflat/report/tracking_report.hpp"

namespace amflat::python {

// The controller, loop and disturbances of one run (TrackingRunInfo's; its names are left to
// the caller). Raises TypeError for an unknown keyword or a wrong type, ValueError for a value
// out of range; the loop's own checks (a rate below 100 Hz, ...) throw when it runs.
TrackingRunInfo track_call(const Model& model, const py::kwargs& kwargs);

}  // namespace amflat::python
