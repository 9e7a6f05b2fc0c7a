// The rotor actuation model: its wrench polytope against an LP over the rotor thrusts (ALGLIB's
// dual simplex) and against the zonotope's corners and support function, its allocation against
// ALGLIB's QP solver and hand-solved hovers, and its errors on impossible layouts.
#include "amflat/model/rotor_actuation.hpp"

#include <optimization.h>  // ALGLIB

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

namespace amflat {
namespace {

using Spin = RotorDescription::Spin;
constexpr double kPi = 3.14159265358979323846;

RotorDescription rotor(double x, double y, double z, Spin spin, double f_min, double f_max, double c) {
  RotorDescription r;
  r.xyz_B = Eigen::Vector3d(x, y, z);
  r.spin = spin;
  r.thrust_min = f_min;
  r.thrust_max = f_max;
  r.torque_coefficient = c;
  return r;
}

// n rotors on a circle at the given angles, spins alternating from Cw.
std::vector<RotorDescription> ring(const std::vector<double>& angles_deg, const std::vector<double>& arms, double f_max,
                                   double c) {
  std::vector<RotorDescription> rotors;
  for (std::size_t i = 0; i < angles_deg.size(); ++i) {
    const double a = angles_deg[i] * kPi / 180.0;
    rotors.push_back(rotor(arms[i] * std::cos(a), arms[i] * std::sin(a), 0.0, i % 2 == 0 ? Spin::Cw : Spin::Ccw, 0.0,
                           f_max, c));
  }
  return rotors;
}

// 450 mm quad X: arm 0.225 m, [0, 8] N, c = 0.013 m.
std::vector<RotorDescription> quad_x() {
  return ring({45, 135, 225, 315}, std::vector<double>(4, 0.225), 8.0, 0.013);
}
// 680 mm hexacopter, arms every 60 degrees: arm 0.34 m, [0, 15] N, c = 0.016 m.
std::vector<RotorDescription> regular_hex() {
  return ring({0, 60, 120, 180, 240, 300}, std::vector<double>(6, 0.34), 15.0, 0.016);
}
// A hexacopter with bent arms of unequal length (a folded or damaged frame).
std::vector<RotorDescription> irregular_hex() {
  std::vector<RotorDescription> r =
      ring({5, 58, 127, 181, 236, 297}, {0.34, 0.32, 0.36, 0.33, 0.35, 0.31}, 15.0, 0.016);
  r[2].thrust_max = 13.0;  // a weaker motor
  r[4].torque_coefficient = 0.018;
  return r;
}
// 1000 mm-class octocopter: arm 0.5 m, [0, 20] N, c = 0.018 m.
std::vector<RotorDescription> octo() {
  return ring({0, 45, 90, 135, 180, 225, 270, 315}, std::vector<double>(8, 0.5), 20.0, 0.018);
}
// Coaxial X8: a quad X frame (arm 0.3 m) with two rotors per arm, 0.06 m apart in z and of
// opposite spin; the lower rotor works in the upper one's wake and gives less thrust.
std::vector<RotorDescription> coaxial_x8() {
  std::vector<RotorDescription> rotors;
  const double angles[] = {45, 135, 225, 315};
  for (int i = 0; i < 4; ++i) {
    const double a = angles[i] * kPi / 180.0, x = 0.3 * std::cos(a), y = 0.3 * std::sin(a);
    const Spin top = i % 2 == 0 ? Spin::Cw : Spin::Ccw, bottom = i % 2 == 0 ? Spin::Ccw : Spin::Cw;
    rotors.push_back(rotor(x, y, 0.03, top, 0.0, 12.0, 0.014));
    rotors.push_back(rotor(x, y, -0.03, bottom, 0.0, 9.5, 0.014));
  }
  return rotors;
}

struct Layout {
  std::string name;
  std::vector<RotorDescription> rotors;
  double reserve;
};

std::vector<Layout> layouts() {
  return {{"quad X", quad_x(), 0.0},           {"regular hex", regular_hex(), 0.0},
          {"irregular hex", irregular_hex(), 0.0}, {"octo", octo(), 0.0},
          {"coaxial X8", coaxial_x8(), 0.0},   {"hex with reserve", regular_hex(), 0.1}};
}

// The smallest s such that some f with A f = w lies in [f_min - s range, f_max + s range],
// by ALGLIB's dual simplex. w is reachable iff s <= 0, so this is the LP feasibility of
// {A f = w, f_min <= f <= f_max} with a number instead of a yes/no: always feasible (A has rank
// 4), and unlike a phase-1 answer it has no feasibility tolerance of its own.
class GaugeLp {
 public:
  explicit GaugeLp(const RotorActuation& actuation)
      : n_(actuation.rotors()), A_(actuation.A()), lo_(actuation.rotor_min()), hi_(actuation.rotor_max()) {
    alglib::minlpcreate(n_ + 1, state_);
    alglib::real_1d_array cost, bl, bu;
    cost.setlength(n_ + 1);
    bl.setlength(n_ + 1);
    bu.setlength(n_ + 1);
    for (int i = 0; i <= n_; ++i) cost(i) = 0.0, bl(i) = alglib::fp_neginf, bu(i) = alglib::fp_posinf;
    cost(n_) = 1.0;
    bl(n_) = -0.5;  // the box shrinks to its centre
    bu(n_) = 100.0;
    alglib::minlpsetcost(state_, cost);
    alglib::minlpsetbc(state_, bl, bu);
    alglib::minlpsetalgodss(state_, 1e-12);  // the default (0: automatic) leaves s off by ~5e-7
    const int rows = 4 + 2 * n_;
    a_.setlength(rows, n_ + 1);
    al_.setlength(rows);
    au_.setlength(rows);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c <= n_; ++c) a_(r, c) = 0.0;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < n_; ++c) a_(r, c) = A_(r, c);
    for (int i = 0; i < n_; ++i) {
      const double range = hi_[i] - lo_[i];
      a_(4 + 2 * i, i) = 1.0, a_(4 + 2 * i, n_) = range;  // f_i + s range_i >= f_min_i
      al_(4 + 2 * i) = lo_[i], au_(4 + 2 * i) = alglib::fp_posinf;
      a_(5 + 2 * i, i) = 1.0, a_(5 + 2 * i, n_) = -range;  // f_i - s range_i <= f_max_i
      al_(5 + 2 * i) = alglib::fp_neginf, au_(5 + 2 * i) = hi_[i];
    }
  }

