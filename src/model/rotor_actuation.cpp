#include "amflat/model/rotor_actuation.hpp"

#include "amflat/scene/rotor_layout.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace amflat {
namespace {

// A triple of generators whose cross product is this small relative to the product of their
// lengths is linearly dependent: it spans no hyperplane and gives no facet.
constexpr double kTripleRankTolerance = 1e-10;
// Unit normals closer than this are one hyperplane: symmetric layouts (a regular hexacopter) put
// 4 or more generators in one hyperplane, and each of its triples gives the same normal up to
// rounding; keeping them all would give duplicate facets.
constexpr double kSameNormalTolerance = 1e-9;
// n . g_i within this fraction of |g_i| is "in the facet's hyperplane" (the rotor spans the facet).
constexpr double kSpanningTolerance = 1e-9;
// allocate(): a wrench this far outside the set (relative to max(1, |w|)) is reachable to rounding.
constexpr double kReachableToRounding = 1e-10;
// Singular value ratio below which A is taken as rank-deficient.
constexpr double kRankTolerance = 1e-9;
// allocate(): wrenches further outside than this (in the rows' units) skip the QP; inside the
// QP, bound violations below this (in the scaled u, whose box is [-1/2, 1/2]) count as satisfied.
constexpr double kOutsideTolerance = 1e-9;
constexpr double kBoundTolerance = 1e-12;
// |z|^2 below this: the new bound's normal is in the span of the active ones (z is a projection
// of a unit vector, so this is a relative threshold).
constexpr double kDependentTolerance = 1e-11;

// The generalized cross product of three vectors in R^4: orthogonal to all three, zero iff they
// are linearly dependent (cofactor expansion of det[x a b c] along x).
Eigen::Vector4d cross4(const Eigen::Vector4d& a, const Eigen::Vector4d& b, const Eigen::Vector4d& c) {
  Eigen::Vector4d n;
  for (int r = 0; r < 4; ++r) {
    Eigen::Matrix3d minor;
    for (int i = 0, row = 0; i < 4; ++i) {
      if (i == r) continue;
      minor(row, 0) = a[i];
      minor(row, 1) = b[i];
      minor(row, 2) = c[i];
      ++row;
    }
    n[r] = (r % 2 == 0 ? 1.0 : -1.0) * minor.determinant();
  }
  return n;
}

std::string format_vector(const Eigen::Vector4d& v) {
  std::ostringstream out;
  out.precision(3);
  out << "(";
  for (int i = 0; i < 4; ++i) out << (i ? ", " : "") << (std::abs(v[i]) < 5e-4 ? 0.0 : v[i]);
  out << ")";
  return out.str();
}

void check_finite(double value, int rotor, const char* field) {
  if (!std::isfinite(value)) {
    std::ostringstream out;
    out << "rotor " << rotor + 1 << ": " << field << " must be a finite number, got " << value;
    throw std::invalid_argument(out.str());
  }
}

void validate(const std::vector<RotorDescription>& rotors, double reserve) {
  const int n = static_cast<int>(rotors.size());
  if (n < 4) {
    std::ostringstream out;
    out << "a rotor actuation needs at least 4 rotors (to produce the thrust and three torques), got " << n;
    throw std::invalid_argument(out.str());
  }
  if (!(reserve >= 0.0 && reserve < 0.5)) {
    std::ostringstream out;
    out << "reserve must be in [0, 0.5) (a fraction of each rotor's range kept free at both ends), got " << reserve;
    throw std::invalid_argument(out.str());
  }
  for (int i = 0; i < n; ++i) {
    const RotorDescription& r = rotors[static_cast<std::size_t>(i)];
    check_finite(r.xyz_B.x(), i, "xyz_B.x");
    check_finite(r.xyz_B.y(), i, "xyz_B.y");
    check_finite(r.xyz_B.z(), i, "xyz_B.z");
    check_finite(r.thrust_min, i, "thrust_min");
    check_finite(r.thrust_max, i, "thrust_max");
    check_finite(r.torque_coefficient, i, "torque_coefficient");
    if (!(r.thrust_max > r.thrust_min)) {
      std::ostringstream out;
      out << "rotor " << i + 1 << ": the thrust range [" << r.thrust_min << ", " << r.thrust_max
          << "] N is empty (thrust_max must be greater than thrust_min)";
      throw std::invalid_argument(out.str());
    }
    if (r.torque_coefficient < 0.0) {
      std::ostringstream out;
      out << "rotor " << i + 1 << ": torque_coefficient must be >= 0 m (the spin gives the sign), got "
          << r.torque_coefficient;
      throw std::invalid_argument(out.str());
    }
  }
}

// Names why A has rank < 4 from the wrench direction v that every A f is orthogonal to.
void check_rank(const Eigen::Matrix<double, 4, Eigen::Dynamic>& A) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU);
  const Eigen::Vector4d s = svd.singularValues().head<4>();
  int rank = 0;
  for (int i = 0; i < 4; ++i) rank += s[i] > kRankTolerance * s[0] ? 1 : 0;
  if (rank == 4) return;
  Eigen::Vector4d v = svd.matrixU().col(3);
  Eigen::Index largest = 0;
  v.cwiseAbs().maxCoeff(&largest);
  if (v[largest] < 0) v = -v;
  std::ostringstream out;
  out << "the rotor layout cannot produce every torque direction: ";
  if (rank <= 2)
    out << "its rotors are too alike (e.g. all at one point, or collinear with the same spin)";
  else if (std::abs(v[3]) < 1e-6)
    out << "all rotor centres lie on one line in the x-y plane of B, so no thrusts give a torque about that line";
  else if (std::abs(v[3]) > 1.0 - 1e-6)
    out << "no rotor has a drag torque (all torque coefficients are 0), so there is no yaw torque";
  else
    out << "the yaw torque is tied to the thrust and the roll and pitch torques (every rotor's signed drag "
           "coefficient s_i c_i is the same affine function of its x, y: e.g. all rotors spin the same way "
           "with one coefficient)";
  out << "; the allocation matrix has rank " << rank << " < 4 and every wrench it gives is orthogonal to "
      << "(T, tau_x, tau_y, tau_z) = " << format_vector(v);
  throw std::invalid_argument(out.str());
}

}  // namespace

