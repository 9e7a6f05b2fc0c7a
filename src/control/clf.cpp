#include "amflat/control/clf.hpp"

#include "amflat/control/care.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <stdexcept>

namespace amflat {

BrunovskyForm brunovsky_form(int k) {
  const int n = 11 + 2 * k, m = 4 + k;
  BrunovskyForm b;
  b.F = Eigen::MatrixXd::Zero(n, n);
  b.F.topRightCorner(7 + k, 7 + k).setIdentity();  // (e1, e2, e1')' = (e1', e2', e1'')
  b.G = Eigen::MatrixXd::Zero(n, m);
  b.G.block(7 + k, 3, 1 + k, 1 + k).setIdentity();  // e2'' = mu[3..]
  b.G.block(8 + 2 * k, 0, 3, 3).setIdentity();      // e1''' = mu[0..2]
  return b;
}

Clf make_clf(int k, const ClfOptions& options) {
  const int n = 11 + 2 * k, m = 4 + k;
  if (!(options.epsilon > 0.0)) throw std::invalid_argument("CLF epsilon must be > 0");
  const Eigen::VectorXd q = options.q_diagonal.size() ? options.q_diagonal : Eigen::VectorXd::Ones(n);
  if (q.size() != n || !(q.array() > 0.0).all())
    throw std::invalid_argument("CLF weights: need " + std::to_string(n) + " positive entries");
  Clf clf;
  clf.form = brunovsky_form(k);
  const CareSolution care = solve_care(clf.form.F, clf.form.G, Eigen::MatrixXd(q.asDiagonal()),
                                       Eigen::MatrixXd::Identity(m, m));
  clf.P = care.P;
  clf.care_residual = care.residual;
  clf.valid = care.converged;
  // S: e1 / eps^2, e2 / eps, e1' / eps, e2' / 1, e1'' / 1.
  const double e = options.epsilon;
  Eigen::VectorXd s(n);
  s << Eigen::VectorXd::Constant(3, 1.0 / (e * e)), Eigen::VectorXd::Constant(1 + k, 1.0 / e),
      Eigen::VectorXd::Constant(3, 1.0 / e), Eigen::VectorXd::Ones(1 + k), Eigen::VectorXd::Ones(3);
  clf.scaling = s;
  clf.P_eps = s.asDiagonal() * clf.P * s.asDiagonal();
  const double lambda_max_P = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(clf.P).eigenvalues().maxCoeff();
  clf.rate = q.minCoeff() / lambda_max_P / e;
  return clf;
}

ClfTerms clf_terms(const Clf& clf, const Eigen::VectorXd& h) {
  ClfTerms t;
  const Eigen::VectorXd Ph = clf.P_eps * h;
  t.V = h.dot(Ph);
  t.LfV = 2.0 * Ph.dot(clf.form.F * h);
  t.LgV = 2.0 * Ph.transpose() * clf.form.G;
  return t;
}

}  // namespace amflat
