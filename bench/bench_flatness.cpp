// Speed of the flatness map, its Jacobian and the dynamic extension (issue 3 targets:
// forward map <= 5 us for k = 2 and <= 20 us for k = 6; with its Jacobian <= 50 us for
// k = 2; f_v and G_v <= 5 us for k = 2).
#include "amflat/flatness/dynamic_extension.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/flatness/inverse_map.hpp"
#include "flat_polynomials.hpp"

#include <benchmark/benchmark.h>

namespace amflat {
namespace {

struct Fixture {
  explicit Fixture(int k)
      : random(42), model(random.model(k, false, 0.3)), sigma(testing::random_flat_trajectory(random, k).at(0.4)) {}
  testing::RandomRobots random;
  Model model;
  FlatOutputs sigma;
};

void BM_FlatnessMap(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(flatness_map(f.model, f.sigma));
}

void BM_FlatnessMapWithJacobian(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(flatness_map_with_jacobian(f.model, f.sigma));
}

void BM_InverseFlatnessMap(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  const FlatnessMap m = flatness_map(f.model, f.sigma);
  const ExtendedState x = extended_state(m);
  for (auto _ : st) benchmark::DoNotOptimize(inverse_flatness_map(f.model, x));
}

void BM_DynamicExtension(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  const FlatnessMap m = flatness_map(f.model, f.sigma);
  const RigidBodyState s = rigid_body_state(m);
  for (auto _ : st) benchmark::DoNotOptimize(dynamic_extension(f.model, s, m.thrust, m.thrust_dot));
}

BENCHMARK(BM_FlatnessMap)->Arg(2)->Arg(6);
BENCHMARK(BM_FlatnessMapWithJacobian)->Arg(2)->Arg(6);
BENCHMARK(BM_InverseFlatnessMap)->Arg(2);
BENCHMARK(BM_DynamicExtension)->Arg(2)->Arg(6);

}  // namespace
}  // namespace amflat

BENCHMARK_MAIN();