  struct Result {
    bool solved;
    double s;
    Eigen::VectorXd f;
  };
  Result solve(const Eigen::Vector4d& w) {
    for (int r = 0; r < 4; ++r) al_(r) = au_(r) = w[r];
    alglib::minlpsetlc2dense(state_, a_, al_, au_, 4 + 2 * n_);
    alglib::minlpoptimize(state_);
    alglib::real_1d_array x;
    alglib::minlpreport rep;
    alglib::minlpresults(state_, x, rep);
    Result out{rep.terminationtype > 0 && rep.terminationtype < 5, x(n_), Eigen::VectorXd(n_)};
    for (int i = 0; i < n_; ++i) out.f[i] = x(i);
    return out;
  }

 private:
  int n_;
  Eigen::Matrix<double, 4, Eigen::Dynamic> A_;
  Eigen::VectorXd lo_, hi_;
  alglib::minlpstate state_;
  alglib::real_2d_array a_;
  alglib::real_1d_array al_, au_;
};

// The same gauge from H: the box scaled by (1 + 2 s) about its centre maps to the polytope scaled
// by (1 + 2 s) about c = A f_mid, so s = max_j (H_j (w - c) / (h_j - H_j c) - 1) / 2.
double gauge_from_polytope(const RotorActuation& actuation, const Eigen::Vector4d& w) {
  const WrenchPolytope& P = actuation.polytope();
  const Eigen::Vector4d c = actuation.A() * (0.5 * (actuation.rotor_min() + actuation.rotor_max()));
  const Eigen::VectorXd num = P.H * (w - c), den = P.h - P.H * c;
  return 0.5 * ((num.array() / den.array()).maxCoeff() - 1.0);
}

Eigen::VectorXd uniform_thrusts(std::mt19937& rng, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                                double beyond) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd f(lo.size());
  for (Eigen::Index i = 0; i < f.size(); ++i) {
    const double range = hi[i] - lo[i];
    f[i] = lo[i] - beyond * range + unit(rng) * (1.0 + 2.0 * beyond) * range;
  }
  return f;
}

// Wrenches around and beyond the polytope: half from thrusts up to 30% beyond the ranges plus a
// perturbation, half within 1e-6 .. 1e-1 of a random facet on either side of it.
Eigen::Vector4d sample_wrench(std::mt19937& rng, const RotorActuation& actuation) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  const Eigen::VectorXd &lo = actuation.rotor_min(), &hi = actuation.rotor_max();
  if (unit(rng) < 0.5) {
    const Eigen::Vector4d scale(0.05 * (actuation.thrust_max() - actuation.thrust_min()), 0.1, 0.1, 0.02);
    Eigen::Vector4d noise(normal(rng), normal(rng), normal(rng), normal(rng));
    return actuation.A() * uniform_thrusts(rng, lo, hi, 0.3) + (unit(rng) < 0.5 ? 0.0 : 1.0) * scale.cwiseProduct(noise);
  }
  const WrenchPolytope& P = actuation.polytope();
  const int row = std::uniform_int_distribution<int>(0, static_cast<int>(P.h.size()) - 1)(rng);
  Eigen::VectorXd f = uniform_thrusts(rng, lo, hi, 0.0);
  for (int i : P.at_max[static_cast<std::size_t>(row)]) f[i] = hi[i];
  for (int i : P.at_min[static_cast<std::size_t>(row)]) f[i] = lo[i];
  const double offset = std::pow(10.0, -6.0 + 5.0 * unit(rng)) * (unit(rng) < 0.5 ? -1.0 : 1.0);
  return actuation.A() * f + offset * P.H.row(row).transpose();
}

