// Desired flat-output trajectories: sampled (Hermite) and rest-to-rest.
//
// The oracles here are independent of src/flatness/flat_trajectory.cpp: polynomials and
// trigonometric functions with analytic derivatives, the Hermite remainder formula, the
// smoothstep written out by hand, and forward kinematics of the scene's arm written from the
// DH convention in scene.hpp (not the model's tree).
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/io/csv.hpp"

#include "amflat/model/hover.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "flat_polynomials.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace amflat {
namespace {

using testing::Polynomial;
using testing::RandomRobots;

// ---------------------------------------------------------------------------------------
// Helpers

// A flat trajectory given by arbitrary callables (value and derivative of any order).
using Component = std::function<double(double t, int order)>;

struct AnalyticFlat {
  Component c[3], yaw;
  std::vector<Component> eta;

  FlatOutputs at(double t) const {
    FlatOutputs f;
    for (int d = 0; d < 5; ++d)
      for (int i = 0; i < 3; ++i) f.c[d][i] = c[i](t, d);
    for (int d = 0; d < 3; ++d) {
      f.yaw[d] = yaw(t, d);
      f.eta[d].resize(static_cast<int>(eta.size()));
      for (std::size_t j = 0; j < eta.size(); ++j) f.eta[d][static_cast<int>(j)] = eta[j](t, d);
    }
    return f;
  }
};

Component polynomial_component(const Polynomial& p) {
  return [p](double t, int order) { return p.derivative(t, order); };
}

Polynomial random_poly(RandomRobots& random, int degree, double c0_scale, double scale) {
  Polynomial p;
  p.coeff.push_back(random.uniform(-c0_scale, c0_scale));
  for (int n = 1; n <= degree; ++n) p.coeff.push_back(random.uniform(-scale, scale));
  return p;
}

// c of degree `c_degree`, yaw and k joints of degree `angle_degree`.
AnalyticFlat random_polynomial_flat(RandomRobots& random, int k, int c_degree, int angle_degree,
                                    std::vector<Polynomial>* polys = nullptr) {
  AnalyticFlat f;
  std::vector<Polynomial> all;
  for (int i = 0; i < 3; ++i) all.push_back(random_poly(random, c_degree, 2.0, 1.0));
  all.push_back(random_poly(random, angle_degree, 3.0, 1.0));
  for (int j = 0; j < k; ++j) all.push_back(random_poly(random, angle_degree, 1.5, 1.0));
  for (int i = 0; i < 3; ++i) f.c[i] = polynomial_component(all[i]);
  f.yaw = polynomial_component(all[3]);
  for (int j = 0; j < k; ++j) f.eta.push_back(polynomial_component(all[4 + j]));
  if (polys) *polys = all;
  return f;
}

// A sin(w t + phi): smooth, not a polynomial, every derivative bounded by A w^n.
Component sine_component(double amplitude, double omega, double phase, double offset) {
  return [=](double t, int order) {
    return (order == 0 ? offset : 0.0) +
           amplitude * std::pow(omega, order) * std::sin(omega * t + phase + order * M_PI / 2);
  };
}

AnalyticFlat random_sine_flat(RandomRobots& random, int k) {
  AnalyticFlat f;
  auto make = [&] {
    return sine_component(random.uniform(0.2, 1.0), random.uniform(1.0, 4.0), random.uniform(-M_PI, M_PI),
                          random.uniform(-1.0, 1.0));
  };
  for (auto& ci : f.c) ci = make();
  f.yaw = make();
  for (int j = 0; j < k; ++j) f.eta.push_back(make());
  return f;
}

std::vector<FlatOutputSample> sample(const AnalyticFlat& f, const std::vector<double>& times, double payload = 0.0) {
  std::vector<FlatOutputSample> samples;
  for (double t : times) samples.push_back({t, f.at(t), payload});
  return samples;
}

std::vector<double> uniform_times(double t0, double t1, int intervals) {
  std::vector<double> times;
  for (int i = 0; i <= intervals; ++i) times.push_back(t0 + (t1 - t0) * i / intervals);
  return times;
}

// Per derivative order, the largest |a - b| over every component of that order.
struct OrderErrors {
  double c[5] = {0, 0, 0, 0, 0};
  double yaw[3] = {0, 0, 0};
  double eta[3] = {0, 0, 0};
};

void accumulate_errors(const FlatOutputs& a, const FlatOutputs& b, OrderErrors& e) {
  for (int d = 0; d < 5; ++d) e.c[d] = std::max(e.c[d], (a.c[d] - b.c[d]).cwiseAbs().maxCoeff());
  for (int d = 0; d < 3; ++d) {
    e.yaw[d] = std::max(e.yaw[d], std::abs(a.yaw[d] - b.yaw[d]));
    ASSERT_EQ(a.eta[d].size(), b.eta[d].size());
    if (a.eta[d].size()) e.eta[d] = std::max(e.eta[d], (a.eta[d] - b.eta[d]).cwiseAbs().maxCoeff());
  }
}

// Largest magnitude per order (the scale for relative errors).
void accumulate_magnitudes(const FlatOutputs& a, OrderErrors& m) {
  FlatOutputs zero = a;
  for (auto& v : zero.c) v.setZero();
  zero.yaw = {0.0, 0.0, 0.0};
  for (auto& v : zero.eta) v.setZero();
  accumulate_errors(a, zero, m);
}

void expect_exactly_at_rest(const FlatOutputs& f) {
  for (int d = 1; d < 5; ++d) EXPECT_EQ(f.c[d], Eigen::Vector3d::Zero()) << "c^(" << d << ")";
  for (int d = 1; d < 3; ++d) {
    EXPECT_EQ(f.yaw[d], 0.0) << "yaw^(" << d << ")";
    EXPECT_EQ(f.eta[d], Eigen::VectorXd::Zero(f.eta[0].size())) << "eta^(" << d << ")";
  }
}

// ---------------------------------------------------------------------------------------
// SampledFlatTrajectory: interpolation

// Hermite interpolation matching c..c^(4) (degree 9) and yaw, eta..eta'' (degree 5) at both
// ends of each interval reproduces polynomials of those degrees; what remains is rounding,
// which for the n-th derivative is amplified by about h^-n (the n-th derivative of the
// interpolant weighs the end values by h^-n).
TEST(SampledFlatTrajectory, ReproducesDegree9CoMAndDegree5AnglePolynomialsBetweenSamples) {
  RandomRobots random(11);
  for (int trial = 0; trial < 5; ++trial) {
    const int k = trial % 3 + 1;
    const AnalyticFlat f = random_polynomial_flat(random, k, 9, 5);
    // Spacing 0.01, or (odd trials) uneven around 0.01, so each interval's own h is used.
    std::vector<double> times = uniform_times(0.0, 1.0, 100);
    if (trial % 2) {
      times = {0.0};
      while (times.back() < 0.985) times.push_back(times.back() + random.uniform(0.008, 0.012));
      times.push_back(1.0);
    }
    const SampledFlatTrajectory traj(sample(f, times));
    ASSERT_EQ(traj.dof(), k);
    EXPECT_EQ(traj.start_time(), 0.0);
    EXPECT_EQ(traj.end_time(), 1.0);
    OrderErrors err, mag;
    for (int i = 0; i < 2000; ++i) {
      const double t = random.uniform(0.0, 1.0);
      const FlatOutputs exact = f.at(t);
      accumulate_errors(traj.at(t), exact, err);
      accumulate_magnitudes(exact, mag);
    }
    // ~1e-9 relative for c..c''' and every angle order. c'''' is further amplified by
    // rounding (~eps |c| h^-4 * 1e3 ~ 1e-4 absolute here), so 1e-6 relative there; a
    // wrong Hermite coefficient would give O(1) relative errors in every order.
    for (int d = 0; d < 4; ++d)
      EXPECT_LE(err.c[d], 1e-9 * mag.c[d]) << "trial " << trial << " c^(" << d << ")";
    EXPECT_LE(err.c[4], 1e-6 * mag.c[4]) << "trial " << trial << " c^(4)";
    for (int d = 0; d < 3; ++d) {
      EXPECT_LE(err.yaw[d], 1e-9 * mag.yaw[d]) << "trial " << trial << " yaw^(" << d << ")";
      EXPECT_LE(err.eta[d], 1e-9 * mag.eta[d]) << "trial " << trial << " eta^(" << d << ")";
    }
    EXPECT_LE(err.c[0], 1e-13 * mag.c[0]);  // positions: rounding only
  }
}

// w(t) = (t - t0)^m (t - t0 - h)^m as a polynomial in tau = t - t0.
Polynomial remainder_weight(int m, double h) {
  Polynomial w;
  w.coeff.assign(2 * m + 1, 0.0);
  double binomial = 1.0;  // C(m, j)
  for (int j = 0; j <= m; ++j) {
    w.coeff[m + j] = binomial * std::pow(-h, m - j);
    binomial = binomial * (m - j) / (j + 1);
  }
  return w;
}

// Beyond its degree the interpolation error is the Hermite remainder: for a degree-10 CoM
// p - H = a10 (t - t0)^5 (t - t1)^5 on each interval exactly (a degree-10 polynomial with
// 5-fold zeros at both ends and leading coefficient a10), and for degree-6 angles
// b6 (t - t0)^3 (t - t1)^3. So the n-th derivative's error shrinks by 2^(10-n) (c) and
// 2^(6-n) (angles) when the spacing halves.
TEST(SampledFlatTrajectory, BeyondItsDegreeTheErrorIsTheHermiteRemainderAndConvergesAtOrderTen) {
  RandomRobots random(23);
  std::vector<Polynomial> polys;
  const AnalyticFlat f = random_polynomial_flat(random, 2, 10, 6, &polys);
  const int components = static_cast<int>(polys.size());  // cx, cy, cz, yaw, eta1, eta2
  const std::vector<int> intervals = {2, 4, 8};              // spacing 1/2, 1/4, 1/8 over [0, 1]
  std::vector<OrderErrors> max_error;
  for (int n_int : intervals) {
    const double h = 1.0 / n_int;
    const SampledFlatTrajectory traj(sample(f, uniform_times(0.0, 1.0, n_int)));
    const Polynomial w_c = remainder_weight(5, h), w_angle = remainder_weight(3, h);
    OrderErrors err;
    double worst_mismatch = 0.0;  // |observed error - remainder formula| / allowance
    for (int i = 0; i < 4000; ++i) {
      const double t = random.uniform(0.0, 1.0);
      const double t0 = std::floor(t / h) * h;
      const FlatOutputs got = traj.at(t), exact = f.at(t);
      accumulate_errors(got, exact, err);
      for (int comp = 0; comp < components; ++comp) {
        const bool is_c = comp < 3;
        const Polynomial& w = is_c ? w_c : w_angle;
        const double lead = polys[comp].coeff.back();
        for (int d = 0; d < (is_c ? 5 : 3); ++d) {
          const double observed = comp < 3   ? exact.c[d][comp] - got.c[d][comp]
                                  : comp == 3 ? exact.yaw[d] - got.yaw[d]
                                              : exact.eta[d][comp - 4] - got.eta[d][comp - 4];
          const double predicted = lead * w.derivative(t - t0, d);
          // Scale: the remainder's size for this order, |lead| (h/2)^(2m - d) * (2m)!/(2m-d)!.
          const int m2 = is_c ? 10 : 6;
          double scale = std::abs(lead) * std::pow(h / 2, m2 - d);
          for (int q = 0; q < d; ++q) scale *= m2 - q;
          // Allowed: 1e-6 of the remainder plus rounding amplified by h^-d (see above).
          const double rounding = 1e3 * 2.2e-16 * 5.0 * std::pow(h, -d);
          worst_mismatch = std::max(worst_mismatch, std::abs(observed - predicted) / (1e-6 * scale + rounding));
        }
      }
    }
    EXPECT_LT(worst_mismatch, 1.0) << "spacing " << h;
    max_error.push_back(err);
  }
  for (std::size_t i = 1; i < intervals.size(); ++i) {
    const OrderErrors &coarse = max_error[i - 1], &fine = max_error[i];
    EXPECT_GT(coarse.c[0] / fine.c[0], 200.0);  // about 2^10 = 1024
    for (int d = 0; d < 5; ++d) {
      const double ratio = coarse.c[d] / fine.c[d], expected = std::pow(2.0, 10 - d);
      EXPECT_GT(ratio, 0.7 * expected) << "c^(" << d << ")";
      EXPECT_LT(ratio, 1.4 * expected) << "c^(" << d << ")";
    }
    for (int d = 0; d < 3; ++d) {
      const double expected = std::pow(2.0, 6 - d);
      EXPECT_GT(coarse.yaw[d] / fine.yaw[d], 0.7 * expected) << "yaw^(" << d << ")";
      EXPECT_LT(coarse.yaw[d] / fine.yaw[d], 1.4 * expected) << "yaw^(" << d << ")";
      EXPECT_GT(coarse.eta[d] / fine.eta[d], 0.7 * expected) << "eta^(" << d << ")";
      EXPECT_LT(coarse.eta[d] / fine.eta[d], 1.4 * expected) << "eta^(" << d << ")";
    }
  }
}

// Every interval's polynomial matches all sampled derivatives at both of its ends, so the
// left and right limits at a sample agree with each other and with the sample. Smooth
// non-polynomial data and uneven spacing, so nothing is exact by accident.
TEST(SampledFlatTrajectory, EveryReturnedDerivativeIsContinuousAtTheSamples) {
  RandomRobots random(5);
  const AnalyticFlat f = random_sine_flat(random, 3);
  std::vector<double> times = {0.3};
  while (times.size() < 120) times.push_back(times.back() + random.uniform(0.004, 0.02));
  const std::vector<FlatOutputSample> samples = sample(f, times);
  const SampledFlatTrajectory traj(samples);
  OrderErrors jump, off_sample, at_sample, mag;
  for (std::size_t i = 1; i + 1 < samples.size(); ++i) {
    const double t = samples[i].t;
    const FlatOutputs left = traj.at(t - 1e-9), right = traj.at(t + 1e-9);
    accumulate_errors(left, right, jump);
    accumulate_errors(left, samples[i].sigma, off_sample);
    accumulate_errors(traj.at(t), samples[i].sigma, at_sample);
    accumulate_magnitudes(samples[i].sigma, mag);
  }
  for (int d = 0; d < 5; ++d) {
    EXPECT_LT(jump.c[d], 1e-6 * std::max(1.0, mag.c[d])) << "c^(" << d << ")";
    EXPECT_LT(off_sample.c[d], 1e-6 * std::max(1.0, mag.c[d])) << "c^(" << d << ")";
    EXPECT_LT(at_sample.c[d], 1e-12 * std::max(1.0, mag.c[d])) << "c^(" << d << ")";
  }
  for (int d = 0; d < 3; ++d) {
    EXPECT_LT(jump.yaw[d], 1e-6 * std::max(1.0, mag.yaw[d])) << "yaw^(" << d << ")";
    EXPECT_LT(jump.eta[d], 1e-6 * std::max(1.0, mag.eta[d])) << "eta^(" << d << ")";
    EXPECT_LT(off_sample.yaw[d], 1e-6 * std::max(1.0, mag.yaw[d])) << "yaw^(" << d << ")";
    EXPECT_LT(off_sample.eta[d], 1e-6 * std::max(1.0, mag.eta[d])) << "eta^(" << d << ")";
    EXPECT_LT(at_sample.yaw[d], 1e-12 * std::max(1.0, mag.yaw[d])) << "yaw^(" << d << ")";
    EXPECT_LT(at_sample.eta[d], 1e-12 * std::max(1.0, mag.eta[d])) << "eta^(" << d << ")";
  }
  // The check can fail: the data are far from piecewise constant, so a mismatch in any
  // derivative's h-scaling would show as an O(1) jump.
  EXPECT_GT(mag.c[4], 10.0);
}

// Before the first and after the last sample the end points are held at rest, even when the
// end samples themselves are moving.
TEST(SampledFlatTrajectory, OutsideItsSpanTheEndSamplesAreHeldAtRest) {
  RandomRobots random(8);
  const AnalyticFlat f = random_sine_flat(random, 2);
  const std::vector<FlatOutputSample> samples = sample(f, uniform_times(1.0, 2.0, 100), 0.25);
  ASSERT_FALSE(at_rest(samples.front().sigma, 1e-3));
  ASSERT_FALSE(at_rest(samples.back().sigma, 1e-3));
  const SampledFlatTrajectory traj(samples);
  for (double t : {1.0 - 1e-12, 0.5, -1e9}) {
    const FlatOutputs held = traj.at(t);
    EXPECT_EQ(held.c[0], samples.front().sigma.c[0]) << t;
    EXPECT_EQ(held.yaw[0], samples.front().sigma.yaw[0]) << t;
    EXPECT_EQ(held.eta[0], samples.front().sigma.eta[0]) << t;
    expect_exactly_at_rest(held);
    EXPECT_EQ(traj.payload_at(t), 0.25);
  }
  for (double t : {2.0 + 1e-12, 3.0, 1e9}) {
    const FlatOutputs held = traj.at(t);
    EXPECT_EQ(held.c[0], samples.back().sigma.c[0]) << t;
    EXPECT_EQ(held.yaw[0], samples.back().sigma.yaw[0]) << t;
    EXPECT_EQ(held.eta[0], samples.back().sigma.eta[0]) << t;
    expect_exactly_at_rest(held);
    EXPECT_EQ(traj.payload_at(t), 0.25);
  }
}

// The end samples belong to the span [start, end] (the header says only *outside* it are
// the ends held at rest, and the intervals match every sampled derivative at both ends), so
// at(start) and at(end) should return the samples with their derivatives.
// (Found by this test: at exactly start and end the ends were once held at rest.)
TEST(SampledFlatTrajectory, AtItsFirstAndLastSampleTimesItReturnsTheSamplesWithTheirDerivatives) {
  RandomRobots random(9);
  const AnalyticFlat f = random_sine_flat(random, 2);
  const std::vector<FlatOutputSample> samples = sample(f, uniform_times(1.0, 2.0, 100));
  const SampledFlatTrajectory traj(samples);
  for (const FlatOutputSample* s : {&samples.front(), &samples.back()}) {
    OrderErrors err;
    accumulate_errors(traj.at(s->t), s->sigma, err);
    for (int d = 0; d < 5; ++d) EXPECT_LT(err.c[d], 1e-12) << "t = " << s->t << " c^(" << d << ")";
    for (int d = 0; d < 3; ++d) EXPECT_LT(err.yaw[d] + err.eta[d], 1e-12) << "t = " << s->t << " order " << d;
  }
}

// A grasp between two hover samples: the interval before the event holds the earlier sample,
// the CoM jumps to the later one at the event, and payload_at switches there.
TEST(SampledFlatTrajectory, PayloadChangeAtRestHoldsTheEarlierSampleAndSwitchesAtTheEvent) {
  RandomRobots random(3);
  const AnalyticFlat moving = random_sine_flat(random, 2);
  auto rest_at = [](const FlatOutputs& like, const Eigen::Vector3d& c) {
    FlatOutputs r = like;
    r.c[0] = c;
    for (int d = 1; d < 5; ++d) r.c[d].setZero();
    r.yaw[1] = r.yaw[2] = 0.0;
    r.eta[1].setZero();
    r.eta[2].setZero();
    return r;
  };
  const Eigen::Vector3d c_a(0.4, -0.2, 1.1), c_b(0.43, -0.2, 1.05);  // the CoM shifts at the grasp
  std::vector<FlatOutputSample> samples = {
      {0.00, moving.at(0.00), 0.0},
      {0.01, moving.at(0.01), 0.0},
      {0.02, rest_at(moving.at(0.02), c_a), 0.0},
      {0.03, rest_at(moving.at(0.02), c_b), 0.5},
      {0.04, moving.at(0.04), 0.5},
      {0.05, moving.at(0.05), 0.5},
  };
  const SampledFlatTrajectory traj(samples);
  ASSERT_EQ(traj.payload_events(), std::vector<double>{0.03});
  EXPECT_EQ(traj.payload_at(-1.0), 0.0);
  EXPECT_EQ(traj.payload_at(0.02), 0.0);
  EXPECT_EQ(traj.payload_at(0.03 - 1e-12), 0.0);
  EXPECT_EQ(traj.payload_at(0.03), 0.5);
  EXPECT_EQ(traj.payload_at(0.045), 0.5);
  EXPECT_EQ(traj.payload_at(7.0), 0.5);
  // Throughout (0.02, 0.03) the earlier hover sample, constant.
  for (double t : {0.02 + 1e-12, 0.021, 0.025, 0.0299, 0.03 - 1e-12}) {
    const FlatOutputs held = traj.at(t);
    EXPECT_EQ(held.c[0], c_a) << t;
    EXPECT_EQ(held.yaw[0], samples[2].sigma.yaw[0]) << t;
    EXPECT_EQ(held.eta[0], samples[2].sigma.eta[0]) << t;
    expect_exactly_at_rest(held);
  }
  // At the event the later sample.
  EXPECT_EQ(traj.at(0.03).c[0], c_b);
  expect_exactly_at_rest(traj.at(0.03));
  // The moving intervals still join the hover continuously.
  EXPECT_LT((traj.at(0.02 - 1e-9).c[0] - c_a).norm(), 1e-8);
  EXPECT_LT(traj.at(0.02 - 1e-9).c[1].norm(), 1e-6);
  EXPECT_LT((traj.at(0.03 + 1e-9).c[0] - c_b).norm(), 1e-8);
  EXPECT_LT(traj.at(0.03 + 1e-9).c[1].norm(), 1e-6);

  // Any derivative that is not zero on either side of the event makes it a change while moving.
  for (int side : {2, 3})
    for (int slot = 0; slot < 8; ++slot) {
      std::vector<FlatOutputSample> bad = samples;
      FlatOutputs& s = bad[side].sigma;
      if (slot < 4) s.c[slot + 1].y() = 0.01;
      else if (slot < 6) s.yaw[slot - 3] = 0.01;
      else s.eta[slot - 5][1] = -0.01;
      EXPECT_THROW(SampledFlatTrajectory{bad}, std::invalid_argument) << "sample " << side << " slot " << slot;
    }
  // Print-precision noise (far below 1e-6) is still rest.
  std::vector<FlatOutputSample> noisy = samples;
  noisy[2].sigma.c[1].x() = 1e-9;
  noisy[3].sigma.eta[2][0] = -1e-9;
  EXPECT_NO_THROW(SampledFlatTrajectory{noisy});
}

TEST(SampledFlatTrajectory, RejectsTooFewSamplesNonIncreasingTimesAndMixedJointCounts) {
  RandomRobots random(4);
  const AnalyticFlat f = random_sine_flat(random, 2);
  EXPECT_THROW(SampledFlatTrajectory({}), std::invalid_argument);
  EXPECT_THROW(SampledFlatTrajectory(sample(f, {0.0})), std::invalid_argument);
  EXPECT_NO_THROW(SampledFlatTrajectory(sample(f, {0.0, 0.01})));
  EXPECT_THROW(SampledFlatTrajectory(sample(f, {0.0, 0.01, 0.01, 0.02})), std::invalid_argument);
  EXPECT_THROW(SampledFlatTrajectory(sample(f, {0.0, 0.02, 0.01})), std::invalid_argument);
  EXPECT_THROW(SampledFlatTrajectory(sample(f, {0.01, 0.0})), std::invalid_argument);
  std::vector<FlatOutputSample> mixed = sample(f, {0.0, 0.01, 0.02});
  mixed[2].sigma.eta[0].conservativeResize(3);
  mixed[2].sigma.eta[0][2] = 0.0;
  EXPECT_THROW(SampledFlatTrajectory{mixed}, std::invalid_argument);
  std::vector<FlatOutputSample> ragged = sample(f, {0.0, 0.01, 0.02});
  ragged[1].sigma.eta[2].resize(1);
  EXPECT_THROW(SampledFlatTrajectory{ragged}, std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// RestToRestTrajectory

// The smoothstep of the header written out independently: s(u) = 126u^5 - ... + 70u^9.
const Polynomial& smoothstep() {
  static const Polynomial s{{0, 0, 0, 0, 0, 126, -420, 540, -315, 70}};
  return s;
}

// max |s''| over [0, 1] from the root of s''' in (0, 1/2) (s'' is odd about u = 1/2, so its
// two extrema have the same magnitude). s''' = 2520 u^2 (3 - 20u + 45u^2 - 42u^3 + 14u^4).
double smoothstep_peak_acceleration() {
  double lo = 1e-3, hi = 0.5;
  EXPECT_GT(smoothstep().derivative(lo, 3), 0.0);
  EXPECT_LT(smoothstep().derivative(hi, 3), 0.0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (smoothstep().derivative(mid, 3) > 0.0 ? lo : hi) = mid;
  }
  return std::abs(smoothstep().derivative(0.5 * (lo + hi), 2));
}

// Largest f over [a, b]: a dense grid, then golden-section search around the best point.
double maximize(const std::function<double(double)>& f, double a, double b, int grid = 4000) {
  int best = 0;
  double best_value = -1e300;
  for (int i = 0; i <= grid; ++i) {
    const double v = f(a + (b - a) * i / grid);
    if (v > best_value) best_value = v, best = i;
  }
  double lo = a + (b - a) * std::max(best - 1, 0) / grid, hi = a + (b - a) * std::min(best + 1, grid) / grid;
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo), f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 100; ++i) {
    if (f1 < f2) {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + r * (hi - lo), f2 = f(x2);
    } else {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - r * (hi - lo), f1 = f(x1);
    }
  }
  return std::max({best_value, f1, f2});
}

FlatHoverPoint hover_point(const Eigen::Vector3d& c, double yaw, const Eigen::Vector2d& eta, double payload) {
  FlatHoverPoint p;
  p.c_W = c;
  p.yaw = yaw;
  p.eta = eta;
  p.payload = payload;
  return p;
}

// Move, grasp dwell (the CoM shifts with the new mass), move.
std::vector<RestToRestTrajectory::Piece> three_pieces() {
  const FlatHoverPoint a = hover_point({0.1, -0.2, 1.0}, 0.3, {0.2, -0.4}, 0.2);
  const FlatHoverPoint b = hover_point({1.1, 0.6, 1.7}, -0.9, {1.0, 0.1}, 0.2);
  FlatHoverPoint b_grasped = b;
  b_grasped.c_W = {1.15, 0.6, 1.65};
  b_grasped.payload = 0.7;
  const FlatHoverPoint d = hover_point({-0.5, 0.2, 1.2}, 0.4, {-0.3, 0.5}, 0.7);
  return {{0.5, 3.0, a, b}, {3.0, 4.0, b, b_grasped}, {4.0, 7.5, b_grasped, d}};
}

TEST(RestToRest, EndsAtRest) {
  FlatHoverPoint a, b;
  a.eta = Eigen::VectorXd::Zero(1);
  b.c_W = Eigen::Vector3d(1.0, 2.0, 3.0);
  b.yaw = 0.5;
  b.eta = Eigen::VectorXd::Constant(1, 0.3);
  const RestToRestTrajectory r({{0.0, 2.0, a, b}});
  EXPECT_TRUE(at_rest(r.at(0.0)));
  EXPECT_TRUE(at_rest(r.at(2.0)));
  EXPECT_EQ(r.at(2.0).c[0], b.c_W);
  EXPECT_NEAR(r.at(1.0).c[0].x(), 0.5, 1e-15);  // the smoothstep is odd about its midpoint
}

// Each returned derivative is the time derivative of the one below it (central differences),
// and every value is from + s^(d)(u) / T^d (to - from) with the independent smoothstep.
TEST(RestToRest, DerivativesAreTheTimeDerivativesOfTheSmoothstepMove) {
  const std::vector<RestToRestTrajectory::Piece> pieces = three_pieces();
  const RestToRestTrajectory r(pieces);
  ASSERT_EQ(r.dof(), 2);
  EXPECT_EQ(r.start_time(), 0.5);
  EXPECT_EQ(r.end_time(), 7.5);
  RandomRobots random(17);
  const double step = 1e-5;
  double worst_fd = 0.0, worst_formula = 0.0;
  for (int i = 0; i < 400; ++i) {
    const RestToRestTrajectory::Piece& p = pieces[i % 2 == 0 ? 0 : 2];
    const double T = p.t1 - p.t0, t = random.uniform(p.t0 + 1e-3, p.t1 - 1e-3);
    const FlatOutputs f = r.at(t), plus = r.at(t + step), minus = r.at(t - step);
    auto fd_check = [&](double derivative, double above, double below) {
      worst_fd = std::max(worst_fd,
                          std::abs((above - below) / (2 * step) - derivative) / std::max(1.0, std::abs(derivative)));
    };
    for (int d = 1; d < 5; ++d)
      for (int k = 0; k < 3; ++k) fd_check(f.c[d][k], plus.c[d - 1][k], minus.c[d - 1][k]);
    for (int d = 1; d < 3; ++d) {
      fd_check(f.yaw[d], plus.yaw[d - 1], minus.yaw[d - 1]);
      for (int j = 0; j < 2; ++j) fd_check(f.eta[d][j], plus.eta[d - 1][j], minus.eta[d - 1][j]);
    }
    const double u = (t - p.t0) / T;
    for (int d = 0; d < 5; ++d) {
      const double sd = smoothstep().derivative(u, d) / std::pow(T, d);
      const Eigen::Vector3d c = (d == 0 ? p.from.c_W : Eigen::Vector3d::Zero()) + sd * (p.to.c_W - p.from.c_W);
      worst_formula = std::max(worst_formula, (f.c[d] - c).norm() / std::max(1.0, c.norm()));
      if (d < 3) {
        const double yaw = (d == 0 ? p.from.yaw : 0.0) + sd * (p.to.yaw - p.from.yaw);
        const Eigen::VectorXd eta =
            (d == 0 ? p.from.eta : Eigen::VectorXd::Zero(2)) + sd * (p.to.eta - p.from.eta);
        worst_formula = std::max(worst_formula, std::abs(f.yaw[d] - yaw) / std::max(1.0, std::abs(yaw)));
        worst_formula = std::max(worst_formula, (f.eta[d] - eta).norm() / std::max(1.0, eta.norm()));
      }
    }
  }
  EXPECT_LT(worst_fd, 1e-6);
  EXPECT_LT(worst_formula, 1e-11);
}

// s' .. s'''' vanish at u = 0 and 1, so each move starts and ends at rest and the joins are
// C4 (what keeps thrust, body rates and torques continuous).
TEST(RestToRest, MovesJoinAtRestWithTheirFirstFourCoMDerivativesZero) {
  const std::vector<RestToRestTrajectory::Piece> pieces = three_pieces();
  const RestToRestTrajectory r(pieces);
  for (std::size_t i : {std::size_t{0}, std::size_t{2}}) {
    const RestToRestTrajectory::Piece& p = pieces[i];
    const double T = p.t1 - p.t0;
    // Right at t0 (u = 0 exactly; for the first move, the held start point).
    const FlatOutputs start = r.at(p.t0);
    EXPECT_EQ(start.c[0], p.from.c_W);
    expect_exactly_at_rest(start);
    // One-sided limits: u = 1e-8 after t0, 1 - 1e-8 before t1. A smoothstep with a
    // nonzero 4th derivative at the ends would give |c''''| ~ 10 here.
    for (double u : {1e-8, 1.0 - 1e-8}) {
      const FlatOutputs near = r.at(p.t0 + u * T);
      EXPECT_LT((near.c[0] - (u < 0.5 ? p.from.c_W : p.to.c_W)).norm(), 1e-12) << i << " " << u;
      for (int d = 1; d < 5; ++d)
        EXPECT_LT(near.c[d].norm(), 1e-4) << "piece " << i << " u " << u << " c^(" << d << ")";
      for (int d = 1; d < 3; ++d) {
        EXPECT_LT(std::abs(near.yaw[d]), 1e-4) << "piece " << i << " u " << u;
        EXPECT_LT(near.eta[d].norm(), 1e-4) << "piece " << i << " u " << u;
      }
    }
  }
  expect_exactly_at_rest(r.at(pieces.back().t1));
  EXPECT_EQ(r.at(pieces.back().t1).c[0], pieces.back().to.c_W);
}

// The smoothstep is odd about u = 1/2: the midpoint is halfway, with the peak rate
// s'(1/2) = 630 / 2^8 (s' = 630 u^4 (1 - u)^4) and zero acceleration.
TEST(RestToRest, MidpointIsTheAverageOfTheEndsAtPeakRate) {
  const std::vector<RestToRestTrajectory::Piece> pieces = three_pieces();
  const RestToRestTrajectory r(pieces);
  for (std::size_t i : {std::size_t{0}, std::size_t{2}}) {
    const RestToRestTrajectory::Piece& p = pieces[i];
    const double T = p.t1 - p.t0;
    const FlatOutputs mid = r.at(0.5 * (p.t0 + p.t1));
    EXPECT_LT((mid.c[0] - 0.5 * (p.from.c_W + p.to.c_W)).norm(), 1e-14);
    EXPECT_NEAR(mid.yaw[0], 0.5 * (p.from.yaw + p.to.yaw), 1e-14);
    EXPECT_LT((mid.eta[0] - 0.5 * (p.from.eta + p.to.eta)).norm(), 1e-14);
    EXPECT_LT((mid.c[1] - 630.0 / 256.0 / T * (p.to.c_W - p.from.c_W)).norm(), 1e-12);
    EXPECT_NEAR(mid.yaw[1], 630.0 / 256.0 / T * (p.to.yaw - p.from.yaw), 1e-12);
    EXPECT_LT(mid.c[2].norm(), 1e-12);  // the inflection
  }
}

// Peak |c''| = |delta c| / T^2 * max |s''|, with max |s''| from the root of s'''.
TEST(RestToRest, PeakCoMAccelerationIsTheSmoothstepPeakScaledByDistanceOverTimeSquared) {
  const double s2 = smoothstep_peak_acceleration();
  // Closed form as a check on the root search: s'' = 2520 u^3 (1 - u)^3 (1 - 2u); with
  // w = 1 - 2u it is 2520 (1 - w^2)^3 w / 64, largest at w^2 = 1/7.
  EXPECT_NEAR(s2 / (2520.0 * std::pow(6.0 / 7.0, 3) / (64.0 * std::sqrt(7.0))), 1.0, 1e-14);
  const std::vector<RestToRestTrajectory::Piece> pieces = three_pieces();
  const RestToRestTrajectory r(pieces);
  for (std::size_t i : {std::size_t{0}, std::size_t{2}}) {
    const RestToRestTrajectory::Piece& p = pieces[i];
    const double T = p.t1 - p.t0;
    const double peak = maximize([&](double t) { return r.at(t).c[2].norm(); }, p.t0, p.t1);
    EXPECT_NEAR(peak / ((p.to.c_W - p.from.c_W).norm() / (T * T) * s2), 1.0, 1e-9) << "piece " << i;
  }
}

// A payload change happens at the dwell's midpoint: before it the earlier hover point, from
// it the later one (only the CoM differs), with payload_at switching at the same instant.
TEST(RestToRest, PayloadChangesAtTheDwellMidpoint) {
  const std::vector<RestToRestTrajectory::Piece> pieces = three_pieces();
  const RestToRestTrajectory r(pieces);
  ASSERT_EQ(r.payload_events(), std::vector<double>{3.5});
  EXPECT_EQ(r.payload_at(0.0), 0.2);
  EXPECT_EQ(r.payload_at(3.5 - 1e-12), 0.2);
  EXPECT_EQ(r.payload_at(3.5), 0.7);
  EXPECT_EQ(r.payload_at(100.0), 0.7);
  for (double t : {3.0, 3.2, 3.5 - 1e-12}) {
    EXPECT_EQ(r.at(t).c[0], pieces[1].from.c_W) << t;
    expect_exactly_at_rest(r.at(t));
  }
  for (double t : {3.5, 3.9, 4.0}) {
    EXPECT_EQ(r.at(t).c[0], pieces[1].to.c_W) << t;
    expect_exactly_at_rest(r.at(t));
  }
  EXPECT_EQ(r.at(3.7).yaw[0], pieces[1].from.yaw);
  EXPECT_EQ(r.at(3.7).eta[0], pieces[1].from.eta);
}

TEST(RestToRest, RejectsEmptyGappedOverlappingZeroLengthPiecesAndPayloadChangesWhileMoving) {
  using Pieces = std::vector<RestToRestTrajectory::Piece>;
  EXPECT_THROW(RestToRestTrajectory(Pieces{}), std::invalid_argument);
  EXPECT_NO_THROW(RestToRestTrajectory{three_pieces()});
  auto broken = [](const std::function<void(Pieces&)>& edit) {
    Pieces pieces = three_pieces();
    edit(pieces);
    return pieces;
  };
  EXPECT_THROW(RestToRestTrajectory(broken([](Pieces& p) { p[2].t0 = 4.0 + 1e-9; })), std::invalid_argument);
  EXPECT_THROW(RestToRestTrajectory(broken([](Pieces& p) { p[1].t0 = 2.9; })), std::invalid_argument);
  EXPECT_THROW(RestToRestTrajectory(broken([](Pieces& p) {
                 p[0].t1 = p[0].t0;
                 p[1].t0 = p[0].t0;
               })),
               std::invalid_argument);
  EXPECT_THROW(RestToRestTrajectory(broken([](Pieces& p) {
                 p.resize(1);
                 p[0].t1 = 0.2;
               })),
               std::invalid_argument);
  // A payload change within a move: yaw or joints change with it.
  EXPECT_THROW(RestToRestTrajectory(broken([](Pieces& p) { p[1].to.yaw += 0.1; })), std::invalid_argument);
  EXPECT_THROW(RestToRestTrajectory(broken([](Pieces& p) { p[1].to.eta[1] += 0.1; })), std::invalid_argument);
  EXPECT_THROW(RestToRestTrajectory(broken([](Pieces& p) { p[0].to.payload = 0.3; })), std::invalid_argument);
  // Joint counts must agree.
  EXPECT_THROW(RestToRestTrajectory(broken([](Pieces& p) { p[2].to.eta = Eigen::Vector3d(0, 0, 0); })),
               std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// task_rest_to_rest on the paper's delivery scene

Scene paper_delivery() { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml"); }

Eigen::Matrix3d rpy_rotation(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Hover geometry from the scene description alone (standard DH as in scene.hpp), not the
// model's tree: the system CoM, total mass and the payload point in W.
struct HoverMasses {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();
  double mass = 0.0;
  Eigen::Vector3d payload_W = Eigen::Vector3d::Zero();
};

HoverMasses hover_masses(const Scene& scene, const TaskPoint& point, double payload) {
  const RobotDescription& robot = scene.robot;
  const Eigen::Matrix3d R_WB = rpy_rotation({0, 0, point.yaw});
  Eigen::Vector3d first_moment = robot.base.mass * point.xyz_W;  // B's origin is the base CoM
  double mass = robot.base.mass;
  Eigen::Matrix3d R = R_WB * rpy_rotation(robot.arm.mount.rpy);
  Eigen::Vector3d p = point.xyz_W + R_WB * robot.arm.mount.xyz;
  for (int i = 0; i < robot.dof(); ++i) {
    const LinkDescription& link = robot.arm.links[i];
    const Eigen::Matrix3d Rz = rpy_rotation({0, 0, point.q[i] + link.dh.theta});
    p += R * Rz * Eigen::Vector3d(link.dh.a, 0.0, link.dh.d);
    R = R * Rz * rpy_rotation({link.dh.alpha, 0, 0});
    first_moment += link.mass * (p + R * link.com_i);
    mass += link.mass;
  }
  HoverMasses out;
  out.payload_W = robot.dof() ? Eigen::Vector3d(p + R * robot.payload_offset_k)
                              : Eigen::Vector3d(point.xyz_W + R_WB * robot.payload_offset_k);
  out.mass = mass + payload;
  out.com = (first_moment + payload * out.payload_W) / out.mass;
  return out;
}

TEST(TaskRestToRest, IndependentHoverGeometryMatchesThePlanarArmByHandAndTheModel) {
  // The oracle itself, checked once by hand: the arm swings in the base x-z plane 5 cm below
  // the base CoM, so the tip is at (X, 0, Y - 0.05) in B with X, Y the planar 2-link tip.
  const Scene scene = paper_delivery();
  const TaskPoint& via = scene.task.via.at(0);
  const double q1 = via.q[0], q2 = via.q[1];
  const Eigen::Vector3d tip_B(0.25 * std::cos(q1) + 0.2 * std::cos(q1 + q2), 0.0,
                              -0.05 + 0.25 * std::sin(q1) + 0.2 * std::sin(q1 + q2));
  const HoverMasses h = hover_masses(scene, via, 0.5);
  // 1e-7: the scene's mount roll is 1.5707963, not pi/2.
  EXPECT_LT((h.payload_W - (via.xyz_W + rpy_rotation({0, 0, via.yaw}) * tip_B)).norm(), 1e-7);
  EXPECT_DOUBLE_EQ(h.mass, 2.7 + 0.25 + 0.25 + 0.5);
  // And the model's system_com_W agrees (a second, dependent route).
  Model model = make_model(scene);
  for (double payload : {0.0, 0.5}) {
    set_payload_mass(model, payload);
    for (const TaskPoint* point : {&scene.task.start, &via, &scene.task.goal})
      EXPECT_LT((system_com_W(model, hover_state(*point)) - hover_masses(scene, *point, payload).com).norm(), 1e-12);
  }
}

TEST(TaskRestToRest, StartsAndEndsAtTheHoverCoMsAtRest) {
  const Scene scene = paper_delivery();
  const RestToRestTrajectory r = task_rest_to_rest(scene);
  EXPECT_EQ(r.dof(), 2);
  EXPECT_EQ(r.start_time(), 0.0);
  const FlatOutputs start = r.at(r.start_time()), end = r.at(r.end_time());
  EXPECT_LT((start.c[0] - hover_masses(scene, scene.task.start, 0.0).com).norm(), 1e-12);
  EXPECT_LT((end.c[0] - hover_masses(scene, scene.task.goal, 0.5).com).norm(), 1e-12);
  EXPECT_NEAR(start.yaw[0], 0.0, 1e-15);
  EXPECT_NEAR(end.yaw[0], 1.0, 1e-12);
  EXPECT_EQ(start.eta[0], scene.task.start.q);
  EXPECT_EQ(end.eta[0], scene.task.goal.q);
  expect_exactly_at_rest(start);
  expect_exactly_at_rest(end);
  EXPECT_EQ(r.payload_at(r.start_time()), 0.0);
  EXPECT_EQ(r.payload_at(r.end_time()), 0.5);
  // The CoM is not the base position (the arm hangs forward and down), so a hover point
  // taken at the base would show.
  EXPECT_GT((start.c[0] - scene.task.start.xyz_W).norm(), 0.02);
}

// The parcel is picked up at the via point's hover: exactly one event, inside the dwell,
// where the CoM jumps by what the parcel's mass at the tip implies, while the base (what the
// flatness map puts back) stays at the via point.
TEST(TaskRestToRest, GraspJumpsTheCoMByTheParcelMomentAndKeepsTheBaseStill) {
  const Scene scene = paper_delivery();
  const TaskTrajectoryOptions options;
  const RestToRestTrajectory r = task_rest_to_rest(scene, options);
  const TaskPoint& via = scene.task.via.at(0);
  ASSERT_EQ(r.payload_events().size(), 1u);
  const double event = r.payload_events()[0];
  // The dwell: the interval around the event where the robot hovers at the via point.
  ASSERT_EQ(r.pieces().size(), 3u);
  const double d0 = r.pieces()[1].t0, d1 = r.pieces()[1].t1;
  EXPECT_NEAR(d1 - d0, options.dwell, 1e-12);
  EXPECT_NEAR(event, 0.5 * (d0 + d1), 1e-12);
  for (int i = 0; i <= 100; ++i) {
    const FlatOutputs f = r.at(d0 + (d1 - d0) * i / 100.0);
    expect_exactly_at_rest(f);
    EXPECT_NEAR(f.yaw[0], via.yaw, 1e-12);
    EXPECT_EQ(f.eta[0], via.q);
  }
  EXPECT_EQ(r.payload_at(event - 1e-9), 0.0);
  EXPECT_EQ(r.payload_at(event), 0.5);

  const HoverMasses before = hover_masses(scene, via, 0.0), after = hover_masses(scene, via, 0.5);
  const Eigen::Vector3d c_old = r.at(event - 1e-9).c[0], c_new = r.at(event).c[0];
  EXPECT_LT((c_old - before.com).norm(), 1e-12);
  EXPECT_LT((c_new - after.com).norm(), 1e-12);
  // m_new c_new = m_old c_old + m_parcel p_parcel.
  EXPECT_LT((3.7 * c_new - (3.2 * c_old + 0.5 * after.payload_W)).norm(), 1e-12);
  EXPECT_GT((c_new - c_old).norm(), 0.05);  // a real jump, 0.5/3.7 of the tip's offset

  Model model = make_model(scene);
  for (double t : {d0, event - 1e-6, event - 1e-12, event, event + 1e-6, d1 - 1e-9}) {
    set_payload_mass(model, r.payload_at(t));
    const FlatnessMap map = flatness_map(model, r.at(t));
    ASSERT_EQ(map.singularity, Singularity::None) << t;
    EXPECT_LT((map.p_WB - via.xyz_W).norm(), 1e-9) << t;
    EXPECT_LT(map.v_W.norm(), 1e-9) << t;
  }
}

// Pick up at one via point, drop at the next: each event at its dwell's midpoint, the CoM
// jumping by the moment of the mass gained (+0.5 kg at the tip) or lost (-0.5 kg), the base
// still; a via point that names no payload keeps it, with no event and an unchanged CoM.
TEST(TaskRestToRest, GraspThenReleaseAtTwoViaPointsAndAViaPointWithoutPayloadHasNoEvent) {
  Scene scene = paper_delivery();
  TaskPoint drop;
  drop.xyz_W = {2.0, 2.5, 1.3};
  drop.yaw = 0.8;
  drop.q = Eigen::Vector2d(-0.8, 0.4);
  drop.payload = 0.0;
  scene.task.via.push_back(drop);
  const TaskTrajectoryOptions options;
  const RestToRestTrajectory r = task_rest_to_rest(scene, options);
  ASSERT_EQ(r.pieces().size(), 5u);
  ASSERT_EQ(r.payload_events().size(), 2u);
  const double payloads[] = {0.0, 0.5, 0.0};
  Model model = make_model(scene);
  for (int e = 0; e < 2; ++e) {
    const RestToRestTrajectory::Piece& dwell = r.pieces()[1 + 2 * e];
    const TaskPoint& via = scene.task.via[e];
    const double event = r.payload_events()[e];
    EXPECT_NEAR(dwell.t1 - dwell.t0, options.dwell, 1e-12);
    EXPECT_NEAR(event, 0.5 * (dwell.t0 + dwell.t1), 1e-12);
    EXPECT_EQ(r.payload_at(event - 1e-9), payloads[e]);
    EXPECT_EQ(r.payload_at(event), payloads[e + 1]);
    const HoverMasses before = hover_masses(scene, via, payloads[e]), after = hover_masses(scene, via, payloads[e + 1]);
    const Eigen::Vector3d c_old = r.at(event - 1e-9).c[0], c_new = r.at(event).c[0];
    EXPECT_LT((c_old - before.com).norm(), 1e-12) << e;
    EXPECT_LT((c_new - after.com).norm(), 1e-12) << e;
    EXPECT_LT((after.mass * c_new - before.mass * c_old - (payloads[e + 1] - payloads[e]) * after.payload_W).norm(),
              1e-12)
        << e;
    for (double t : {event - 1e-9, event}) {
      set_payload_mass(model, r.payload_at(t));
      EXPECT_LT((flatness_map(model, r.at(t)).p_WB - via.xyz_W).norm(), 1e-9) << e << " " << t;
    }
  }
  EXPECT_EQ(r.payload_at(r.end_time()), 0.0);
  EXPECT_LT((r.at(r.end_time()).c[0] - hover_masses(scene, scene.task.goal, 0.0).com).norm(), 1e-12);

  // The same first via point naming no payload: nothing is picked up.
  Scene plain = paper_delivery();
  plain.task.via[0].payload.reset();
  const RestToRestTrajectory q = task_rest_to_rest(plain, options);
  EXPECT_TRUE(q.payload_events().empty());
  EXPECT_EQ(q.payload_at(q.end_time()), 0.0);
  ASSERT_EQ(q.pieces().size(), 3u);
  const double d0 = q.pieces()[1].t0, d1 = q.pieces()[1].t1;
  EXPECT_NEAR(d1 - d0, options.dwell, 1e-12);
  const Eigen::Vector3d c_via = hover_masses(plain, plain.task.via[0], 0.0).com;
  for (double t : {d0, 0.5 * (d0 + d1), d1 - 1e-9}) {
    EXPECT_LT((q.at(t).c[0] - c_via).norm(), 1e-12) << t;
    expect_exactly_at_rest(q.at(t));
  }
  EXPECT_LT((q.at(q.end_time()).c[0] - hover_masses(plain, plain.task.goal, 0.0).com).norm(), 1e-12);
}

// Each leg turns by the wrapped difference, |delta yaw| <= pi, from the unwrapped yaw reached
// so far; the flat yaw is continuous, so the goal is reached modulo 2 pi.
TEST(TaskRestToRest, YawTurnsTheShortWayOnEveryLeg) {
  struct Case {
    double start, via, goal;
    double via_unwrapped, goal_unwrapped;
  };
  // Goal at start + 2 pi - 0.1: the second leg turns 0.5 -> -0.1 (by -0.6, not +5.68), so
  // the whole task turns by -0.1. Across +-pi: 3.0 -> -3.0 is +0.283 (to 2 pi - 3), then to
  // 1.0 from there is -2.283.
  const Case cases[] = {{0.0, 0.5, 2 * M_PI - 0.1, 0.5, -0.1}, {3.0, -3.0, 1.0, 2 * M_PI - 3.0, 1.0}};
  for (const Case& c : cases) {
    Scene scene = paper_delivery();
    scene.task.start.yaw = c.start;
    scene.task.via.at(0).yaw = c.via;
    scene.task.goal.yaw = c.goal;
    const RestToRestTrajectory r = task_rest_to_rest(scene);
    ASSERT_EQ(r.pieces().size(), 3u);
    const double via_yaw = r.at(r.pieces()[1].t0).yaw[0], end_yaw = r.at(r.end_time()).yaw[0];
    EXPECT_NEAR(r.at(0.0).yaw[0], c.start, 1e-15);
    EXPECT_NEAR(via_yaw, c.via_unwrapped, 1e-12) << c.goal;
    EXPECT_NEAR(end_yaw, c.goal_unwrapped, 1e-12) << c.goal;
    EXPECT_LE(std::abs(via_yaw - c.start), M_PI);
    EXPECT_LE(std::abs(end_yaw - via_yaw), M_PI);
    // Yaw monotone within each leg (a straight move) and constant across the dwell.
    for (std::size_t i : {std::size_t{0}, std::size_t{2}}) {
      const RestToRestTrajectory::Piece& p = r.pieces()[i];
      const double sign = p.to.yaw > p.from.yaw ? 1.0 : -1.0;
      for (int k = 1; k < 100; ++k) EXPECT_GE(sign * r.at(p.t0 + (p.t1 - p.t0) * k / 100.0).yaw[1], 0.0);
    }
    EXPECT_NEAR(r.at(r.pieces()[1].t1).yaw[0], via_yaw, 1e-15);
  }
}

// The ratios of each move's peaks to their bounds: CoM acceleration, yaw rate, joint rates,
// and min_move_time / duration.
struct MoveRatios {
  double duration = 0.0;
  double acceleration = 0.0, yaw_rate = 0.0, joint_rate = 0.0, min_time = 0.0;
  double largest() const { return std::max({acceleration, yaw_rate, joint_rate, min_time}); }
  // The same move made `dt` shorter: the acceleration scales as 1/T^2, the rest as 1/T.
  MoveRatios shorter_by(double dt) const {
    const double f = duration / (duration - dt);
    return {duration - dt, acceleration * f * f, yaw_rate * f, joint_rate * f, min_time * f};
  }
};

std::vector<MoveRatios> move_ratios(const Scene& scene, const TaskTrajectoryOptions& o, const RestToRestTrajectory& r) {
  std::vector<MoveRatios> out;
  EXPECT_EQ(r.pieces().size(), 3u);
  for (std::size_t i : {std::size_t{0}, std::size_t{2}}) {
    const double t0 = r.pieces()[i].t0, t1 = r.pieces()[i].t1;
    MoveRatios m;
    m.duration = t1 - t0;
    m.acceleration = maximize([&](double t) { return r.at(t).c[2].norm(); }, t0, t1) / o.max_acceleration;
    m.yaw_rate = maximize([&](double t) { return std::abs(r.at(t).yaw[1]); }, t0, t1) / o.max_yaw_rate;
    for (int j = 0; j < scene.robot.dof(); ++j) {
      const double bound = o.joint_rate_fraction * scene.robot.arm.links[j].limits.dq_max;
      m.joint_rate =
          std::max(m.joint_rate, maximize([&](double t) { return std::abs(r.at(t).eta[1][j]); }, t0, t1) / bound);
    }
    m.min_time = o.min_move_time / (t1 - t0);
    out.push_back(m);
  }
  return out;
}

enum class Binding { Any, Acceleration, YawRate, JointRate, MinTime };

struct OptionsCase {
  const char* name;
  TaskTrajectoryOptions options;
  Binding binding;
};

std::vector<OptionsCase> option_cases() {
  std::vector<OptionsCase> cases;
  cases.push_back({"defaults", {}, Binding::Any});
  TaskTrajectoryOptions o;
  o.max_acceleration = 0.05;
  cases.push_back({"slow acceleration", o, Binding::Acceleration});
  o = {};
  o.max_yaw_rate = 0.05;
  cases.push_back({"slow yaw", o, Binding::YawRate});
  o = {};
  o.joint_rate_fraction = 0.02;
  o.dwell = 0.4;
  cases.push_back({"slow joints", o, Binding::JointRate});
  o = {};
  o.min_move_time = 30.0;
  cases.push_back({"long minimum", o, Binding::MinTime});
  return cases;
}

// No bound is exceeded by more than `tolerance` (relative) anywhere along a move (peaks
// found by dense sampling and golden-section refinement).
void expect_bounds_held(double tolerance) {
  const Scene scene = paper_delivery();
  for (const OptionsCase& c : option_cases()) {
    const RestToRestTrajectory r = task_rest_to_rest(scene, c.options);
    EXPECT_NEAR(r.pieces()[1].t1 - r.pieces()[1].t0, c.options.dwell, 1e-12) << c.name;
    int move = 0;
    for (const MoveRatios& m : move_ratios(scene, c.options, r)) {
      EXPECT_LE(m.acceleration - 1.0, tolerance) << c.name << " move " << move;
      EXPECT_LE(m.yaw_rate - 1.0, tolerance) << c.name << " move " << move;
      EXPECT_LE(m.joint_rate - 1.0, tolerance) << c.name << " move " << move;
      EXPECT_LE(m.min_time, 1.0 + 1e-12) << c.name << " move " << move;
      ++move;
    }
  }
}

// Move times are the shortest within the options: on each move some bound would be broken
// if it were 10 ms shorter (task_rest_to_rest rounds move times up to whole 10 ms so that
// files sampled at 10 ms end on a sample; without the rounding the bound is met exactly),
// and under each restrictive option, that one.
TEST(TaskRestToRest, EveryMoveIsAsShortAsItsBindingBoundAllows) {
  const Scene scene = paper_delivery();
  for (const OptionsCase& c : option_cases()) {
    const RestToRestTrajectory r = task_rest_to_rest(scene, c.options);
    int move = 0;
    for (const MoveRatios& m : move_ratios(scene, c.options, r)) {
      const MoveRatios s = m.shorter_by(0.01);
      EXPECT_GT(s.largest(), 1.0) << c.name << " move " << move << " of " << m.duration << " s: acceleration "
                                  << m.acceleration << " yaw " << m.yaw_rate << " joints " << m.joint_rate
                                  << " time " << m.min_time;
      EXPECT_GT(m.largest(), 0.99) << c.name << " move " << move;
      const double bound = c.binding == Binding::Acceleration ? s.acceleration
                           : c.binding == Binding::YawRate    ? s.yaw_rate
                           : c.binding == Binding::JointRate  ? s.joint_rate
                           : c.binding == Binding::MinTime    ? s.min_time
                                                              : s.largest();
      EXPECT_GT(bound, 1.0) << c.name << " move " << move;
      ++move;
    }
  }
}

// The bounds hold to 1e-6 relative.
TEST(TaskRestToRest, NoMoveExceedsItsAccelerationYawRateOrJointRateBound) { expect_bounds_held(1e-6); }

// The same to 1e-9 relative (the header: "the shortest that keep the peaks within the
// options"), with max |s''| in closed form.
TEST(TaskRestToRest, NoMoveExceedsItsBoundsBeyondRounding) { expect_bounds_held(1e-9); }

// An acceleration-limited move whose exact shortest time lies just above a 10 ms multiple
// (by 2.5e-9 relative) must be rounded up past it. max |s''| is taken from its closed form.
// (Found by this test: a sampled max |s''| once gave move times 5e-9 short.)
TEST(TaskRestToRest, AccelerationLimitedMoveJustAboveTheTenMillisecondGridStaysWithinTheBound) {
  const Scene scene = paper_delivery();
  const double distance =
      (hover_masses(scene, scene.task.via[0], 0.0).com - hover_masses(scene, scene.task.start, 0.0).com).norm();
  const double s2 = smoothstep_peak_acceleration();
  TaskTrajectoryOptions options;
  options.max_acceleration = s2 * distance / (3.0 * 3.0 * (1.0 + 5e-9));  // exact time 3 (1 + 2.5e-9) s
  const RestToRestTrajectory r = task_rest_to_rest(scene, options);
  const RestToRestTrajectory::Piece& move = r.pieces().at(0);
  ASSERT_LT(2.4609375 * 0.5 / options.max_yaw_rate, 3.0);  // acceleration is the binding bound
  const double peak = maximize([&](double t) { return r.at(t).c[2].norm(); }, move.t0, move.t1);
  EXPECT_GE(move.t1 - move.t0, 3.0 * (1.0 + 2.4e-9));
  EXPECT_LE(peak / options.max_acceleration - 1.0, 1e-9);
}


// ---------------------------------------------------------------------------------------
// sample_flat_outputs: the plan's flat.csv

FlatKnot rest_knot(const Eigen::Vector3d& before, const Eigen::Vector3d& after, double yaw, const Eigen::Vector2d& eta,
                   double payload) {
  FlatKnot k;
  k.c_before = before;
  k.c_after = after;
  k.yaw = yaw;
  k.eta = eta;
  k.payload = payload;
  k.rest = true;
  return k;
}

// Start, a grasp at t = 1.3 s (the CoM shifts by 3 cm with the parcel), goal at 3.4 s.
PolynomialFlatTrajectory grasp_trajectory(double t0, bool grasp = true) {
  const Eigen::Vector3d c0(0.1, -0.2, 1.0), c1(0.9, 0.3, 1.4), c1_after(0.93, 0.3, 1.37), c2(1.5, 1.1, 1.2);
  const double payload = grasp ? 0.5 : 0.0;
  return minimum_snap_trajectory({rest_knot(c0, c0, 0.0, {-1.2, 0.6}, 0.0),
                                  rest_knot(c1, grasp ? c1_after : c1, 0.4, {-0.8, 0.9}, payload),
                                  rest_knot(c2, c2, -0.3, {-1.0, 0.2}, payload)},
                                 {1.3, 2.1}, t0);
}

bool same_outputs(const FlatOutputs& a, const FlatOutputs& b) {
  for (int d = 0; d < 5; ++d)
    if (a.c[d] != b.c[d]) return false;
  for (int d = 0; d < 3; ++d)
    if (a.yaw[d] != b.yaw[d] || a.eta[d] != b.eta[d]) return false;
  return true;
}

TEST(SampleFlatOutputs, WithoutAPayloadChangeTheTimesAreTheTrajectoryFilesAndTheValuesThePolynomials) {
  const PolynomialFlatTrajectory traj = grasp_trajectory(0.25, false);
  const double dt = 0.007;
  const std::vector<FlatOutputSample> samples = sample_flat_outputs(traj, dt);
  const long steps = static_cast<long>(std::ceil(3.4 / dt));  // 486: 3.4 / 0.007 is not whole
  ASSERT_EQ(samples.size(), static_cast<std::size_t>(steps + 1));
  const double step = (traj.end_time() - traj.start_time()) / static_cast<double>(steps);  // as sample_trajectory
  for (long i = 0; i < steps; ++i) {
    const FlatOutputSample& s = samples[static_cast<std::size_t>(i)];
    EXPECT_EQ(s.t, 0.25 + static_cast<double>(i) * step) << i;
    EXPECT_EQ(s.payload, 0.0);
    EXPECT_TRUE(same_outputs(s.sigma, traj.at(s.t))) << s.t;
  }
  EXPECT_EQ(samples.back().t, traj.end_time());
  EXPECT_LE(step, dt);
  EXPECT_THROW(sample_flat_outputs(traj, 0.0), std::invalid_argument);
  EXPECT_THROW(sample_flat_outputs(traj, std::nan("")), std::invalid_argument);
}

// A payload change is an instant: its time twice, the hover with the old payload and the old
// CoM, then the new; each phase on its own uniform grid ending at its end.
TEST(SampleFlatOutputs, APayloadChangeIsAnInstantBetweenTwoUniformPhases) {
  const PolynomialFlatTrajectory traj = grasp_trajectory(0.0);
  const double dt = 0.01;
  const std::vector<FlatOutputSample> samples = sample_flat_outputs(traj, dt);
  std::vector<std::size_t> repeats;
  for (std::size_t i = 1; i < samples.size(); ++i)
    if (samples[i].t == samples[i - 1].t) repeats.push_back(i);
  ASSERT_EQ(repeats.size(), 1u);
  const std::size_t j = repeats[0];
  EXPECT_EQ(j, 131u);  // 130 intervals of 0.01 s in the first phase
  EXPECT_EQ(samples[j].t, traj.payload_events().at(0));
  EXPECT_NEAR(samples[j].t, 1.3, 1e-15);
  EXPECT_EQ(samples[j - 1].payload, 0.0);
  EXPECT_EQ(samples[j].payload, 0.5);
  EXPECT_LT((samples[j - 1].sigma.c[0] - Eigen::Vector3d(0.9, 0.3, 1.4)).norm(), 1e-12);
  EXPECT_LT((samples[j].sigma.c[0] - Eigen::Vector3d(0.93, 0.3, 1.37)).norm(), 1e-12);
  EXPECT_TRUE(at_rest(samples[j - 1].sigma, 1e-9));
  EXPECT_TRUE(at_rest(samples[j].sigma, 1e-9));
  for (std::size_t i = 1; i < samples.size(); ++i) {
    if (i == j) continue;
    const double phase_step = i < j ? 1.3 / 130.0 : 2.1 / 210.0;
    EXPECT_NEAR(samples[i].t - samples[i - 1].t, phase_step, 1e-12) << i;
    EXPECT_EQ(samples[i].payload, i < j ? 0.0 : 0.5);
  }
  EXPECT_EQ(samples.back().t, traj.end_time());
  EXPECT_EQ(samples.size(), 131u + 211u);

  // Read back as a sampled trajectory, each phase is the polynomials again (degree 9 in c,
  // 5 in yaw and joints by their minimum-jerk fit: the Hermite pieces' own degrees), but for
  // rounding, which rebuilding the d-th derivative from samples h = 0.01 s apart amplifies by
  // h^-d (an approximation error would not grow by 1/h per order); the payload switches at
  // the event.
  const SampledFlatTrajectory sampled(samples);
  ASSERT_EQ(sampled.payload_events(), std::vector<double>{samples[j].t});
  EXPECT_EQ(sampled.payload_at(1.3 - 1e-9), 0.0);
  EXPECT_EQ(sampled.payload_at(samples[j].t), 0.5);
  std::array<double, 5> worst_c{};  // relative to the largest magnitude of each derivative
  double worst_angles = 0.0;
  std::array<double, 5> c_scale{};
  std::array<double, 3> angle_scale{};
  for (const FlatOutputSample& f : samples) {
    for (int d = 0; d < 5; ++d) c_scale[d] = std::max(c_scale[d], f.sigma.c[d].norm());
    for (int d = 0; d < 3; ++d) angle_scale[d] = std::max({angle_scale[d], std::abs(f.sigma.yaw[d]), f.sigma.eta[d].norm()});
  }
  for (double t = 0.0013; t < 3.4; t += 0.00377) {
    const FlatOutputs a = sampled.at(t), b = traj.at(t);
    for (int d = 0; d < 5; ++d) worst_c[d] = std::max(worst_c[d], (a.c[d] - b.c[d]).norm() / c_scale[d]);
    for (int d = 0; d < 3; ++d)
      worst_angles = std::max({worst_angles, std::abs(a.yaw[d] - b.yaw[d]) / angle_scale[d],
                               (a.eta[d] - b.eta[d]).norm() / angle_scale[d]});
  }
  for (int d = 0; d < 5; ++d) EXPECT_LT(worst_c[d], 1e-12 * std::pow(100.0, d)) << "c^(" << d << ")";
  EXPECT_LT(worst_angles, 1e-9);
  EXPECT_LT((sampled.at(samples[j].t).c[0] - Eigen::Vector3d(0.93, 0.3, 1.37)).norm(), 1e-12);
  EXPECT_LT((sampled.at(1.3 - 1e-9).c[0] - Eigen::Vector3d(0.9, 0.3, 1.4)).norm(), 1e-8);

  // The file keeps every bit, the repeated time included.
  const std::string path = (std::filesystem::temp_directory_path() / "amflat_flat_phases.csv").string();
  write_flat_output_csv(path, samples);
  const std::vector<FlatOutputSample> back = read_flat_output_csv(path, 2);
  ASSERT_EQ(back.size(), samples.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].t, samples[i].t);
    EXPECT_EQ(back[i].payload, samples[i].payload);
    EXPECT_TRUE(same_outputs(back[i].sigma, samples[i].sigma)) << i;
  }
  std::filesystem::remove(path);
}

// A time repeats only at a payload change, and the new phase is uniform on its own grid.
TEST(SampleFlatOutputs, TheReaderRefusesARepeatedTimeWithoutAChangeAndAnUnevenPhase) {
  const std::vector<FlatOutputSample> samples = sample_flat_outputs(grasp_trajectory(0.0), 0.01);
  const std::string path = (std::filesystem::temp_directory_path() / "amflat_flat_phases_bad.csv").string();
  auto message = [&](const std::vector<FlatOutputSample>& rows) {
    write_flat_output_csv(path, rows);
    try {
      read_flat_output_csv(path, 2);
    } catch (const CsvError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  std::vector<FlatOutputSample> same = samples;
  same[131].payload = 0.0;  // the repeated row without a change
  EXPECT_NE(message(same).find(":133: column 't': times must increase"), std::string::npos) << message(same);
  std::vector<FlatOutputSample> uneven = samples;
  uneven[140].t -= 0.002;
  const std::string m = message(uneven);
  EXPECT_NE(m.find("uniformly spaced"), std::string::npos) << m;
  EXPECT_NE(m.find("since the payload change at t = 1.3 s"), std::string::npos) << m;
  // A SampledFlatTrajectory takes the instant only at a change.
  EXPECT_THROW(SampledFlatTrajectory{same}, std::invalid_argument);
  // The instant is a hover: moving there, or turning a joint, is refused (flatmap would map it).
  std::vector<FlatOutputSample> moving = samples;
  moving[131].sigma.c[1].x() = 0.2;
  EXPECT_NE(message(moving).find(":133: column 't': a payload change at an instant must be a hover"), std::string::npos)
      << message(moving);
  std::vector<FlatOutputSample> turned = samples;
  turned[131].sigma.eta[0][1] += 0.1;
  EXPECT_NE(message(turned).find("must be a hover"), std::string::npos) << message(turned);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace amflat
