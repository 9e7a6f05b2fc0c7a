#include "amflat/control/clf.hpp"

#include "amflat/control/care.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace amflat {
namespace {

// One block of h: the order-th derivative of the p channel (3 rows) or of yaw and joints.
struct ErrorBlock {
  bool p_channel;
  int order;
  int offset;
  int size;
};

// Blocks by derivative order, p channel first within an order (h's layout above).
std::vector<ErrorBlock> error_layout(int k, TrackedOutput output) {
  const int r_p = p_channel_degree(output);
  std::vector<ErrorBlock> blocks;
  blocks.reserve(r_p + 2);  // one allocation: stack_error runs at every update
  int offset = 0;
  for (int order = 0; order < r_p; ++order) {
    blocks.push_back({true, order, offset, 3});
    offset += 3;
    if (order < 2) {
      blocks.push_back({false, order, offset, 1 + k});
      offset += 1 + k;
    }
  }
  return blocks;
}

}  // namespace

const char* to_string(TrackedOutput output) {
  return output == TrackedOutput::Momentum ? "momentum" : "position";
}

int p_channel_degree(TrackedOutput output) { return output == TrackedOutput::Momentum ? 3 : 4; }

int error_size(int k, TrackedOutput output) { return 3 * p_channel_degree(output) + 2 * (1 + k); }

BrunovskyForm brunovsky_form(int k, TrackedOutput output) {
  const int n = error_size(k, output), m = 4 + k;
  const int r_p = p_channel_degree(output);
  BrunovskyForm b;
  b.F = Eigen::MatrixXd::Zero(n, n);
  b.G = Eigen::MatrixXd::Zero(n, m);
  const std::vector<ErrorBlock> blocks = error_layout(k, output);
  for (const ErrorBlock& block : blocks) {
    const int r = block.p_channel ? r_p : 2;
    if (block.order + 1 < r) {
      for (const ErrorBlock& next : blocks)
        if (next.p_channel == block.p_channel && next.order == block.order + 1)
          b.F.block(block.offset, next.offset, block.size, block.size).setIdentity();
    } else {
      b.G.block(block.offset, block.p_channel ? 0 : 3, block.size, block.size).setIdentity();
    }
  }
  return b;
}

ErrorVector stack_error(TrackedOutput output, const std::array<Eigen::Vector3d, 4>& p,
                        const std::array<YawJointVector, 2>& e2) {
  const int k = static_cast<int>(e2[0].size()) - 1;
  ErrorVector h(error_size(k, output));
  for (const ErrorBlock& block : error_layout(k, output))
    if (block.p_channel) h.segment<3>(block.offset) = p[block.order];
    else h.segment(block.offset, block.size) = e2[block.order];
  return h;
}

Clf make_clf(int k, const ClfOptions& options) {
  const int n = error_size(k, options.output), m = 4 + k;
  if (!(options.epsilon >= 1e-3) || !(options.epsilon <= 1e3))
    throw std::invalid_argument("CLF epsilon must be in [1e-3, 1e3] (the scaling S grows as eps^-3)");
  const Eigen::VectorXd q = options.q_diagonal.size() ? options.q_diagonal : Eigen::VectorXd::Ones(n);
  if (q.size() != n || !(q.array() > 0.0).all() || !q.allFinite())
    throw std::invalid_argument("CLF weights: need " + std::to_string(n) + " positive entries");
  Clf clf;
  clf.output = options.output;
  clf.epsilon = options.epsilon;
  clf.form = brunovsky_form(k, options.output);
  const CareSolution care = solve_care(clf.form.F, clf.form.G, Eigen::MatrixXd(q.asDiagonal()),
                                       Eigen::MatrixXd::Identity(m, m));
  clf.P = care.P;
  clf.care_residual = care.residual;
  clf.valid = care.converged;
  // S = 1 / eps^(r - 1 - j) on the j-th derivative of a relative-degree-r channel.
  const int r_p = p_channel_degree(options.output);
  clf.scaling.resize(n);
  for (const ErrorBlock& block : error_layout(k, options.output)) {
    const int r = block.p_channel ? r_p : 2;
    clf.scaling.segment(block.offset, block.size).setConstant(std::pow(options.epsilon, -(r - 1 - block.order)));
  }
  clf.P_eps = clf.scaling.asDiagonal() * clf.P * clf.scaling.asDiagonal();
  const double lambda_max_P = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(clf.P).eigenvalues().maxCoeff();
  clf.rate = q.minCoeff() / lambda_max_P / options.epsilon;
  return clf;
}

ClfTerms clf_terms(const Clf& clf, const ErrorVector& h) {
  ClfTerms t;
  ErrorVector Ph(h.size());
  Ph.noalias() = clf.P_eps * h;
  t.V = h.dot(Ph);
  ErrorVector Fh(h.size());
  Fh.noalias() = clf.form.F * h;
  t.LfV = 2.0 * Ph.dot(Fh);
  t.LgV.resize(clf.form.G.cols());
  t.LgV.noalias() = 2.0 * Ph.transpose() * clf.form.G;
  return t;
}

ExtendedInputVector clf_nominal_feedback(const Clf& clf, const ErrorVector& h) {
  ErrorVector Sh = clf.scaling.asDiagonal() * h, PSh(h.size());
  PSh.noalias() = clf.P * Sh;
  ExtendedInputVector mu(clf.form.G.cols());
  mu.noalias() = -(1.0 / clf.epsilon) * clf.form.G.transpose() * PSh;
  return mu;
}

}  // namespace amflat