TEST(RotorActuation, PolytopeAgreesWithTheThrustLp) {
  std::mt19937 rng(20240611);
  const int samples_per_layout = 20000;  // 120000 over the six layouts
  for (const Layout& layout : layouts()) {
    SCOPED_TRACE(layout.name);
    const RotorActuation actuation(layout.rotors, layout.reserve);
    GaugeLp lp(actuation);
    const Eigen::VectorXd range = actuation.rotor_max() - actuation.rotor_min();
    int inside = 0, outside = 0, near = 0, disagreements = 0, lp_failures = 0;
    double worst_gauge_error = 0.0, worst_residual = 0.0, worst_overclaim = -1.0;
    for (int k = 0; k < samples_per_layout; ++k) {
      const Eigen::Vector4d w = sample_wrench(rng, actuation);
      const double m = actuation.margin(w).value;
      const GaugeLp::Result r = lp.solve(w);
      if (!r.solved) {
        ++lp_failures;
        continue;
      }
      const double s_h = gauge_from_polytope(actuation, w);
      worst_gauge_error = std::max(worst_gauge_error, std::abs(r.s - s_h));
      // The LP's thrusts prove, whatever its tolerances, that w is reached with the ranges widened
      // by s_f; the polytope must not claim more than that (s_h <= s_f).
      const double s_f = std::max((actuation.rotor_min() - r.f).cwiseQuotient(range).maxCoeff(),
                                  (r.f - actuation.rotor_max()).cwiseQuotient(range).maxCoeff());
      worst_overclaim = std::max(worst_overclaim, s_h - s_f);
      worst_residual = std::max(worst_residual, (actuation.A() * r.f - w).cwiseAbs().maxCoeff());
      if (std::abs(m) < 1e-9) {
        ++near;
        continue;
      }
      const bool in_h = m <= 1e-9, in_lp = r.s <= 0.0;
      if (in_h != in_lp) ++disagreements;
      (in_h ? inside : outside)++;
    }
    EXPECT_EQ(lp_failures, 0);
    EXPECT_EQ(disagreements, 0);
    EXPECT_GT(inside, samples_per_layout / 5);
    EXPECT_GT(outside, samples_per_layout / 5);
    EXPECT_LE(near, samples_per_layout / 1000);
    // The gauge from H equals the LP's to solver precision for every sample, so each facet's
    // offset is right, not just the sign.
    EXPECT_LT(worst_gauge_error, 1e-9);
    EXPECT_LT(worst_overclaim, 1e-12);
    EXPECT_LT(worst_residual, 1e-9);
    std::printf("%-16s %zu rows: %d inside, %d outside, %d within 1e-9; |s_lp - s_h| <= %.1e, s_h - s_f <= %.1e\n",
                layout.name.c_str(), static_cast<std::size_t>(actuation.polytope().h.size()), inside, outside, near,
                worst_gauge_error, worst_overclaim);
  }
}

// Known facet counts: a generic layout of n rotors has 2 C(n, 3) facets; symmetric ones merge
// hyperplanes (the regular hexacopter's 20 triples span only 11, DEPENDENCIES.md).
TEST(RotorActuation, FacetCounts) {
  EXPECT_EQ(RotorActuation(quad_x()).polytope().h.size(), 8);
  EXPECT_EQ(RotorActuation(regular_hex()).polytope().h.size(), 22);
  EXPECT_EQ(RotorActuation(irregular_hex()).polytope().h.size(), 40);
  for (const Layout& layout : layouts()) {
    SCOPED_TRACE(layout.name);
    const RotorActuation actuation(layout.rotors, layout.reserve);
    const WrenchPolytope& P = actuation.polytope();
    ASSERT_EQ(P.H.rows(), P.h.size());
    ASSERT_EQ(P.at_max.size(), static_cast<std::size_t>(P.h.size()));
    ASSERT_EQ(P.at_min.size(), static_cast<std::size_t>(P.h.size()));
    for (Eigen::Index j = 0; j < P.H.rows(); ++j) {
      EXPECT_NEAR(P.H.row(j).norm(), 1.0, 1e-12);
      for (Eigen::Index k = 0; k < j; ++k) EXPECT_GT((P.H.row(j) - P.H.row(k)).norm(), 1e-6) << j << " " << k;
    }
  }
}