WrenchPolytope wrench_polytope(const Eigen::Matrix<double, 4, Eigen::Dynamic>& A, const Eigen::VectorXd& f_min,
                               const Eigen::VectorXd& f_max) {
  const Eigen::Index n = A.cols();
  const Eigen::Matrix<double, 4, Eigen::Dynamic> G = A * (f_max - f_min).asDiagonal();
  const Eigen::Vector4d base = A * f_min;
  Eigen::VectorXd length(n);
  for (Eigen::Index i = 0; i < n; ++i) length[i] = G.col(i).norm();

  // Every facet of a zonotope in R^4 lies in a hyperplane spanned by 3 of its generators, and
  // every such hyperplane carries exactly two facets (+n and -n), so this enumeration is complete
  // and has no redundant rows once coincident hyperplanes are merged.
  std::vector<Eigen::Vector4d> normals;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j)
      for (Eigen::Index k = j + 1; k < n; ++k) {
        Eigen::Vector4d normal = cross4(G.col(i), G.col(j), G.col(k));
        const double size = normal.norm();
        if (!(size > kTripleRankTolerance * length[i] * length[j] * length[k])) continue;
        normal /= size;
        const bool seen = std::any_of(normals.begin(), normals.end(), [&](const Eigen::Vector4d& m) {
          return (normal - m).cwiseAbs().maxCoeff() < kSameNormalTolerance ||
                 (normal + m).cwiseAbs().maxCoeff() < kSameNormalTolerance;
        });
        if (!seen) normals.push_back(normal);
      }

  WrenchPolytope P;
  const Eigen::Index rows = 2 * static_cast<Eigen::Index>(normals.size());
  P.H.resize(rows, 4);
  P.h.resize(rows);
  P.at_max.resize(static_cast<std::size_t>(rows));
  P.at_min.resize(static_cast<std::size_t>(rows));
  for (Eigen::Index row = 0; row < rows; ++row) {
    const Eigen::Vector4d normal = (row % 2 == 0 ? 1.0 : -1.0) * normals[static_cast<std::size_t>(row / 2)];
    P.H.row(row) = normal.transpose();
    // The support function of base + sum_i [0, 1] g_i: each generator adds its positive part.
    double offset = normal.dot(base);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d = normal.dot(G.col(i));
      offset += std::max(0.0, d);
      if (d > kSpanningTolerance * length[i])
        P.at_max[static_cast<std::size_t>(row)].push_back(static_cast<int>(i));
      else if (d < -kSpanningTolerance * length[i])
        P.at_min[static_cast<std::size_t>(row)].push_back(static_cast<int>(i));
    }
    P.h[row] = offset;
  }
  return P;
}

