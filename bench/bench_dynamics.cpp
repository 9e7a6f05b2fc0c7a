// Speed of the dynamics: mass matrices, the reduced f(q) + G(q) u, rigid-body forward
// dynamics, and 10 s of open-loop simulation at 1 ms steps.
// Targets (issue 2): forward dynamics k = 2 <= 2 us; 10 s simulation k = 2 <= 0.1 s.
#include "amflat/model/hover.hpp"
#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/model/state_conversion.hpp"
#include "amflat/sim/simulate.hpp"
#include "random_models.hpp"

#include <benchmark/benchmark.h>

namespace amflat {
namespace {

struct Fixture {
  explicit Fixture(int k) : random(42), model(random.model(k, false, 0.3)), state(random.state(k)), input(random.input(k)) {}
  testing::RandomRobots random;
  Model model;
  RigidBodyState state;
  ControlInput input;
};

void BM_RigidBodyMassMatrix(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(rigid_body_mass_matrix(f.model, f.state.q));
}

void BM_ReducedMassMatrix(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  ReducedTerms terms;
  for (auto _ : st) {
    compute_reduced_terms(f.model, f.state.q, terms);
    benchmark::DoNotOptimize(terms.M.data());
  }
}

void BM_ReducedControlAffine(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  ReducedTerms terms;
  compute_reduced_terms(f.model, f.state.q, terms);
  const ReducedState r = reduced_from_rigid(terms, f.state);
  Eigen::VectorXd fq;
  Eigen::MatrixXd G;
  const Eigen::VectorXd u = to_paper_input_vector(f.input);
  for (auto _ : st) {
    compute_reduced_terms(f.model, r.eta, terms);
    reduced_control_affine(f.model, terms, r, fq, G);
    benchmark::DoNotOptimize((fq + G * u).eval());
  }
}

void BM_RigidBodyForwardDynamics(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(rigid_body_forward_dynamics(f.model, f.state, f.input));
}

void BM_Simulate10s(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  TaskPoint p;
  p.q = f.random.vector(f.model.dof(), -1, 1);
  ControlInput u = static_hover_input(f.model, p.q);
  u.tau_B.z() += 0.002;  // a slow yaw spin: stays clear of the reduced model's pitch singularity
  SimulationOptions options;
  options.duration = 10.0;
  options.dt = 1e-3;
  options.plant = st.range(1) ? PlantModel::Reduced : PlantModel::RigidBody;
  for (auto _ : st) benchmark::DoNotOptimize(simulate_open_loop(f.model, hover_state(p), constant_schedule(u), options));
  st.SetLabel(st.range(1) ? "reduced plant" : "rigid-body plant");
}

BENCHMARK(BM_RigidBodyMassMatrix)->Arg(2)->Arg(6);
BENCHMARK(BM_ReducedMassMatrix)->Arg(2)->Arg(6);
BENCHMARK(BM_ReducedControlAffine)->Arg(2)->Arg(6);
BENCHMARK(BM_RigidBodyForwardDynamics)->Arg(2)->Arg(6);
BENCHMARK(BM_Simulate10s)->Args({2, 0})->Args({2, 1})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace amflat

BENCHMARK_MAIN();