// Every row against the 2^n corner wrenches A f (f_i at f_min_i or f_max_i), the zonotope's
// vertices among them: no corner beyond any row, the row's offset attained by a corner (it
// supports the polytope), and the corners on it span 3 dimensions (a facet, not a ridge). The
// rotors at max / min on the row are those at max / min in every corner on it.
TEST(RotorActuation, EveryRowIsAFacetOfTheCorners) {
  for (const Layout& layout : layouts()) {
    SCOPED_TRACE(layout.name);
    const RotorActuation actuation(layout.rotors, layout.reserve);
    const WrenchPolytope& P = actuation.polytope();
    const int n = actuation.rotors();
    Eigen::MatrixXd corners(4, 1 << n);
    for (int bits = 0; bits < (1 << n); ++bits) {
      Eigen::VectorXd f(n);
      for (int i = 0; i < n; ++i) f[i] = (bits >> i) & 1 ? actuation.rotor_max()[i] : actuation.rotor_min()[i];
      corners.col(bits) = actuation.A() * f;
    }
    const Eigen::MatrixXd values = P.H * corners;
    for (Eigen::Index j = 0; j < P.H.rows(); ++j) {
      EXPECT_NEAR(values.row(j).maxCoeff(), P.h[j], 1e-9) << "row " << j;
      Eigen::MatrixXd on(4, 0);
      std::vector<int> always_max(static_cast<std::size_t>(n), 1), always_min(static_cast<std::size_t>(n), 1);
      for (int bits = 0; bits < (1 << n); ++bits) {
        if (values(j, bits) < P.h[j] - 1e-9) continue;
        on.conservativeResize(4, on.cols() + 1);
        on.col(on.cols() - 1) = corners.col(bits);
        for (int i = 0; i < n; ++i) ((bits >> i) & 1 ? always_min : always_max)[static_cast<std::size_t>(i)] = 0;
      }
      ASSERT_GE(on.cols(), 4) << "row " << j;
      const Eigen::MatrixXd spread = on.rightCols(on.cols() - 1).colwise() - on.col(0);
      EXPECT_EQ(Eigen::FullPivLU<Eigen::MatrixXd>(spread).setThreshold(1e-9).rank(), 3) << "row " << j;
      std::vector<int> expect_max, expect_min;
      for (int i = 0; i < n; ++i) {
        if (always_max[static_cast<std::size_t>(i)]) expect_max.push_back(i);
        if (always_min[static_cast<std::size_t>(i)]) expect_min.push_back(i);
      }
      EXPECT_EQ(P.at_max[static_cast<std::size_t>(j)], expect_max) << "row " << j;
      EXPECT_EQ(P.at_min[static_cast<std::size_t>(j)], expect_min) << "row " << j;
    }
  }
}

// Completeness independently of the rotor LP: in 1000 random directions d, max d.w over
// {H w <= h} (ALGLIB LP over w) equals the zonotope's support function d.A f_min +
// sum_i max(0, d.g_i); a missing facet would make the H-polytope larger in some direction.
TEST(RotorActuation, SupportFunctionMatchesTheZonotope) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (const Layout& layout : layouts()) {
    SCOPED_TRACE(layout.name);
    const RotorActuation actuation(layout.rotors, layout.reserve);
    const WrenchPolytope& P = actuation.polytope();
    const Eigen::Index rows = P.H.rows();
    const Eigen::Matrix<double, 4, Eigen::Dynamic> G =
        actuation.A() * (actuation.rotor_max() - actuation.rotor_min()).asDiagonal();
    const Eigen::Vector4d base = actuation.A() * actuation.rotor_min();
    alglib::minlpstate state;
    alglib::minlpcreate(4, state);
    alglib::minlpsetbcall(state, alglib::fp_neginf, alglib::fp_posinf);
    alglib::real_2d_array a;
    alglib::real_1d_array al, au;
    a.setlength(rows, 4);
    al.setlength(rows);
    au.setlength(rows);
    for (Eigen::Index j = 0; j < rows; ++j) {
      for (int c = 0; c < 4; ++c) a(j, c) = P.H(j, c);
      al(j) = alglib::fp_neginf, au(j) = P.h[j];
    }
    alglib::minlpsetlc2dense(state, a, al, au, rows);
    alglib::minlpsetalgodss(state, 0.0);
    double worst = 0.0;
    for (int k = 0; k < 1000; ++k) {
      Eigen::Vector4d d(normal(rng), normal(rng), normal(rng), normal(rng));
      d.normalize();
      double support = d.dot(base);
      for (Eigen::Index i = 0; i < G.cols(); ++i) support += std::max(0.0, d.dot(G.col(i)));
      alglib::real_1d_array cost;
      cost.setlength(4);
      for (int c = 0; c < 4; ++c) cost(c) = -d[c];
      alglib::minlpsetcost(state, cost);
      alglib::minlpoptimize(state);
      alglib::real_1d_array x;
      alglib::minlpreport rep;
      alglib::minlpresults(state, x, rep);
      ASSERT_GT(rep.terminationtype, 0);
      const Eigen::Vector4d w(x(0), x(1), x(2), x(3));
      worst = std::max(worst, std::abs(d.dot(w) - support) / (1.0 + std::abs(support)));
    }
    EXPECT_LT(worst, 1e-9);
  }
}