RotorActuation::RotorActuation(std::vector<RotorDescription> rotors, double reserve)
    : rotors_(std::move(rotors)), reserve_(reserve) {
  validate(rotors_, reserve_);
  A_ = rotor_allocation_matrix(rotors_);
  check_rank(A_);
  const Eigen::Index n = A_.cols();
  f_min_.resize(n);
  f_max_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const RotorDescription& r = rotors_[static_cast<std::size_t>(i)];
    const double room = reserve_ * (r.thrust_max - r.thrust_min);
    f_min_[i] = r.thrust_min + room;
    f_max_[i] = r.thrust_max - room;
  }
  polytope_ = wrench_polytope(A_, f_min_, f_max_);
  f_mid_ = 0.5 * (f_min_ + f_max_);
  range_ = f_max_ - f_min_;
  M_ = A_ * range_.asDiagonal();
  const Eigen::Matrix4d K = M_ * M_.transpose();
  M_pinv_ = M_.transpose() * K.inverse();
}

RotorActuation::Margin RotorActuation::margin(const Eigen::Vector4d& w) const {
  // Column by column over the rows (H is column-major), with no temporary: this runs once per
  // collocation point and constraint evaluation in a planner.
  const Eigen::Index rows = polytope_.H.rows();
  const double* c0 = polytope_.H.col(0).data();
  const double* c1 = polytope_.H.col(1).data();
  const double* c2 = polytope_.H.col(2).data();
  const double* c3 = polytope_.H.col(3).data();
  const double* h = polytope_.h.data();
  Margin best{-std::numeric_limits<double>::infinity(), 0};
  for (Eigen::Index j = 0; j < rows; ++j) {
    const double value = c0[j] * w[0] + c1[j] * w[1] + c2[j] * w[2] + c3[j] * w[3] - h[j];
    if (value > best.value) best = {value, static_cast<int>(j)};
  }
  return best;
}

void RotorActuation::margins(const Eigen::Vector4d& w, Eigen::Ref<Eigen::VectorXd> out) const {
  if (out.size() != polytope_.H.rows()) throw std::invalid_argument("RotorActuation::margins: out has the wrong size");
  out.noalias() = polytope_.H * w;
  out -= polytope_.h;
}

// The QP in scaled coordinates u (f = f_mid + range .* u): minimize |u|^2 / 2 subject to
// M u = b and -1/2 <= u_i <= 1/2, by Goldfarb and Idnani's dual active-set method. Starting from
// the minimum-norm solution of M u = b (the unconstrained optimum on the equality manifold), it
// adds the most violated bound at a time and drops bounds whose multiplier would turn negative;
// every iterate is the optimum of the problem with the active bounds as equalities, so the first
// iterate with no violated bound is the solution, and a violated bound that can neither be added
// nor make room proves the problem infeasible. The Hessian is the identity, so the projections
// reduce to the free columns of M: with F the free coordinates and K = M_F M_F^T (invertible
// because the active normals stay linearly independent), the step for bound p (normal s e_p) is
// z_F = s (e_p - M_F^T K^-1 m_p), z elsewhere 0, and its dual direction is r_E = s K^-1 m_p for
// the equalities and r_j = -s_j m_{i_j} . r_E for the active bound j on coordinate i_j.
RotorActuation::Allocation RotorActuation::allocate(const Eigen::Vector4d& w) const {
  Allocation a = allocate_once(w);
  if (a.within_ranges || margin(w).value > kReachableToRounding * std::max(1.0, w.norm())) return a;
  // On the boundary to rounding: the wrench pulled towards the centre of the (centrally
  // symmetric) set by the same relative amount, allocated within the ranges; A f = w then
  // holds to ~1e-10 relative, where the unboxed solution would overshoot a range by newtons.
  const Eigen::Vector4d centre = A_ * f_mid_;
  const Allocation inside = allocate_once(centre + (1.0 - kReachableToRounding) * (w - centre));
  return inside.within_ranges ? inside : a;
}

