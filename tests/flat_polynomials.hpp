// Smooth flat-output trajectories for tests: polynomials in time with random coefficients.
#pragma once

#include "amflat/flatness/flatness_map.hpp"
#include "random_models.hpp"

#include <vector>

namespace amflat::testing {

// p(t) = sum_n coeff[n] t^n and its derivatives.
struct Polynomial {
  std::vector<double> coeff;
  double derivative(double t, int order) const {
    double sum = 0.0;
    for (std::size_t n = order; n < coeff.size(); ++n) {
      double factor = 1.0;
      for (int i = 0; i < order; ++i) factor *= static_cast<double>(n - i);
      sum += factor * coeff[n] * std::pow(t, static_cast<double>(n - order));
    }
    return sum;
  }
};

// CoM, yaw and joint trajectories: gentle enough to stay away from the singularities.
struct FlatTrajectory {
  Polynomial c[3], yaw;
  std::vector<Polynomial> eta;

  FlatOutputs at(double t) const {
    FlatOutputs f;
    for (int d = 0; d < 5; ++d)
      for (int i = 0; i < 3; ++i) f.c[d][i] = c[i].derivative(t, d);
    for (int d = 0; d < 3; ++d) {
      f.yaw[d] = yaw.derivative(t, d);
      f.eta[d].resize(static_cast<int>(eta.size()));
      for (std::size_t j = 0; j < eta.size(); ++j) f.eta[d][j] = eta[j].derivative(t, d);
    }
    return f;
  }
};

inline Polynomial random_polynomial(RandomRobots& random, double c0, double scale, int degree = 6) {
  Polynomial p;
  p.coeff.push_back(c0);
  for (int n = 1; n <= degree; ++n) p.coeff.push_back(random.uniform(-scale, scale) / n);
  return p;
}

inline FlatTrajectory random_flat_trajectory(RandomRobots& random, int k, double scale = 0.5) {
  FlatTrajectory f;
  for (int i = 0; i < 3; ++i) f.c[i] = random_polynomial(random, random.uniform(-1, 1), scale);
  f.yaw = random_polynomial(random, random.uniform(-3, 3), scale);
  for (int j = 0; j < k; ++j) f.eta.push_back(random_polynomial(random, random.uniform(-1.5, 1.5), scale));
  return f;
}

}  // namespace amflat::testing
