#include "amflat/control/dense_qp.hpp"

#include "amflat/math/small_cholesky.hpp"

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace amflat {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The working factorization of Goldfarb-Idnani: J = L^{-T} Q with G = L L^T, so that the
// first q columns of J span the normals of the active constraints (through R, upper
// triangular: J1^T N = R) and the rest their complement.
class ActiveSet {
 public:
  // J starts as L^{-T}; R is sized and zeroed here. Both are the caller's (a workspace's), so
  // that a solve allocates nothing once they have their size.
  ActiveSet(Eigen::MatrixXd& L_inv_T, Eigen::MatrixXd& R) : J_(L_inv_T), R_(R) { R_.setZero(J_.rows(), J_.rows()); }

  int size() const { return q_; }
  // Into the caller's vectors (sized n once: the solver's iterations allocate nothing).
  // d = J^T n: the new normal in the working basis.
  void coordinates(const Eigen::VectorXd& normal, Eigen::VectorXd& d) const { d.noalias() = J_.transpose() * normal; }
  // Primal step direction z = J2 d2 and dual direction r = R^{-1} d1 (in r's first q entries).
  void primal_direction(const Eigen::VectorXd& d, Eigen::VectorXd& z) const {
    const int n = static_cast<int>(d.size());
    z.noalias() = J_.rightCols(n - q_) * d.tail(n - q_);
  }
  void dual_direction(const Eigen::VectorXd& d, Eigen::VectorXd& r) const {
    r.head(q_) = R_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solve(d.head(q_));
  }

  // Adds the constraint with coordinates d (= J^T n, overwritten); false when it is linearly
  // dependent.
  bool add(Eigen::VectorXd& d) {
    const int n = static_cast<int>(d.size());
    for (int j = n - 1; j > q_; --j) {  // rotate d(q+1..n-1) into d(q)
      double c, s;
      if (!givens(d[j - 1], d[j], c, s)) continue;
      rotate_columns(j - 1, j, c, s);
    }
    if (std::abs(d[q_]) <= 1e-14 * std::max(1.0, d.norm())) return false;
    R_.col(q_).head(q_ + 1) = d.head(q_ + 1);
    ++q_;
    return true;
  }

  // Removes active constraint number l (0-based position) and restores R's triangle.
  void remove(int l) {
    for (int j = l; j < q_ - 1; ++j) R_.col(j) = R_.col(j + 1);
    R_.col(q_ - 1).setZero();
    for (int j = l; j < q_ - 1; ++j) {
      double c, s;
      double a = R_(j, j), b = R_(j + 1, j);
      if (!givens(a, b, c, s)) continue;
      for (int k = j; k < q_ - 1; ++k) {
        const double x = R_(j, k), y = R_(j + 1, k);
        R_(j, k) = c * x + s * y;
        R_(j + 1, k) = -s * x + c * y;
      }
      rotate_columns(j, j + 1, c, s);
    }
    --q_;
  }

 private:
  // Givens rotation with [c s; -s c] [a; b] = [r; 0]; a := r, b := 0. False when b is 0.
  static bool givens(double& a, double& b, double& c, double& s) {
    if (b == 0.0) return false;
    const double r = std::hypot(a, b);
    c = a / r;
    s = b / r;
    a = r;
    b = 0.0;
    return true;
  }
  // In place, row by row: no copies of the columns (this runs for every Givens rotation).
  void rotate_columns(int i, int j, double c, double s) {
    for (Eigen::Index r = 0; r < J_.rows(); ++r) {
      const double a = J_(r, i), b = J_(r, j);
      J_(r, i) = c * a + s * b;
      J_(r, j) = -s * a + c * b;
    }
  }

  Eigen::MatrixXd& J_;
  Eigen::MatrixXd& R_;
  int q_ = 0;
};

}  // namespace

const char* to_string(QpResult::Status status) {
  switch (status) {
    case QpResult::Status::Optimal: return "optimal";
    case QpResult::Status::Infeasible: return "infeasible";
    case QpResult::Status::NotPositiveDefinite: return "Hessian not positive definite";
    case QpResult::Status::IterationLimit: return "iteration limit";
  }
  return "?";
}