RotorActuation::Allocation RotorActuation::allocate_once(const Eigen::Vector4d& w) const {
  const Eigen::Index n = M_.cols();
  const Eigen::Vector4d b = w - A_ * f_mid_;
  Eigen::VectorXd u = M_pinv_ * b;
  Allocation result;
  auto finish = [&](bool within) {
    result.f = f_mid_ + range_.cwiseProduct(u);
    if (within) result.f = result.f.cwiseMax(f_min_).cwiseMin(f_max_);  // rounding never beyond a bound
    result.within_ranges = within;
    return result;
  };
  if (margin(w).value > kOutsideTolerance) return finish(false);

  // Active bounds: coordinate, sign (+1: u_i >= -1/2 is active, i.e. at the lower bound; -1: at
  // the upper bound) and multiplier. A coordinate has at most one active bound.
  struct Bound {
    Eigen::Index i;
    double sign;
    double multiplier;
  };
  std::vector<Bound> active;
  active.reserve(static_cast<std::size_t>(n));
  std::vector<char> fixed(static_cast<std::size_t>(n), 0);
  auto slack = [&](Eigen::Index i, double sign) { return sign * u[i] + 0.5; };

  Eigen::VectorXd z(n);
  std::vector<double> r;
  const int max_steps = 8 * static_cast<int>(n) + 16;
  for (int steps = 0; steps < max_steps;) {
    // The most violated bound.
    Eigen::Index p = -1;
    double sign_p = 0.0, s_p = -kBoundTolerance;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (fixed[static_cast<std::size_t>(i)]) continue;
      for (const double sign : {1.0, -1.0})
        if (slack(i, sign) < s_p) p = i, sign_p = sign, s_p = slack(i, sign);
    }
    if (p < 0) return finish(true);
    double multiplier_p = 0.0;
    for (; steps < max_steps; ++steps) {
      Eigen::Matrix4d K = Eigen::Matrix4d::Zero();
      for (Eigen::Index i = 0; i < n; ++i)
        if (!fixed[static_cast<std::size_t>(i)]) K.noalias() += M_.col(i) * M_.col(i).transpose();
      const Eigen::LDLT<Eigen::Matrix4d> ldlt(K);
      const Eigen::Vector4d r_eq = sign_p * ldlt.solve(M_.col(p));
      z.setZero();
      for (Eigen::Index i = 0; i < n; ++i)
        if (!fixed[static_cast<std::size_t>(i)]) z[i] = -M_.col(i).dot(r_eq);
      z[p] += sign_p;
      r.resize(active.size());
      double t1 = std::numeric_limits<double>::infinity();
      std::size_t drop = 0;
      for (std::size_t j = 0; j < active.size(); ++j) {
        r[j] = -active[j].sign * M_.col(active[j].i).dot(r_eq);
        if (r[j] > 1e-13 && active[j].multiplier / r[j] < t1) t1 = active[j].multiplier / r[j], drop = j;
      }
      const double zz = z.squaredNorm();
      const double t2 = zz > kDependentTolerance ? -s_p / zz : std::numeric_limits<double>::infinity();
      const double t = std::min(t1, t2);
      if (!std::isfinite(t)) {  // no f in the box gives w: back to the unboxed minimum
        u = M_pinv_ * b;
        return finish(false);
      }
      if (std::isfinite(t2)) u += t * z;
      for (std::size_t j = 0; j < active.size(); ++j) active[j].multiplier -= t * r[j];
      multiplier_p += t;
      if (t2 <= t1) {
        active.push_back({p, sign_p, multiplier_p});
        fixed[static_cast<std::size_t>(p)] = 1;
        ++steps;
        break;
      }
      fixed[static_cast<std::size_t>(active[drop].i)] = 0;
      active.erase(active.begin() + static_cast<std::ptrdiff_t>(drop));
      s_p = slack(p, sign_p);
    }
  }
  // Not reached for a well-posed problem (the method is finite); report it as not allocated.
  u = M_pinv_ * b;
  return finish(false);
}

}  // namespace amflat