TEST(RotorActuation, MarginAndMarginsAgree) {
  const RotorActuation actuation(irregular_hex());
  std::mt19937 rng(3);
  Eigen::VectorXd all(actuation.polytope().h.size());
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector4d w = sample_wrench(rng, actuation);
    actuation.margins(w, all);
    Eigen::Index row = 0;
    const double worst = all.maxCoeff(&row);
    const RotorActuation::Margin m = actuation.margin(w);
    EXPECT_NEAR(m.value, worst, 1e-12);
    EXPECT_NEAR(all[m.row], worst, 1e-12);
    EXPECT_EQ(actuation.contains(w), m.value <= 1e-9);
  }
  // A hover wrench is inside, by the distance to the nearest facet: at most the thrust room up to
  // the boundary along +T, which is at most 88 - 49 N.
  const RotorActuation::Margin hover = actuation.margin(Eigen::Vector4d(49.0, 0.0, 0.0, 0.0));
  EXPECT_LT(hover.value, 0.0);
  EXPECT_GT(hover.value, -(actuation.thrust_max() - 49.0));
  EXPECT_NEAR(actuation.thrust_max(), 88.0, 1e-12);
  EXPECT_NEAR(actuation.thrust_min(), 0.0, 1e-12);
  Eigen::VectorXd short_out(3);
  EXPECT_THROW(actuation.margins(Eigen::Vector4d::Zero(), short_out), std::invalid_argument);
}

