#include "flat_segments.hpp"

#include <cmath>
#include <stdexcept>

namespace amflat::detail {

namespace {

// 6-point Gauss-Legendre on [0, 1]: exact to degree 11 (the integrands here reach 10).
constexpr double kGaussNode[3] = {0.2386191860831969086, 0.6612093864662645136, 0.9324695142031520278};
constexpr double kGaussWeight[3] = {0.4679139345726910473, 0.3607615730481386076, 0.1713244923791703450};

Eigen::MatrixXd gram(const HermiteBasis& basis, int order) {
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(basis.functions(), basis.functions());
  for (int q = 0; q < 6; ++q) {
    const double u = 0.5 + (q % 2 ? -0.5 : 0.5) * kGaussNode[q / 2], w = 0.5 * kGaussWeight[q / 2];
    const HermiteBasis::Values h = basis.derivative(u, order);
    G += w * h * h.transpose();
  }
  return G;
}

}  // namespace

FlatSegments::FlatSegments(int dof, std::vector<Eigen::Vector3d> jumps) : dof_(dof), jumps_(std::move(jumps)) {
  if (jumps_.size() < 2) throw std::invalid_argument("a trajectory needs at least 2 knots");
  com_gram_ = gram(com_basis_, kComOrder);
  angle_gram_ = gram(angle_basis_, kAngleOrder + 1);
}

Eigen::VectorXd FlatSegments::segment_knot_values(const double* x, int s) const {
  Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(x + s * knot_block(), 2 * knot_block());
  z.head<3>() += jumps_[s];
  return z;
}

void FlatSegments::segment_hessian(int s, double T, const Eigen::Vector3d& weights, Eigen::MatrixXd& H,
                                   Eigen::MatrixXd* dH_dT, Eigen::MatrixXd* d2H_dT2) const {
  (void)s;
  const int nz = 2 * knot_block(), na = angles();
  H.setZero(nz, nz);
  if (dH_dT) dH_dT->setZero(nz, nz);
  if (d2H_dT2) d2H_dT2->setZero(nz, nz);
  // int_0^T |x^(n)|^2 dt = T^(1 - 2n) sum_bb' G_bb' T^(j_b + j_b') d_b d_b' per channel.
  auto add = [&](const HermiteBasis& basis, const Eigen::MatrixXd& G, int order, int n, double weight, auto index) {
    for (int e = 0; e < 2; ++e)
      for (int j = 0; j <= order; ++j)
        for (int e2 = 0; e2 < 2; ++e2)
          for (int j2 = 0; j2 <= order; ++j2) {
            const double g = G(basis.index(e, j), basis.index(e2, j2));
            const int power = j + j2 + 1 - 2 * n;
            const double h = 2.0 * weight * g * std::pow(T, power);
            for (int a = 0; a < (n == kComOrder ? 3 : na); ++a) {
              const double w = n == kComOrder ? h : h * (a == 0 ? weights[1] : weights[2]) / weight;
              H(index(e, j, a), index(e2, j2, a)) += w;
              if (dH_dT) (*dH_dT)(index(e, j, a), index(e2, j2, a)) += power * w / T;
              if (d2H_dT2) (*d2H_dT2)(index(e, j, a), index(e2, j2, a)) += power * (power - 1) * w / (T * T);
            }
          }
  };
  add(com_basis_, com_gram_, kComOrder, kComOrder, weights[0],
      [&](int e, int j, int a) { return e * knot_block() + 3 * j + a; });
  add(angle_basis_, angle_gram_, kAngleOrder, kAngleOrder + 1, 1.0,
      [&](int e, int j, int a) { return e * knot_block() + 3 * (kComOrder + 1) + na * j + a; });
}

FlatOutputs FlatSegments::evaluate(const double* x, int s, double u, Eigen::MatrixXd* jacobian) const {
  const int k = dof_, na = angles();
  const double T = x[duration_index(s)];
  const int t_local = local_variables() - 1;
  if (jacobian) jacobian->setZero(18 + 3 * k, local_variables());
  // T^(j - n) for j, n in 0..kComOrder: a knot derivative j's weight in the n-th derivative.
  double T_power_table[2 * kComOrder + 1];
  T_power_table[kComOrder] = 1.0;
  for (int e = 1; e <= kComOrder; ++e) {
    T_power_table[kComOrder + e] = T_power_table[kComOrder + e - 1] * T;
    T_power_table[kComOrder - e] = T_power_table[kComOrder - e + 1] / T;
  }
  auto T_power = [&](int e) { return T_power_table[kComOrder + e]; };
  FlatOutputs sigma;
  for (int n = 0; n <= kComOrder; ++n) {
    const HermiteBasis::Values H = com_basis_.derivative(u, n);
    Eigen::Vector3d value = Eigen::Vector3d::Zero(), d_dT = Eigen::Vector3d::Zero();
    for (int e = 0; e < 2; ++e)
      for (int j = 0; j <= kComOrder; ++j) {
        const double h = H[com_basis_.index(e, j)];
        if (h == 0.0) continue;
        Eigen::Vector3d d(x + com_index(s + e, j, 0));
        if (e == 0 && j == 0) d += jumps_[s];
        const double w = T_power(j - n) * h;
        value += w * d;
        d_dT += (j - n) * w / T * d;
        if (jacobian)
          for (int a = 0; a < 3; ++a) (*jacobian)(3 * n + a, e * knot_block() + 3 * j + a) += w;
      }
    sigma.c[n] = value;
    if (jacobian) jacobian->block(3 * n, t_local, 3, 1) = d_dT;
  }
  for (int n = 0; n <= kAngleOrder; ++n) {
    const HermiteBasis::Values H = angle_basis_.derivative(u, n);
    using Angles = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 1 + kMaxArmJoints, 1>;  // yaw and q, on the stack
    Angles value = Angles::Zero(na), d_dT = Angles::Zero(na);
    for (int e = 0; e < 2; ++e)
      for (int j = 0; j <= kAngleOrder; ++j) {
        const double h = H[angle_basis_.index(e, j)];
        if (h == 0.0) continue;
        const Eigen::Map<const Eigen::VectorXd> d(x + angle_index(s + e, j, 0), na);
        const double w = T_power(j - n) * h;
        value += w * d;
        d_dT += (j - n) * w / T * d;
        if (jacobian)
          for (int a = 0; a < na; ++a) {
            const int row = a == 0 ? 15 + n : 18 + n * k + (a - 1);
            (*jacobian)(row, e * knot_block() + 3 * (kComOrder + 1) + na * j + a) += w;
          }
      }
    sigma.yaw[n] = value[0];
    sigma.eta[n] = value.tail(k);
    if (jacobian) {
      (*jacobian)(15 + n, t_local) = d_dT[0];
      jacobian->block(18 + n * k, t_local, k, 1) = d_dT.tail(k);
    }
  }
  return sigma;
}

PolynomialFlatTrajectory FlatSegments::trajectory(const double* x, const std::vector<double>& knot_payloads,
                                                  double t0) const {
  std::vector<double> durations;
  std::vector<Eigen::MatrixXd> com, angle;
  const int na = angles();
  for (int s = 0; s < segments(); ++s) {
    const double T = x[duration_index(s)];
    durations.push_back(T);
    // In normalized time the basis weights are T^j d_j.
    Eigen::MatrixXd wc = Eigen::MatrixXd::Zero(3, com_basis_.functions());
    Eigen::MatrixXd wa = Eigen::MatrixXd::Zero(na, angle_basis_.functions());
    for (int e = 0; e < 2; ++e) {
      for (int j = 0; j <= kComOrder; ++j) {
        Eigen::Vector3d d(x + com_index(s + e, j, 0));
        if (e == 0 && j == 0) d += jumps_[s];
        wc.col(com_basis_.index(e, j)) = std::pow(T, j) * d;
      }
      for (int j = 0; j <= kAngleOrder; ++j)
        wa.col(angle_basis_.index(e, j)) = std::pow(T, j) * Eigen::Map<const Eigen::VectorXd>(x + angle_index(s + e, j, 0), na);
    }
    com.push_back(wc * com_basis_.coefficients());
    angle.push_back(wa * angle_basis_.coefficients());
  }
  return PolynomialFlatTrajectory(PiecewisePolynomial(t0, durations, com), PiecewisePolynomial(t0, durations, angle),
                                  knot_payloads);
}

}  // namespace amflat::detail
