#include "amflat/flatness/flat_output_file.hpp"

#include "amflat/flatness/flat_trajectory.hpp"

#include "amflat/io/csv.hpp"
#include "amflat/io/sample_spacing.hpp"

#include <cmath>

namespace amflat {
namespace {

std::vector<std::string> indexed(const std::string& prefix, int dof) {
  std::vector<std::string> names;
  for (int i = 1; i <= dof; ++i) names.push_back(prefix + std::to_string(i));
  return names;
}

}  // namespace

std::vector<std::string> flat_output_columns(int dof) {
  std::vector<std::string> c = {"t"};
  for (const char* prefix : {"c", "dc", "d2c", "d3c", "d4c"})
    for (const char* axis : {"x", "y", "z"}) c.push_back(std::string(prefix) + axis);
  c.insert(c.end(), {"yaw", "dyaw", "d2yaw"});
  for (const char* prefix : {"q", "dq", "d2q"}) {
    const auto names = indexed(prefix, dof);
    c.insert(c.end(), names.begin(), names.end());
  }
  c.push_back("payload");
  return c;
}

std::vector<FlatOutputSample> read_flat_output_csv(const std::string& path, int dof) {
  const CsvTable table = read_csv(path);
  std::vector<int> col;
  for (const std::string& name : flat_output_columns(dof)) col.push_back(table.column(name));
  for (const char* prefix : {"q", "dq", "d2q"}) {
    const std::string extra = prefix + std::to_string(dof + 1);
    if (table.find_column(extra) >= 0)
      throw CsvError(path + ":1: column '" + extra + "': the file has more joints than the scene's arm (k = " +
                     std::to_string(dof) + ")");
  }
  if (table.rows.empty()) throw CsvError(path + ": no samples");
  check_uniform_times(table, "t", kMaxSampleSpacing, LastInterval::Uniform, "payload");

  std::vector<FlatOutputSample> samples;
  for (std::size_t r = 0; r < table.rows.size(); ++r) {
    const std::vector<double>& cells = table.rows[r];
    const std::string where = path + ":" + std::to_string(table.row_line[r]) + ": ";
    FlatOutputSample s = flat_output_sample(dof, [&](int i) { return cells[col[static_cast<std::size_t>(i)]]; });
    if (s.payload < 0.0) throw CsvError(where + "column 'payload': must be >= 0 kg");
    // An instant (a repeated time) is a hover: yaw and joints kept, everything at rest.
    if (!samples.empty() && samples.back().t == s.t) {
      const FlatOutputSample& before = samples.back();
      // To 1e-9: the two sides come from the polynomials of two segments.
      const bool kept = std::abs(before.sigma.yaw[0] - s.sigma.yaw[0]) <= 1e-9 &&
                        (s.sigma.eta[0].size() == 0 || (before.sigma.eta[0] - s.sigma.eta[0]).cwiseAbs().maxCoeff() <= 1e-9);
      if (!at_rest(before.sigma, 1e-6) || !at_rest(s.sigma, 1e-6) || !kept)
        throw CsvError(where + "column 't': a payload change at an instant must be a hover (every derivative 0, yaw and " +
                       "joints kept); only the CoM may shift");
    }
    samples.push_back(std::move(s));
  }
  return samples;
}

}  // namespace amflat

namespace amflat {

void write_flat_output_csv(const std::string& path, const std::vector<FlatOutputSample>& samples) {
  if (samples.empty()) throw CsvError(path + ": no samples to write");
  const int dof = static_cast<int>(samples.front().sigma.eta[0].size());
  CsvWriter out(path, flat_output_columns(dof));
  for (const FlatOutputSample& s : samples) out.write_row(flat_output_row(s));
  out.commit();
}

std::vector<double> flat_output_row(const FlatOutputSample& s) {
  const Eigen::Index dof = s.sigma.eta[0].size();
  std::vector<double> row = {s.t};
  for (int d = 0; d < 5; ++d) row.insert(row.end(), s.sigma.c[d].data(), s.sigma.c[d].data() + 3);
  row.insert(row.end(), s.sigma.yaw.begin(), s.sigma.yaw.end());
  for (int d = 0; d < 3; ++d) row.insert(row.end(), s.sigma.eta[d].data(), s.sigma.eta[d].data() + dof);
  row.push_back(s.payload);
  return row;
}

}  // namespace amflat
