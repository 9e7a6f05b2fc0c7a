// The control Lyapunov function of the paper's Section VI on the output error of the
// dynamically extended system, h' = F h + G mu with mu = v - sigma_d^(r),
// v = [p_e^(3), yaw'', eta''], and h stacked by derivative order:
//   Momentum (the paper): h = [e1 (3), e2 (1 + k), e1' (3), e2' (1 + k), e1'' (3)],
//     e1 = p_e - p_e,d (kg m/s, relative degree 3), e2 = [yaw, eta] - desired (rad, degree 2);
//   Position: h = [e0 (3), e2, e0', e2', e0'', e0'''] with e0 = m_t (c - c_d) (kg m), whose
//     derivative is e1: the same v, one integrator more, so that a CoM position offset is
//     corrected too (the momentum form leaves it in place).
// The printed G_B = [0; I] does not follow h's row order: the rows of e2' take mu[3..] and
// the rows of the last p-channel derivative take mu[0..2].
#pragma once

#include "amflat/model/joint_vector.hpp"

#include <Eigen/Core>

#include <array>

namespace amflat {

enum class TrackedOutput { Momentum, Position };
const char* to_string(TrackedOutput output);

// Relative degree of the p channel (3 for the momentum, 4 for the position); the yaw and
// joint channels have 2.
int p_channel_degree(TrackedOutput output);
int error_size(int dof, TrackedOutput output);  // 3 r_p + 2 (1 + k)

// Fixed capacity (r_p <= 4): the CLF terms are formed at every control update.
using ErrorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12 + 2 * (1 + kMaxArmJoints), 1>;
using YawJointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 1 + kMaxArmJoints, 1>;

struct BrunovskyForm {
  Eigen::MatrixXd F;  // error_size square
  Eigen::MatrixXd G;  // error_size x (4 + k)
};
BrunovskyForm brunovsky_form(int dof, TrackedOutput output = TrackedOutput::Momentum);

// The error derivatives in h's order: p[j] is the j-th derivative of the p-channel error
// (j < r_p; e0 or e1 first), e2[j] the j-th derivative of the yaw and joint errors.
ErrorVector stack_error(TrackedOutput output, const std::array<Eigen::Vector3d, 4>& p,
                        const std::array<YawJointVector, 2>& e2);

struct ClfOptions {
  TrackedOutput output = TrackedOutput::Momentum;
  // Diagonal of Q (error_size entries, h's order); empty: the paper's Q = I.
  Eigen::VectorXd q_diagonal;
  // Rapidly exponentially stabilizing form (Ames et al. 2014): V = h^T S P S h with
  // S = diag(1/eps^(r-1-j)) on the j-th derivative of a relative-degree-r output, which
  // multiplies the guaranteed rate by 1/eps. eps = 1 is the paper's CLF.
  double epsilon = 1.0;
};

struct Clf {
  TrackedOutput output = TrackedOutput::Momentum;
  BrunovskyForm form;
  Eigen::MatrixXd P;        // the CARE solution for (F, G, Q, I)
  Eigen::VectorXd scaling;  // the diagonal of S
  Eigen::MatrixXd P_eps;    // S P S, the matrix of V
  double epsilon = 1.0;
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
  Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, 4 + kMaxArmJoints> LgV;
};
ClfTerms clf_terms(const Clf& clf, const ErrorVector& h);

// The feedback mu = -(1/eps) G^T P S h that meets V' <= -rate V (the CARE's optimal gain).
ExtendedInputVector clf_nominal_feedback(const Clf& clf, const ErrorVector& h);

}  // namespace amflat
