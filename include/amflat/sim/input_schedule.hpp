// Open-loop actuator inputs over time, held constant between rows (zero-order hold).
#pragma once

#include "amflat/model/control_input.hpp"

#include <optional>
#include <string>
#include <vector>

namespace amflat {

struct InputRow {
  double t = 0.0;  // s, start of the hold interval
  ControlInput u;
  std::optional<double> payload;  // kg in effect from t on, when the file sets it
};

struct InputSchedule {
  std::vector<InputRow> rows;  // strictly increasing t, rows.front().t == 0

  // Index of the row in effect at time t (the last row with row.t <= t).
  std::size_t row_at(double t) const;
  // Start time of the row after `index`, or +infinity.
  double next_change_after(std::size_t index) const;
};

InputSchedule constant_schedule(const ControlInput& u);

// Reads columns t, thrust, tau_x, tau_y, tau_z, tau1..tauk and optionally payload (kg, in
// effect from that row on). Throws CsvError naming the file, line and column on bad input.
InputSchedule read_input_schedule(const std::string& path, int dof);

}  // namespace amflat
