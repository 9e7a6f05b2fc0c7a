// Separations along a sampled motion, measured only at the samples where they can matter.
//
// A separation is 1-Lipschitz in the displacement of the robot's points, and between two
// configurations no point moves farther than displacement_bound (from the obstacles) or
// self_displacement_bound (from another part). So a sample j lies at least
// d(m) - bound(m, j) from the obstacles for any measured sample m; where that lower bound shows
// sample j cannot change the caller's result (a minimum already lower, a clearance already
// met), it need not be measured. The bound holds between the sampled configurations
// themselves, whatever the motion between them: the skipped samples' values are proven, not
// interpolated. Every stride-th sample is measured first, so that the running minimum is
// small before the rest are decided.
#pragma once

#include "amflat/collision/collision_checker.hpp"

#include <algorithm>
#include <cstddef>
#include <vector>

namespace amflat {

// How far any robot point can be apart between configurations a and b (m), with `reach` from
// robot_reach: |p_b - p_a| + reach (|R_b - R_a|_F + |q_b - q_a|_1). A point at r from the base
// origin moves by at most |R_b - R_a|_2 r <= |R_b - R_a|_F reach under the rotation, and a joint
// turned by dq moves the points outboard of it (within reach of its axis) by at most reach dq.
double displacement_bound(const RobotConfiguration& a, const RobotConfiguration& b, double reach);
// The same between two parts of the robot: the base's motion moves both alike, so only the
// joints count, each part by reach |q_b - q_a|_1.
double self_displacement_bound(const RobotConfiguration& a, const RobotConfiguration& b, double reach);

// Visits the samples 0..count-1 of a motion: measure(i) measures sample i (and records it in
// the caller's running result); bound(m, i) bounds how much the separation can differ between
// samples m and i; matters(i, lower) says whether a sample whose separation is at least `lower`
// could still change the caller's result. Returns which samples were measured (every sample
// whose separation might matter is).
template <class Measure, class Bound, class Matters>
std::vector<char> sweep_separations(std::size_t count, Measure&& measure, Bound&& bound, Matters&& matters,
                                    std::size_t stride = 32) {
  std::vector<char> measured(count, 0);
  std::vector<double> value(count, 0.0);
  if (count == 0) return measured;
  auto take = [&](std::size_t i) {
    value[i] = measure(i);
    measured[i] = 1;
  };
  for (std::size_t i = 0; i < count; i += stride) take(i);
  if (!measured[count - 1]) take(count - 1);
  std::size_t last = 0;  // the latest measured sample before i
  for (std::size_t i = 1; i < count; ++i) {
    if (measured[i]) {
      last = i;
      continue;
    }
    const std::size_t next = std::min(count - 1, (i / stride + 1) * stride);  // measured in the first pass
    const double lower = std::max(value[last] - bound(last, i), value[next] - bound(next, i));
    if (!matters(i, lower)) continue;
    take(i);
    last = i;
  }
  return measured;
}

}  // namespace amflat
