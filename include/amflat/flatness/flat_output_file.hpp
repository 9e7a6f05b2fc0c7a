// Flat-output sample files (`amflat flatmap`): CSV with columns
// t, cx, cy, cz, dcx..dcz, d2cx..d2cz, d3cx..d3cz, d4cx..d4cz, yaw, dyaw, d2yaw,
// q1..qk, dq1..dqk, d2q1..d2qk, payload.
#pragma once

#include "amflat/flatness/flatness_map.hpp"

#include <string>
#include <vector>

namespace amflat {

struct FlatOutputSample {
  double t = 0.0;        // s
  FlatOutputs sigma;
  double payload = 0.0;  // kg in effect
};

std::vector<std::string> flat_output_columns(int dof);

// Throws CsvError naming the file, line and column: missing columns, bad numbers, a negative
// payload, times that are not uniformly spaced by at most kMaxSampleSpacing.
std::vector<FlatOutputSample> read_flat_output_csv(const std::string& path, int dof);

// Writes samples in the same format (17 significant digits, atomically); throws CsvError.
void write_flat_output_csv(const std::string& path, const std::vector<FlatOutputSample>& samples);
// One row of that file, in flat_output_columns order.
std::vector<double> flat_output_row(const FlatOutputSample& sample);
// The inverse: a sample from the values of flat_output_columns(dof), in that order;
// value(i) gives the i-th.
template <class Value>
FlatOutputSample flat_output_sample(int dof, Value&& value) {
  int next = 0;
  FlatOutputSample s;
  s.t = value(next++);
  for (int d = 0; d < 5; ++d)
    for (int i = 0; i < 3; ++i) s.sigma.c[d][i] = value(next++);
  for (int d = 0; d < 3; ++d) s.sigma.yaw[d] = value(next++);
  for (int d = 0; d < 3; ++d) {
    s.sigma.eta[d].resize(dof);
    for (int j = 0; j < dof; ++j) s.sigma.eta[d][j] = value(next++);
  }
  s.payload = value(next++);
  return s;
}

}  // namespace amflat
