// Speed of the trajectory optimization (issue 6 target: Ipopt at most 0.5 s for up to 10
// segments): one optimize_trajectory call (every solve and fine check included) on the knots
// of a shipped scene's waypoint plan (RRTConnect, seed 1), yaw straightened and reduced as
// `amflat plan` does (its collision refinement, which may add knots and re-solve, is not timed).
#include "amflat/optimization/trajectory_optimizer.hpp"
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <benchmark/benchmark.h>

#include <string>

namespace amflat {
namespace {

void BM_OptimizeScene(benchmark::State& state, const std::string& name) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name + ".yaml");
  const WaypointPlan plan = plan_waypoints(scene, waypoint_options(scene, PlanOptions{}));
  const double clearance = plan.required_clearance;
  const std::vector<TrajectoryKnot> knots =
      sparse_knots(scene, straighten_yaw(scene, knots_from_waypoints(scene, plan), clearance), clearance);
  OptimizationResult result;
  for (auto _ : state) {
    result = optimize_trajectory(scene, knots);
    benchmark::DoNotOptimize(result.duration);
  }
  state.counters["segments"] = static_cast<double>(knots.size() - 1);
  state.counters["iterations"] = result.iterations;
  state.counters["converged"] = result.converged;
}

BENCHMARK_CAPTURE(BM_OptimizeScene, paper_delivery, std::string("paper_delivery"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeScene, window_fold, std::string("window_fold"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeScene, shelf_pickup, std::string("shelf_pickup"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeScene, corridor, std::string("corridor"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeScene, arm3_nonplanar, std::string("arm3_nonplanar"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeScene, arm6_pipe_inspection, std::string("arm6_pipe_inspection"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeScene, tall_stack, std::string("tall_stack"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_OptimizeScene, heavy_payload, std::string("heavy_payload"))->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace amflat

BENCHMARK_MAIN();