TEST(RotorActuation, AllocationMatrixColumns) {
  const std::vector<RotorDescription> rotors = coaxial_x8();
  const Eigen::Matrix<double, 4, Eigen::Dynamic> A = rotor_allocation_matrix(rotors);
  ASSERT_EQ(A.cols(), 8);
  // Rotor 0: top of the front-right arm (x = y = 0.3 cos 45 deg), Cw: (1, y, -x, +c).
  const double xy = 0.3 * std::cos(kPi / 4);
  EXPECT_NEAR(A(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(A(1, 0), xy, 1e-15);
  EXPECT_NEAR(A(2, 0), -xy, 1e-15);
  EXPECT_NEAR(A(3, 0), 0.014, 1e-15);
  // Rotor 1: the coaxial partner below it, Ccw: the same thrust moments, the opposite drag torque.
  EXPECT_EQ(A.col(1).head<3>(), A.col(0).head<3>());
  EXPECT_NEAR(A(3, 1), -0.014, 1e-15);
  EXPECT_EQ(RotorActuation(rotors).A(), A);
}

// Reference allocation by ALGLIB's QP (BLEIC): the same objective, A f = w, f in the box.
Eigen::VectorXd allocate_with_alglib(const RotorActuation& actuation, const Eigen::Vector4d& w) {
  const int n = actuation.rotors();
  const Eigen::VectorXd &lo = actuation.rotor_min(), &hi = actuation.rotor_max();
  const Eigen::VectorXd mid = 0.5 * (lo + hi), range = hi - lo;
  alglib::minqpstate state;
  alglib::minqpcreate(n, state);
  alglib::real_2d_array q, c;
  alglib::real_1d_array b, bl, bu, s;
  q.setlength(n, n);
  b.setlength(n);
  bl.setlength(n);
  bu.setlength(n);
  s.setlength(n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) q(i, j) = i == j ? 2.0 / (range[i] * range[i]) : 0.0;
    b(i) = -2.0 * mid[i] / (range[i] * range[i]);
    bl(i) = lo[i], bu(i) = hi[i], s(i) = range[i];
  }
  c.setlength(4, n + 1);
  alglib::integer_1d_array ct;
  ct.setlength(4);
  for (int r = 0; r < 4; ++r) {
    for (int i = 0; i < n; ++i) c(r, i) = actuation.A()(r, i);
    c(r, n) = w[r];
    ct(r) = 0;
  }
  alglib::minqpsetquadraticterm(state, q);
  alglib::minqpsetlinearterm(state, b);
  alglib::minqpsetbc(state, bl, bu);
  alglib::minqpsetlc(state, c, ct);
  alglib::minqpsetscale(state, s);
  alglib::minqpsetalgobleic(state, 0.0, 0.0, 1e-12, 0);
  alglib::minqpoptimize(state);
  alglib::real_1d_array x;
  alglib::minqpreport rep;
  alglib::minqpresults(state, x, rep);
  EXPECT_GT(rep.terminationtype, 0);
  Eigen::VectorXd f(n);
  for (int i = 0; i < n; ++i) f[i] = x(i);
  return f;
}

TEST(RotorActuation, AllocationRoundTrip) {
  std::mt19937 rng(11);
  for (const Layout& layout : layouts()) {
    SCOPED_TRACE(layout.name);
    const RotorActuation actuation(layout.rotors, layout.reserve);
    const Eigen::VectorXd &lo = actuation.rotor_min(), &hi = actuation.rotor_max();
    double worst_residual = 0.0, worst_unique = 0.0, worst_reference = 0.0;
    int saturated = 0;
    for (int k = 0; k < 2000; ++k) {
      // Half the thrusts drawn inside the ranges, half with some rotors at a limit, so that the
      // active set is exercised, not only the unconstrained minimum-norm solution.
      Eigen::VectorXd f = uniform_thrusts(rng, lo, hi, 0.0);
      if (k % 2 == 1)
        for (Eigen::Index i = 0; i < f.size(); ++i)
          if (std::uniform_int_distribution<int>(0, 3)(rng) == 0) f[i] = rng() % 2 ? hi[i] : lo[i];
      const Eigen::Vector4d w = actuation.A() * f;
      const RotorActuation::Allocation a = actuation.allocate(w);
      ASSERT_TRUE(a.within_ranges) << "sample " << k;
      ASSERT_EQ(a.f.size(), f.size());
      EXPECT_TRUE(((a.f - lo).array() >= 0.0).all() && ((hi - a.f).array() >= 0.0).all()) << "sample " << k;
      worst_residual = std::max(worst_residual, (actuation.A() * a.f - w).norm() / w.norm());
      if (actuation.rotors() == 4) worst_unique = std::max(worst_unique, (a.f - f).cwiseAbs().maxCoeff() / hi.maxCoeff());
      if (((a.f - lo).array() < 1e-12).any() || ((hi - a.f).array() < 1e-12).any()) ++saturated;
      if (k < 200) {
        const Eigen::VectorXd ref = allocate_with_alglib(actuation, w);
        worst_reference = std::max(worst_reference, (a.f - ref).cwiseAbs().maxCoeff());
      }
    }
    EXPECT_LT(worst_residual, 1e-12);
    EXPECT_LT(worst_unique, 1e-12);
    // BLEIC stops at its own tolerance; agreement to 1e-6 N says the same optimum.
    EXPECT_LT(worst_reference, 1e-6);
    if (actuation.rotors() > 4) {
      EXPECT_GT(saturated, 100);  // the box was active in many solves
    }
  }
}

// On the boundary (thrusts putting a facet's rotors at their limits), and at the box's corners
// (every rotor at a limit: the polytope's vertices among them, the rest inside), the allocation
// still finds thrusts within the ranges.
TEST(RotorActuation, AllocationOnTheBoundary) {
  std::mt19937 rng(13);
  for (const Layout& layout : layouts()) {
    SCOPED_TRACE(layout.name);
    const RotorActuation actuation(layout.rotors, layout.reserve);
    const WrenchPolytope& P = actuation.polytope();
    const Eigen::VectorXd &lo = actuation.rotor_min(), &hi = actuation.rotor_max();
    int missed = 0;
    double worst_residual = 0.0;
    for (int k = 0; k < 5000; ++k) {
      Eigen::VectorXd f = uniform_thrusts(rng, lo, hi, 0.0);
      const std::size_t row = static_cast<std::size_t>(rng() % static_cast<unsigned>(P.h.size()));
      for (int i : P.at_max[row]) f[i] = hi[i];
      for (int i : P.at_min[row]) f[i] = lo[i];
      const bool corner = k % 4 == 0;
      if (corner)
        for (Eigen::Index i = 0; i < f.size(); ++i) f[i] = rng() % 2 ? hi[i] : lo[i];
      const Eigen::Vector4d w = actuation.A() * f;
      const double m = actuation.margin(w).value;
      EXPECT_LT(corner ? m : std::abs(m), 1e-12);
      const RotorActuation::Allocation a = actuation.allocate(w);
      if (!a.within_ranges) {
        ++missed;
        continue;
      }
      worst_residual = std::max(worst_residual, (actuation.A() * a.f - w).norm() / std::max(1.0, w.norm()));
    }
    EXPECT_EQ(missed, 0);
    EXPECT_LT(worst_residual, 1e-13);
  }
}

// Outside the polytope: the unboxed least-squares thrusts, which give w exactly and show the
// short rotors beyond their range.
TEST(RotorActuation, AllocationOutsideShowsTheShortRotors) {
  const RotorActuation actuation(regular_hex());
  // 95 N of thrust is beyond 6 x 15 N: every rotor is short, by the same 5/6 N.
  const RotorActuation::Allocation over = actuation.allocate(Eigen::Vector4d(95.0, 0.0, 0.0, 0.0));
  EXPECT_FALSE(over.within_ranges);
  for (Eigen::Index i = 0; i < 6; ++i) EXPECT_NEAR(over.f[i], 95.0 / 6.0, 1e-12);
  // 49 N with a roll torque beyond the 2 x 2 x 0.294 m x 15 N = 8.8 N m the rotors at y = +-0.294 m
  // can give: the rotors on one side go beyond 15 N, those on the other below 0, and A f = w.
  const Eigen::Vector4d w(49.0, 10.0, 0.0, 0.0);
  ASSERT_GT(actuation.margin(w).value, 0.0);
  const RotorActuation::Allocation roll = actuation.allocate(w);
  EXPECT_FALSE(roll.within_ranges);
  EXPECT_LT((actuation.A() * roll.f - w).norm(), 1e-12 * w.norm());
  EXPECT_GT(roll.f.maxCoeff(), 15.0);
  EXPECT_LT(roll.f.minCoeff(), 0.0);
  // The minimum of the scaled objective with A f = w alone: (f - f_mid) / range in the row space
  // of A diag(range).
  const Eigen::VectorXd range = actuation.rotor_max() - actuation.rotor_min();
  const Eigen::VectorXd u = (roll.f - 0.5 * (actuation.rotor_min() + actuation.rotor_max())).cwiseQuotient(range);
  const Eigen::MatrixXd M = actuation.A() * range.asDiagonal();
  const Eigen::Vector4d lambda = (M * M.transpose()).ldlt().solve(M * u);
  EXPECT_LT((M.transpose() * lambda - u).norm(), 1e-12);
  // Random outside wrenches: always flagged, always A f = w, always some rotor beyond its range.
  std::mt19937 rng(5);
  int tried = 0;
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector4d v = sample_wrench(rng, actuation);
    if (actuation.margin(v).value <= 1e-9) continue;
    ++tried;
    const RotorActuation::Allocation a = actuation.allocate(v);
    EXPECT_FALSE(a.within_ranges);
    EXPECT_LT((actuation.A() * a.f - v).norm(), 1e-12 * v.norm());
    EXPECT_TRUE(((a.f - actuation.rotor_min()).array() < 0.0).any() || ((actuation.rotor_max() - a.f).array() < 0.0).any());
  }
  EXPECT_GT(tried, 1000);
}