namespace {

// The solver proper, on rows of unit norm (or zero rows with d >= 0), into `out` with the
// workspace's scratch.
void solve_unit_rows(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
                     const Eigen::VectorXd& d, DenseQpWorkspace& w, QpResult& out) {
  const int n = static_cast<int>(g.size()), m = static_cast<int>(d.size());
  out.status = QpResult::Status::Optimal;
  out.objective = 0.0;
  out.iterations = 0;
  out.multipliers.setZero(m);
  SmallCholesky<Eigen::MatrixXd>& llt = w.llt;
  if (!llt.compute(H)) {
    out.status = QpResult::Status::NotPositiveDefinite;
    out.x.resize(0);
    return;
  }
  // In the solver's convention the constraints are s_i(x) = n_i^T x - b_i >= 0, n_i = -C_i.
  // J0 = L^{-T}: row j is L^{-1} e_j by forward substitution (for these small n, much cheaper
  // than Eigen's blocked triangular solve with the identity).
  const Eigen::MatrixXd& L = llt.matrixL();  // in the lower triangle
  Eigen::MatrixXd& L_inv_T = w.J;
  L_inv_T.setZero(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = j; i < n; ++i) {
      double sum = i == j ? 1.0 : 0.0;
      for (int l = j; l < i; ++l) sum -= L(i, l) * L_inv_T(j, l);
      L_inv_T(j, i) = sum / L(i, i);
    }
  ActiveSet active(L_inv_T, w.R);
  std::vector<int>& active_index = w.active_index;  // constraint of each active position
  std::vector<double>& u = w.u;                     // their multipliers
  active_index.clear();
  u.clear();
  active_index.reserve(n);  // at most n independent normals are active
  u.reserve(n);
  Eigen::VectorXd &normal = w.normal, &dv = w.dv, &z = w.z, &r = w.r;
  normal.resize(n), dv.resize(n), z.resize(n), r.resize(n);
  Eigen::VectorXd& x = out.x;
  x = g;
  llt.solve_in_place(x);
  x = -x;
  auto slack = [&](int i) { return d[i] - C.row(i).dot(x); };  // s_i(x)
  const int max_iterations = 50 * (n + m) + 100;

  for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
    // 1. The most violated constraint.
    int p = -1;
    // Violation relative to the row's own magnitudes: a global scale would let the
    // constraints with small numbers (e.g. a CLF row near V = 0) pass unenforced.
    double worst = 0.0;
    const double x_norm = x.norm();
    for (int i = 0; i < m; ++i) {
      bool is_active = false;
      for (int a : active_index) is_active |= a == i;
      if (is_active) continue;
      const double s = slack(i);  // unit rows: a distance in x
      const double tolerance = 1e-12 * (1.0 + std::abs(d[i]) + x_norm);
      if (s < -tolerance && s < worst) {
        worst = s;
        p = i;
      }
    }
    if (p < 0) {
      for (std::size_t a = 0; a < active_index.size(); ++a) out.multipliers[active_index[a]] = u[a];
      out.objective = 0.5 * x.dot(H * x) + g.dot(x);
      return;
    }
    normal = -C.row(p).transpose();
    double u_p = 0.0;
    // 2-3. Steps towards satisfying constraint p, dropping blocking constraints on the way.
    while (true) {
      active.coordinates(normal, dv);
      active.primal_direction(dv, z);
      active.dual_direction(dv, r);
      double t1 = kInf;  // largest dual step keeping the multipliers >= 0
      int l = -1;
      for (int j = 0; j < active.size(); ++j) {
        if (r[j] > 0.0 && u[j] / r[j] < t1) {
          t1 = u[j] / r[j];
          l = j;
        }
      }
      // s_p(x + t z) = s_p(x) + t n^T z = 0 with n^T z = |J2^T n|^2 >= 0; no primal step
      // when the normal lies in the span of the active ones.
      const double zn = z.dot(normal);
      const double t_full = zn > 1e-14 * std::max(1.0, normal.squaredNorm()) ? -slack(p) / zn : kInf;
      const double t = std::min(t1, t_full);
      if (!std::isfinite(t)) {
        out.status = QpResult::Status::Infeasible;
        out.x.resize(0);
        return;
      }
      for (int j = 0; j < active.size(); ++j) u[j] -= t * r[j];
      u_p += t;
      if (!std::isfinite(t_full)) {  // pure dual step: drop the blocking constraint
        active.remove(l);
        active_index.erase(active_index.begin() + l);
        u.erase(u.begin() + l);
        continue;
      }
      x += t * z;
      if (t == t_full) {
        active.coordinates(normal, dv);
        if (!active.add(dv)) {
          out.status = QpResult::Status::Infeasible;
          out.x.resize(0);
          return;
        }
        active_index.push_back(p);
        u.push_back(u_p);
        break;
      }
      active.remove(l);
      active_index.erase(active_index.begin() + l);
      u.erase(u.begin() + l);
    }
  }
  out.status = QpResult::Status::IterationLimit;
  out.x.resize(0);
}

}  // namespace

QpResult solve_dense_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
                        const Eigen::VectorXd& d) {
  DenseQpWorkspace work;
  QpResult out;
  solve_dense_qp(H, g, C, d, work, out);
  return out;
}

void solve_dense_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
                    const Eigen::VectorXd& d, DenseQpWorkspace& work, QpResult& out) {
  // Rows scaled to unit norm, so that the feasibility tolerance means the same for every row
  // whatever its units; the multipliers are scaled back.
  const Eigen::Index m = d.size();
  Eigen::VectorXd& norm = work.norm;
  norm.resize(m);
  Eigen::MatrixXd& C_unit = work.C_unit;
  Eigen::VectorXd& d_unit = work.d_unit;
  C_unit = C;
  d_unit = d;
  for (Eigen::Index i = 0; i < m; ++i) {
    norm[i] = C.row(i).norm();
    if (norm[i] > 0.0) {
      C_unit.row(i) /= norm[i];
      d_unit[i] /= norm[i];
    } else if (d[i] < 0.0) {  // 0 <= d_i fails whatever x is
      out = QpResult();
      out.status = QpResult::Status::Infeasible;
      out.multipliers = Eigen::VectorXd::Zero(m);
      return;
    }
  }
  solve_unit_rows(H, g, C_unit, d_unit, work, out);
  for (Eigen::Index i = 0; i < m; ++i)
    if (norm[i] > 0.0) out.multipliers[i] /= norm[i];
}

}  // namespace amflat
