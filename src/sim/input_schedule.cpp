#include "amflat/sim/input_schedule.hpp"

#include "amflat/io/csv.hpp"

#include <algorithm>
#include <limits>

namespace amflat {
namespace {
constexpr double kMinRowSpacing = 1e-9;  // s
}  // namespace

std::size_t InputSchedule::row_at(double t) const {
  const auto after = std::upper_bound(rows.begin(), rows.end(), t,
                                      [](double time, const InputRow& row) { return time < row.t; });
  return after == rows.begin() ? 0 : static_cast<std::size_t>(after - rows.begin() - 1);
}

double InputSchedule::next_change_after(std::size_t index) const {
  return index + 1 < rows.size() ? rows[index + 1].t : std::numeric_limits<double>::infinity();
}

InputSchedule constant_schedule(const ControlInput& u) { return {{InputRow{0.0, u, std::nullopt}}}; }

InputSchedule read_input_schedule(const std::string& path, int dof) {
  const CsvTable table = read_csv(path);
  const int t_col = table.column("t");
  const int thrust_col = table.column("thrust");
  const int tau_cols[3] = {table.column("tau_x"), table.column("tau_y"), table.column("tau_z")};
  std::vector<int> joint_cols;
  for (int i = 1; i <= dof; ++i) joint_cols.push_back(table.column("tau" + std::to_string(i)));
  const int payload_col = table.find_column("payload");
  if (table.find_column("tau" + std::to_string(dof + 1)) >= 0)
    throw CsvError(path + ":1: column 'tau" + std::to_string(dof + 1) +
                   "': the file has more joints than the scene's arm (k = " + std::to_string(dof) + ")");
  if (table.rows.empty()) throw CsvError(path + ": no input rows");

  InputSchedule schedule;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& cells = table.rows[r];
    const std::string where = path + ":" + std::to_string(table.row_line[r]) + ": ";
    InputRow row;
    row.t = cells[t_col];
    if (r == 0 && row.t != 0.0) throw CsvError(where + "column 't': the first row must be at t = 0");
    if (r > 0 && !(row.t >= schedule.rows.back().t + kMinRowSpacing))
      throw CsvError(where + "column 't': times must increase by at least 1e-9 s from row to row");
    row.u.thrust = cells[thrust_col];
    for (int a = 0; a < 3; ++a) row.u.tau_B[a] = cells[tau_cols[a]];
    row.u.tau_joints.resize(dof);
    for (int i = 0; i < dof; ++i) row.u.tau_joints[i] = cells[joint_cols[i]];
    if (payload_col >= 0) {
      row.payload = cells[payload_col];
      if (*row.payload < 0.0) throw CsvError(where + "column 'payload': must be >= 0 kg");
    }
    schedule.rows.push_back(std::move(row));
  }
  return schedule;
}

}  // namespace amflat
