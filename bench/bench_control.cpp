// Speed of the controller: the CARE of the Brunovsky form (once per run), the dense QP at
// the CLF-QP's size for k = 2, one whole CLF-QP update (issue 18's target: <= 10 us for
// k = 2) and 10 s of closed loop at 1 kHz on the paper's task (issue 18's target: <= 0.1 s).
#include "amflat/control/care.hpp"
#include "amflat/control/clf_qp.hpp"
#include "amflat/control/dense_qp.hpp"
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/sim/closed_loop.hpp"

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

Scene paper_scene() { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml"); }

// One update as the loop runs it: measurement to command (inverse map, f_v and G_v, CLF
// terms, QP) plus the flatness map of the desired outputs for the feedforward; off the
// trajectory (0.05 m, 0.05 rad) so that the feedback and the constraints are exercised.
void BM_ClfQpUpdateK2(benchmark::State& st) {
  const Scene scene = paper_scene();
  const Model model = make_model(scene);
  const RestToRestTrajectory desired = task_rest_to_rest(scene);
  ClfQpOptions options = st.range(0) == 0 ? default_clf_qp_options() : paper_clf_qp_options();
  ClfQpController controller(model, options);
  const FlatOutputs d = desired.at(1.0);
  const FlatnessMap map = flatness_map(model, d);
  ExtendedMeasurement x{rigid_body_state(map), map.thrust + 0.5, map.thrust_dot, Eigen::Vector3d::Zero(), {}};
  x.state.p_WB += Eigen::Vector3d(0.05, -0.05, 0.05);
  x.state.q.array() += 0.05;
  for (auto _ : st) {
    const FlatnessMap m = flatness_map(controller.model(), d);
    benchmark::DoNotOptimize(controller.update(x, d, m));
  }
  st.SetLabel(st.range(0) == 0 ? "default tuning" : "paper form");
}

// 10 s of the paper's task (7.4 s of moves and 2.6 s of hover) from an offset, 1 kHz, two
// RK4 steps per period, everything recorded.
void BM_ClosedLoop10sK2(benchmark::State& st) {
  const Scene scene = paper_scene();
  const Model model = make_model(scene);
  const RestToRestTrajectory desired = task_rest_to_rest(scene);
  ClosedLoopOptions loop;
  loop.substeps = static_cast<int>(st.range(0));
  loop.hold_time = 10.0 - (desired.end_time() - desired.start_time());
  Disturbances d;
  d.initial_offset = Eigen::VectorXd::Constant(6, 0.1);
  for (auto _ : st) benchmark::DoNotOptimize(simulate_closed_loop(model, desired, default_clf_qp_options(), loop, d));
  st.SetLabel(std::to_string(st.range(0)) + " RK4 steps per period");
}

BENCHMARK(BM_CareBrunovskyK2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DenseQpClfSize);
BENCHMARK(BM_ClfQpUpdateK2)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ClosedLoop10sK2)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace amflat

BENCHMARK_MAIN();
