// The control Lyapunov function of the paper's Section VI on the output error of the
// dynamically extended system: h = [e1 (3), e2 (1 + k), e1' (3), e2' (1 + k), e1'' (3)], with
// e1 the error of p_e (relative degree 3) and e2 that of [yaw, eta] (relative degree 2), and
//   h' = F h + G mu,  mu = v - sigma_d^(r),  v = [p_e^(3), yaw'', eta''].
// The printed G_B = [0; I] does not follow h's row order: the rows of e2' take mu[3..] and
// the rows of e1'' take mu[0..2].
#pragma once

#include <Eigen/Core>

namespace amflat {

struct BrunovskyForm {
  Eigen::MatrixXd F;  // (11 + 2k) square
  Eigen::MatrixXd G;  // (11 + 2k) x (4 + k)
};
BrunovskyForm brunovsky_form(int dof);

struct ClfOptions {
  // Diagonal of Q (11 + 2k entries, h's order); empty: the paper's Q = I.
  Eigen::VectorXd q_diagonal;
  // Rapidly exponentially stabilizing form (Ames et al. 2014): V = h^T S P S h with
  // S = diag(1/eps^(r-1-j)) on the j-th derivative of a relative-degree-r output, which
  // multiplies the guaranteed rate by 1/eps. eps = 1 is the paper's CLF.
  double epsilon = 1.0;
};

struct Clf {
  BrunovskyForm form;
  Eigen::MatrixXd P;        // the CARE solution for (F, G, Q, I)
  Eigen::VectorXd scaling;  // the diagonal of S
  Eigen::MatrixXd P_eps;    // S P S, the matrix of V
  double rate = 0.0;        // 1/s: lambda_min(Q) / lambda_max(P) / eps, V' <= -rate V is enforceable
  double care_residual = 0.0;
  bool valid = false;
};

// Throws std::invalid_argument on a bad weight vector or eps <= 0.
Clf make_clf(int dof, const ClfOptions& options = {});

// V = h^T P_eps h and its Lie derivatives: V' = LfV + LgV mu.
struct ClfTerms {
  double V = 0.0;
  double LfV = 0.0;
  Eigen::RowVectorXd LgV;
};
ClfTerms clf_terms(const Clf& clf, const Eigen::VectorXd& h);

}  // namespace amflat
