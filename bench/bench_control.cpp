// Speed of the controller's numerical pieces: the CARE of the Brunovsky form (once per run)
// and the dense QP at the CLF-QP's size for k = 2 (7 variables with the slack, 16 rows).
#include "amflat/control/care.hpp"
#include "amflat/control/dense_qp.hpp"

#include <benchmark/benchmark.h>

#include <random>

namespace amflat {
namespace {

void BM_CareBrunovskyK2(benchmark::State& st) {
  const int k = 2, n = 11 + 2 * k, m = 4 + k;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n, n), G = Eigen::MatrixXd::Zero(n, m);
  F.topRightCorner(7 + k, 7 + k).setIdentity();
  G.block(7 + k, 3, 1 + k, 1 + k).setIdentity();
  G.block(8 + 2 * k, 0, 3, 3).setIdentity();
  for (auto _ : st)
    benchmark::DoNotOptimize(solve_care(F, G, Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Identity(m, m)));
}

void BM_DenseQpClfSize(benchmark::State& st) {
  std::mt19937 rng(1);
  std::normal_distribution<double> normal;
  const int n = 7, m = 16;
  Eigen::MatrixXd A(n, n), C(m, n);
  for (int i = 0; i < A.size(); ++i) A(i) = normal(rng);
  for (int i = 0; i < C.size(); ++i) C(i) = normal(rng);
  const Eigen::MatrixXd H = A * A.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd g(n), d(m);
  for (int i = 0; i < n; ++i) g[i] = 3.0 * normal(rng);
  for (int i = 0; i < m; ++i) d[i] = std::abs(normal(rng));
  for (auto _ : st) benchmark::DoNotOptimize(solve_dense_qp(H, g, C, d));
}

BENCHMARK(BM_CareBrunovskyK2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseQpClfSize);

}  // namespace
}  // namespace amflat

BENCHMARK_MAIN();
