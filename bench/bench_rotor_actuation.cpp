// Speed of the rotor actuation model for a 450 mm quad X, a 680 mm hexacopter and a 1000 mm
// octocopter: the wrench polytope's rows at one wrench (what a planner evaluates per collocation
// point; target <= 0.2 us for the hexacopter), the allocation of a wrench to rotor thrusts inside
// and outside the polytope, and building the model (once per robot).
#include "amflat/limits/limit_set.hpp"
#include "amflat/model/rotor_actuation.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace amflat {
namespace {

std::vector<RotorDescription> ring(int n, double arm, double f_max, double c) {
  std::vector<RotorDescription> rotors(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    // A quad X has its arms at 45 degrees to x; the hexa- and octocopter have one along x.
    const double a = (n == 4 ? 0.25 : 0.0) * M_PI + 2.0 * M_PI * i / n;
    RotorDescription& r = rotors[static_cast<std::size_t>(i)];
    r.xyz_B = Eigen::Vector3d(arm * std::cos(a), arm * std::sin(a), 0.0);
    r.spin = i % 2 == 0 ? RotorDescription::Spin::Cw : RotorDescription::Spin::Ccw;
    r.thrust_min = 0.0;
    r.thrust_max = f_max;
    r.torque_coefficient = c;
  }
  return rotors;
}

std::vector<RotorDescription> layout(int n) {
  if (n == 4) return ring(4, 0.225, 8.0, 0.013);
  if (n == 6) return ring(6, 0.34, 15.0, 0.016);
  return ring(8, 0.5, 20.0, 0.018);
}

// 1024 wrenches from thrusts up to `beyond` of the range outside the ranges, kept either inside
// or outside the polytope.
std::vector<Eigen::Vector4d> wrenches(const RotorActuation& actuation, bool inside) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-0.3, 1.3);
  std::vector<Eigen::Vector4d> out;
  while (out.size() < 1024) {
    Eigen::VectorXd f(actuation.rotors());
    for (Eigen::Index i = 0; i < f.size(); ++i)
      f[i] = actuation.rotor_min()[i] + unit(rng) * (actuation.rotor_max()[i] - actuation.rotor_min()[i]);
    const Eigen::Vector4d w = actuation.A() * f;
    if (actuation.contains(w) == inside) out.push_back(w);
  }
  return out;
}

void BM_Margin(benchmark::State& st) {
  const RotorActuation actuation(layout(static_cast<int>(st.range(0))));
  const std::vector<Eigen::Vector4d> w = wrenches(actuation, true);
  std::size_t k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(actuation.margin(w[k++ & 1023]));
  }
  st.counters["rows"] = static_cast<double>(actuation.polytope().h.size());
}

void BM_Margins(benchmark::State& st) {
  const RotorActuation actuation(layout(static_cast<int>(st.range(0))));
  const std::vector<Eigen::Vector4d> w = wrenches(actuation, true);
  Eigen::VectorXd out(actuation.polytope().h.size());
  std::size_t k = 0;
  for (auto _ : st) {
    actuation.margins(w[k++ & 1023], out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  st.counters["rows"] = static_cast<double>(out.size());
}

void BM_AllocateInside(benchmark::State& st) {
  const RotorActuation actuation(layout(static_cast<int>(st.range(0))));
  const std::vector<Eigen::Vector4d> w = wrenches(actuation, true);
  std::size_t k = 0;
  for (auto _ : st) benchmark::DoNotOptimize(actuation.allocate(w[k++ & 1023]));
}

void BM_AllocateOutside(benchmark::State& st) {
  const RotorActuation actuation(layout(static_cast<int>(st.range(0))));
  const std::vector<Eigen::Vector4d> w = wrenches(actuation, false);
  std::size_t k = 0;
  for (auto _ : st) benchmark::DoNotOptimize(actuation.allocate(w[k++ & 1023]));
}

void BM_Build(benchmark::State& st) {
  const std::vector<RotorDescription> rotors = layout(static_cast<int>(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(RotorActuation(rotors, 0.1));
}

BENCHMARK(BM_Margin)->Arg(4)->Arg(6)->Arg(8);
BENCHMARK(BM_Margins)->Arg(4)->Arg(6)->Arg(8);
BENCHMARK(BM_AllocateInside)->Arg(4)->Arg(6)->Arg(8);
BENCHMARK(BM_AllocateOutside)->Arg(4)->Arg(6)->Arg(8);
BENCHMARK(BM_Build)->Arg(4)->Arg(6)->Arg(8)->Unit(benchmark::kMicrosecond);

// All of the optimizer's limit rows with their Jacobian at one collocation point, for the
// shipped hexacopter scene (rotor facets, tilt, speed, body rates, torques, joints), given the
// flatness map's value and Jacobian (the map itself is bench_flatness's).
void BM_LimitRowsHexacopter(benchmark::State& st) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/hex_delivery.yaml");
  const LimitSet limits(scene);
  const Model model = make_model(scene);
  FlatOutputs sigma;
  for (auto& c : sigma.c) c.setZero();
  sigma.c[0] = Eigen::Vector3d(1, 1, 1.5);
  sigma.c[1] = Eigen::Vector3d(0.8, -0.3, 0.2);
  sigma.c[2] = Eigen::Vector3d(1.5, 0.5, -0.4);
  sigma.c[3] = Eigen::Vector3d(0.3, 0.2, 0.1);
  sigma.yaw = {0.3, 0.2, 0.1};
  for (auto& e : sigma.eta) e = Eigen::VectorXd::Constant(model.dof(), 0.1);
  sigma.eta[0] << -0.3, 0.2;
  const FlatnessJacobian map = flatness_map_with_jacobian(model, sigma);
  Eigen::VectorXd g;
  Eigen::MatrixXd J;
  for (auto _ : st) {
    limits.row_values(map, g, &J);
    benchmark::DoNotOptimize(J.data());
  }
  st.counters["rows"] = limits.rows();
}
BENCHMARK(BM_LimitRowsHexacopter);

}  // namespace
}  // namespace amflat

BENCHMARK_MAIN();
