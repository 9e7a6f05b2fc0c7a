#include "tables.hpp"

#include "convert.hpp"

#include "amflat/report/tracking_report.hpp"

namespace amflat::python {

py::dict trajectory_dict(const std::vector<TrajectorySample>& samples, const ExtraColumns& extra) {
  if (samples.empty()) return py::dict();
  // As write_trajectory_csv composes its header and rows.
  std::vector<std::string> header = trajectory_columns(static_cast<int>(samples.front().q.size()));
  const Eigen::Index rotors = samples.front().rotors.size();
  for (Eigen::Index r = 1; r <= rotors; ++r) header.push_back("rotor" + std::to_string(r));
  header.insert(header.end(), extra.names.begin(), extra.names.end());
  std::vector<std::vector<double>> rows;
  rows.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    std::vector<double> row = trajectory_row(samples[i]);
    row.insert(row.end(), samples[i].rotors.data(), samples[i].rotors.data() + rotors);
    if (!extra.names.empty()) row.insert(row.end(), extra.rows.at(i).begin(), extra.rows.at(i).end());
    rows.push_back(std::move(row));
  }
  return columns_to_dict(header, rows);
}

py::dict flat_output_dict(const std::vector<FlatOutputSample>& samples, int dof) {
  std::vector<std::vector<double>> rows;
  rows.reserve(samples.size());
  for (const FlatOutputSample& s : samples) rows.push_back(flat_output_row(s));
  return columns_to_dict(flat_output_columns(dof), rows);
}

py::dict tracking_dict(const ClosedLoopResult& result) {
  std::vector<TrajectorySample> motion;
  motion.reserve(result.samples.size());
  for (const ClosedLoopSample& s : result.samples) motion.push_back(s.actual);
  return trajectory_dict(motion, tracking_extra_values(result));
}

}  // namespace amflat::python
