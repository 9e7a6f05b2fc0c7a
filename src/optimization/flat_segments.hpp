// The decision vector of the trajectory NLP and the flat outputs it describes (internal).
//
// x = [knot 0 block, knot 1 block, ..., knot N block, T_0, ..., T_{N-1}], each knot block
//   [c, c', c'', c''', c'''' (3 each), a, a', a'' (1 + k each)],   a = [yaw, eta];
// all in physical units. Segment s runs from knot s (its CoM shifted by the knot's jump, the
// CoM change of a payload change at rest) to knot s + 1.
#pragma once

#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/optimization/hermite_basis.hpp"

#include <Eigen/Core>

#include <vector>

namespace amflat::detail {

constexpr int kComOrder = 4;    // CoM derivatives at a knot
constexpr int kAngleOrder = 2;  // yaw and joint derivatives at a knot

class FlatSegments {
 public:
  // jumps[i]: c just after knot i minus c just before it (zero except at payload changes).
  FlatSegments(int dof, std::vector<Eigen::Vector3d> jumps);

  int dof() const { return dof_; }
  int angles() const { return 1 + dof_; }
  int knots() const { return static_cast<int>(jumps_.size()); }
  int segments() const { return knots() - 1; }
  int knot_block() const { return 3 * (kComOrder + 1) + angles() * (kAngleOrder + 1); }
  int variables() const { return knots() * knot_block() + segments(); }
  int local_variables() const { return 2 * knot_block() + 1; }  // two knots and the duration

  int com_index(int knot, int derivative, int axis) const { return knot * knot_block() + 3 * derivative + axis; }
  int angle_index(int knot, int derivative, int channel) const {
    return knot * knot_block() + 3 * (kComOrder + 1) + angles() * derivative + channel;
  }
  int duration_index(int segment) const { return knots() * knot_block() + segment; }
  // Global index of local variable `local` of segment s (order: knot s block, knot s+1 block, T_s).
  int global_index(int segment, int local) const {
    return local < 2 * knot_block() ? segment * knot_block() + local : duration_index(segment);
  }

  // The flat outputs at normalized time u of segment s, and their Jacobian with respect to the
  // segment's local variables ((18 + 3k) x local_variables(), columns as in
  // flatness_map_with_jacobian's).
  FlatOutputs evaluate(const double* x, int segment, double u, Eigen::MatrixXd* jacobian = nullptr) const;

  // The smoothness cost of segment s, int (w_c |c''''|^2 + w_yaw yaw'''^2 + w_q |eta'''|^2) dt,
  // as a quadratic form in the segment's knot variables z (the two knot blocks, the start's
  // CoM value shifted by its jump): cost = 1/2 z^T H z, with H and dH/dT at duration T in
  // closed form (H scales as powers of T, entry by entry), and d2H/dT2 where asked.
  void segment_hessian(int segment, double T, const Eigen::Vector3d& weights, Eigen::MatrixXd& H,
                       Eigen::MatrixXd* dH_dT, Eigen::MatrixXd* d2H_dT2 = nullptr) const;
  // z of segment s from x (jump included).
  Eigen::VectorXd segment_knot_values(const double* x, int segment) const;

  // The piecewise polynomials of x (monomial form) starting at t0, with payloads per knot.
  PolynomialFlatTrajectory trajectory(const double* x, const std::vector<double>& knot_payloads, double t0 = 0.0) const;

 private:
  int dof_;
  std::vector<Eigen::Vector3d> jumps_;
  HermiteBasis com_basis_{kComOrder}, angle_basis_{kAngleOrder};
  // int_0^1 of products of the basis functions' 4th (CoM) and 3rd (angle) u-derivatives.
  Eigen::MatrixXd com_gram_, angle_gram_;
};

}  // namespace amflat::detail