// Hover of a symmetric layout: every rotor carries m g / n (by symmetry the unique optimum).
TEST(RotorActuation, HoverSplitsTheWeightEvenly) {
  const double g = 9.81;
  struct Case {
    std::vector<RotorDescription> rotors;
    double mass, reserve;
  };
  for (const Case& c : {Case{quad_x(), 1.6, 0.0}, Case{quad_x(), 1.6, 0.2}, Case{regular_hex(), 4.5, 0.0},
                        Case{regular_hex(), 4.5, 0.1}, Case{octo(), 9.0, 0.0}}) {
    const RotorActuation actuation(c.rotors, c.reserve);
    const RotorActuation::Allocation a = actuation.allocate(Eigen::Vector4d(c.mass * g, 0.0, 0.0, 0.0));
    ASSERT_TRUE(a.within_ranges);
    for (Eigen::Index i = 0; i < a.f.size(); ++i) EXPECT_NEAR(a.f[i], c.mass * g / static_cast<double>(a.f.size()), 1e-12);
  }
  // Reserved ranges: a quad X with reserve 0.2 keeps 1.6 N free at each end, so 6.4 N per rotor
  // (25.6 N) is the most it plans for, and 26 N is outside.
  const RotorActuation reserved(quad_x(), 0.2);
  EXPECT_NEAR(reserved.thrust_max(), 25.6, 1e-12);
  EXPECT_NEAR(reserved.thrust_min(), 6.4, 1e-12);
  EXPECT_NEAR(reserved.rotor_min()[2], 1.6, 1e-15);
  EXPECT_NEAR(reserved.rotor_max()[2], 6.4, 1e-15);
  EXPECT_TRUE(reserved.allocate(Eigen::Vector4d(25.5, 0.0, 0.0, 0.0)).within_ranges);
  EXPECT_FALSE(reserved.allocate(Eigen::Vector4d(26.0, 0.0, 0.0, 0.0)).within_ranges);
  EXPECT_GT(reserved.margin(Eigen::Vector4d(26.0, 0.0, 0.0, 0.0)).value, 0.0);
}

