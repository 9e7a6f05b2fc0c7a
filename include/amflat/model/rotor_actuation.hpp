// Rotor actuation: how n fixed rotors map their thrusts onto the base wrench, which wrenches they
// can reach, and which thrusts produce a given wrench.
//
// Frame and units. Everything is in the base frame B: rotor centres in m, thrusts in N, torques in
// N m. The wrench is w = (T, tau_x, tau_y, tau_z) with T the total thrust along +z_B and tau the
// torque about the origin of B, which is the order the control input (T, tau) uses elsewhere.
// Rotors only push along +z_B, so a rotor's height z does not enter the wrench (a coaxial pair
// has two equal columns but for the drag torque's sign).
#pragma once

#include "amflat/scene/rotor_layout.hpp"  // RotorDescription, rotor_allocation_matrix

#include <Eigen/Core>

#include <vector>

namespace amflat {

// The reachable wrench set {A f : f_min <= f <= f_max}, a zonotope in R^4, as H w <= h.
// Rows are unit vectors, so H_j w - h_j is the signed Euclidean distance of w from facet j's
// hyperplane (the wrench's mixed units, N and N m, taken as they are): one tolerance serves every
// row. Facets come in pairs (+n, -n) in consecutive rows, one pair per distinct hyperplane
// spanned by 3 generators g_i = a_i (f_max_i - f_min_i).
// at_max[j] / at_min[j] are the rotors that sit at their upper / lower limit everywhere on facet j
// (n_j . g_i > 0 / < 0); the rest span the facet. A wrench on facet j is reached only with those
// rotors saturated, which says which rotors are short when a trajectory presses against it.
struct WrenchPolytope {
  Eigen::Matrix<double, Eigen::Dynamic, 4> H;
  Eigen::VectorXd h;
  std::vector<std::vector<int>> at_max, at_min;
};

// The polytope of the given per-rotor limits (used by RotorActuation with its reserved limits).
// A must have rank 4 and f_min < f_max; unchecked here.
WrenchPolytope wrench_polytope(const Eigen::Matrix<double, 4, Eigen::Dynamic>& A, const Eigen::VectorXd& f_min,
                               const Eigen::VectorXd& f_max);

// A multirotor's actuation, built once per robot (the polytope takes a few us). Immutable; the
// queries are const, and margin(), margins() and contains() do not allocate.
class RotorActuation {
 public:
  // Throws std::invalid_argument naming the rotor (counted from 1) and field (non-finite value,
  // empty range, negative torque coefficient), fewer than 4 rotors, a reserve outside [0, 0.5), or a
  // layout whose A has rank < 4 ("the rotor layout cannot produce every torque direction: ...",
  // with the wrench direction it cannot produce).
  // reserve: every rotor range [f_min, f_max] shrinks by reserve * (f_max - f_min) at both ends.
  // That room is left to the tracking feedback on top of the planned wrench; the polytope, the
  // total thrust limits and allocate() all use the reserved ranges.
  explicit RotorActuation(std::vector<RotorDescription> rotors, double reserve = 0.0);

  int rotors() const { return static_cast<int>(rotors_.size()); }
  const std::vector<RotorDescription>& descriptions() const { return rotors_; }
  double reserve() const { return reserve_; }
  const Eigen::Matrix<double, 4, Eigen::Dynamic>& A() const { return A_; }
  const WrenchPolytope& polytope() const { return polytope_; }
  // Per-rotor reserved limits, N.
  const Eigen::VectorXd& rotor_min() const { return f_min_; }
  const Eigen::VectorXd& rotor_max() const { return f_max_; }
  // Total thrust limits: the sums of the reserved limits, N (the T extent of the polytope).
  double thrust_min() const { return f_min_.sum(); }
  double thrust_max() const { return f_max_.sum(); }

  // The worst row of H w <= h: value = max_j (H_j w - h_j) (<= 0 inside; inside, minus the
  // distance to the nearest facet) and row = its index j, whose at_max / at_min name the rotors
  // that limit w.
  struct Margin {
    double value;
    int row;
  };
  Margin margin(const Eigen::Vector4d& w) const;
  // All rows H w - h into out (size rows), for a planner that adds them as constraints per
  // collocation point (their gradient with respect to w is H).
  void margins(const Eigen::Vector4d& w, Eigen::Ref<Eigen::VectorXd> out) const;
  bool contains(const Eigen::Vector4d& w, double tolerance = 1e-9) const { return margin(w).value <= tolerance; }

  // Per-rotor thrusts for w. Inside the polytope: the unique minimizer of
  // sum_i ((f_i - f_mid_i) / range_i)^2 subject to A f = w and f within the reserved ranges
  // (an exact dual active-set solve), within_ranges = true; f is then in the ranges exactly and
  // A f = w to rounding; a wrench outside by at most 1e-10 max(1, |w|) (reachable to rounding)
  // is allocated as if pulled inside by that much. Further outside: the same objective with
  // A f = w only, within_ranges = false; its rotors beyond their range are the ones that are
  // short (the overshoot is not a distance: close to the set it can exceed the distance by far).
  struct Allocation {
    Eigen::VectorXd f;
    bool within_ranges = false;
  };
  Allocation allocate(const Eigen::Vector4d& w) const;

 private:
  Allocation allocate_once(const Eigen::Vector4d& w) const;
  std::vector<RotorDescription> rotors_;
  double reserve_;
  Eigen::Matrix<double, 4, Eigen::Dynamic> A_;
  Eigen::VectorXd f_min_, f_max_;
  WrenchPolytope polytope_;
  // Scaled allocation: f = f_mid + diag(range) u with u in [-1/2, 1/2]^n and M = A diag(range),
  // so that the objective is |u|^2.
  Eigen::VectorXd f_mid_, range_;
  Eigen::Matrix<double, 4, Eigen::Dynamic> M_;
  Eigen::Matrix<double, Eigen::Dynamic, 4> M_pinv_;  // M^T (M M^T)^-1: the minimum-|u| solution
};

}  // namespace amflat