// The quad X's yaw authority by hand: the yaw torque c (f_cw - f_ccw) at hover thrust T is
// largest with the Cw pair at 8 N and the Ccw pair at T / 2 - 8 N.
TEST(RotorActuation, QuadYawLimitByHand) {
  const RotorActuation actuation(quad_x());
  const double T = 20.0, tau_z_max = 0.013 * (2 * 8.0 - (T - 16.0));
  EXPECT_NEAR(actuation.margin(Eigen::Vector4d(T, 0.0, 0.0, tau_z_max)).value, 0.0, 1e-12);
  EXPECT_TRUE(actuation.allocate(Eigen::Vector4d(T, 0.0, 0.0, tau_z_max * (1 - 1e-9))).within_ranges);
  EXPECT_FALSE(actuation.allocate(Eigen::Vector4d(T, 0.0, 0.0, tau_z_max * (1 + 1e-6))).within_ranges);
  const RotorActuation::Allocation a = actuation.allocate(Eigen::Vector4d(T, 0.0, 0.0, tau_z_max * (1 - 1e-9)));
  EXPECT_NEAR(a.f[0], 8.0, 1e-6);  // Cw
  EXPECT_NEAR(a.f[1], 2.0, 1e-6);  // Ccw
  EXPECT_NEAR(a.f[2], 8.0, 1e-6);
  EXPECT_NEAR(a.f[3], 2.0, 1e-6);
}

void expect_invalid(const std::vector<RotorDescription>& rotors, double reserve, const std::string& part) {
  try {
    const RotorActuation actuation(rotors, reserve);
    ADD_FAILURE() << "no exception; expected one saying '" << part << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(RotorActuation, ImpossibleLayoutsThrow) {
  const std::string rank = "the rotor layout cannot produce every torque direction: ";
  // Four rotors on one boom along x (alternating spin): no roll torque about x.
  std::vector<RotorDescription> line;
  for (int i = 0; i < 4; ++i)
    line.push_back(rotor(-0.45 + 0.3 * i, 0.1, 0.0, i % 2 ? Spin::Ccw : Spin::Cw, 0.0, 8.0, 0.013));
  expect_invalid(line, 0.0, rank + "all rotor centres lie on one line");
  expect_invalid(line, 0.0, "orthogonal to (T, tau_x, tau_y, tau_z) = (-0.0995, 0.995, 0, 0)");
  // A quad X whose rotors all spin the same way: the yaw torque is c T, tied to the thrust.
  std::vector<RotorDescription> same_spin = quad_x();
  for (RotorDescription& r : same_spin) r.spin = Spin::Cw;
  expect_invalid(same_spin, 0.0, rank + "the yaw torque is tied to the thrust");
  // No drag torque at all: no yaw torque.
  std::vector<RotorDescription> no_drag = regular_hex();
  for (RotorDescription& r : no_drag) r.torque_coefficient = 0.0;
  expect_invalid(no_drag, 0.0, rank + "no rotor has a drag torque");
  expect_invalid(no_drag, 0.0, "rank 3 < 4");
  // All rotors at one point.
  std::vector<RotorDescription> stacked = quad_x();
  for (RotorDescription& r : stacked) r.xyz_B = Eigen::Vector3d(0.0, 0.0, 0.1);
  expect_invalid(stacked, 0.0, rank + "its rotors are too alike");

  expect_invalid({quad_x()[0], quad_x()[1], quad_x()[2]}, 0.0, "at least 4 rotors");
  std::vector<RotorDescription> bad = regular_hex();
  bad[1].thrust_max = std::nan("");
  expect_invalid(bad, 0.0, "rotor 2: thrust_max must be a finite number, got nan");
  bad = regular_hex();
  bad[3].xyz_B.y() = std::numeric_limits<double>::infinity();
  expect_invalid(bad, 0.0, "rotor 4: xyz_B.y must be a finite number, got inf");
  bad = regular_hex();
  bad[0].torque_coefficient = std::nan("");
  expect_invalid(bad, 0.0, "rotor 1: torque_coefficient must be a finite number");
  bad = regular_hex();
  bad[5].thrust_min = bad[5].thrust_max = 5.0;
  expect_invalid(bad, 0.0, "rotor 6: the thrust range [5, 5] N is empty");
  bad = regular_hex();
  bad[2].thrust_min = 8.0, bad[2].thrust_max = 0.0;
  expect_invalid(bad, 0.0, "rotor 3: the thrust range [8, 0] N is empty");
  bad = regular_hex();
  bad[2].torque_coefficient = -0.016;
  expect_invalid(bad, 0.0, "rotor 3: torque_coefficient must be >= 0");
  expect_invalid(regular_hex(), 0.5, "reserve must be in [0, 0.5)");
  expect_invalid(regular_hex(), -0.1, "reserve must be in [0, 0.5)");
  expect_invalid(regular_hex(), std::nan(""), "reserve must be in [0, 0.5)");
  // Reversible rotors (negative minimum thrust) are a valid layout.
  std::vector<RotorDescription> reversible = quad_x();
  for (RotorDescription& r : reversible) r.thrust_min = -3.0;
  EXPECT_NEAR(RotorActuation(reversible).thrust_min(), -12.0, 1e-12);
}

}  // namespace
}  // namespace amflat
