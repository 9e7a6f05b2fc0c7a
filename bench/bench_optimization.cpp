// Speed of the trajectory optimization (issue 6 target: Ipopt at most 0.5 s for up to 10
// segments): one optimize_trajectory call (every solve and fine check included) on the knots
// of a shipped scene's waypoint plan (RRTConnect, seed 1, at plan's default hover clearance),
// yaw straightened and reduced as `amflat plan` does, with the knots fixed and no clearance
// rows (the time allocation alone; BM_PlanScene times plan's default, path shaping included).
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

// Issue 16's end-to-end target: `amflat plan` in-process without tracking (audit included,
// files not written), per stage, on the k = 0 scenes (targets: 40 ms in all, optimization
// 15 ms) and the others (median 0.3 s, worst 1 s).
void BM_PlanScene(benchmark::State& state, const std::string& name) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name + ".yaml");
  PlanOptions options;
  options.track = false;
  StageTimes sum;
  int runs = 0;
  bool feasible = false;
  for (auto _ : state) {
    const PlanResult r = plan_trajectory(scene, options);
    feasible = r.feasible;
    sum.waypoints += r.times.waypoints;
    sum.optimization += r.times.optimization;
    sum.refinement += r.times.refinement;
    sum.audit += r.times.audit;
    ++runs;
  }
  const double ms = 1e3 / std::max(runs, 1);
  state.counters["waypoints_ms"] = sum.waypoints * ms;
  state.counters["optimization_ms"] = sum.optimization * ms;
  state.counters["refinement_ms"] = sum.refinement * ms;
  state.counters["audit_ms"] = sum.audit * ms;
  state.counters["feasible"] = feasible;
}

BENCHMARK_CAPTURE(BM_PlanScene, quad_k0, std::string("quad_k0"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanScene, forest_k0, std::string("forest_k0"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanScene, forest, std::string("forest"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanScene, corridor, std::string("corridor"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanScene, paper_delivery, std::string("paper_delivery"))->Unit(benchmark::kMillisecond);

// How far a cluttered scene's plan is from the same task without obstacles (same robot,
// limits, time weight, via points and stops): the obstacle-free plan's duration bounds what
// path shaping can reach on that objective (issue 16 asked for 20 % below the durations at its
// filing). One plan each per iteration; the ratio is the cluttered duration over the free one.
void BM_DurationAgainstObstacleFree(benchmark::State& state, const std::string& name) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name + ".yaml");
  Scene free = scene;
  free.world.obstacles.clear();
  PlanOptions options;
  options.track = false;
  double cluttered = 0.0, open = 0.0;
  for (auto _ : state) {
    const PlanResult a = plan_trajectory(scene, options), b = plan_trajectory(free, options);
    cluttered = a.feasible ? a.optimization.duration : 0.0;
    open = b.feasible ? b.optimization.duration : 0.0;
  }
  state.counters["duration_s"] = cluttered;
  state.counters["obstacle_free_s"] = open;
  state.counters["ratio"] = open > 0.0 ? cluttered / open : 0.0;
}

BENCHMARK_CAPTURE(BM_DurationAgainstObstacleFree, forest, std::string("forest"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_DurationAgainstObstacleFree, corridor, std::string("corridor"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_DurationAgainstObstacleFree, window_fold, std::string("window_fold"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_DurationAgainstObstacleFree, shelf_pickup, std::string("shelf_pickup"))->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_DurationAgainstObstacleFree, tall_stack, std::string("tall_stack"))->Unit(benchmark::kMillisecond)->Iterations(1);

// Cost growth with the number of segments (issue 16's table): a k = 2 arm (the test scenes' one)
// in an open world along a zigzag of planner-like waypoints 1 m apart (0.3 m to either side,
// the joints swinging 0.3 rad), rests at both ends: one optimize_trajectory call, fixed knots
// (the default) and shaped ones (path shaping, travel term). Each row is one call (a shaped
// one can reach Ipopt's 30 s CPU cap per solve).
Scene open_arm_scene() {
  return parse_scene(R"(
name: bench_segments
robot:
  base: {mass: 2.7, inertia: [0.03, 0.03, 0.05], collision: {type: cylinder, radius: 0.3, length: 0.1}}
  limits: {thrust: [2, 80], tilt_max: 0.6, base_torque: [4, 4, 2]}
  arm:
    mount: {xyz: [0, 0, -0.1], rpy: [1.5707963267948966, 0, 0]}
    links:
      - {dh: {a: 0.25}, mass: 0.25, com: [-0.125, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: [-3, 3], dq: 4, tau: 6}}
      - {dh: {a: 0.2}, mass: 0.25, com: [-0.1, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: [-3, 3], dq: 4, tau: 6}}
world:
  bounds: {min: [-5, -5, 0], max: [50, 5, 5]}
task:
  start: {xyz: [0, 0, 1], q: [0, 0]}
  goal: {xyz: [40, 0, 1], q: [0, 0]}
)",
                     "<bench>");
}

std::vector<TrajectoryKnot> zigzag_knots(int segments) {
  std::vector<TrajectoryKnot> knots(static_cast<std::size_t>(segments) + 1);
  for (int i = 0; i <= segments; ++i) {
    TrajectoryKnot& k = knots[static_cast<std::size_t>(i)];
    const bool end = i == 0 || i == segments;
    k.p_WB = {1.0 * i, end ? 0.0 : (i % 2 ? 0.3 : -0.3), 1.0};
    k.q = Eigen::Vector2d(end ? 0.0 : (i % 2 ? 0.3 : -0.3), 0.0);
    k.rest = k.exact = end;
  }
  return knots;
}

void BM_OptimizeSegments(benchmark::State& state, bool shape_path, const std::string& solver) {
  const Scene scene = open_arm_scene();
  const std::vector<TrajectoryKnot> knots = zigzag_knots(static_cast<int>(state.range(0)));
  OptimizerOptions options;
  options.shape_path = shape_path;
  options.solver = solver;
  OptimizationResult result;
  for (auto _ : state) {
    result = optimize_trajectory(scene, knots, options);
    benchmark::DoNotOptimize(result.duration);
  }
  state.counters["segments"] = static_cast<double>(knots.size() - 1);
  state.counters["iterations"] = result.iterations;
  state.counters["solves"] = result.solves;
  state.counters["converged"] = result.converged;
}

BENCHMARK_CAPTURE(BM_OptimizeSegments, fixed_knots, false, std::string("auto"))->Arg(2)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_OptimizeSegments, shaped_knots, true, std::string("auto"))->Arg(2)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond)->Iterations(1);
// The same problems with Ipopt alone (sparse KKT factorization by MUMPS), for the crossover.
BENCHMARK_CAPTURE(BM_OptimizeSegments, fixed_knots_ipopt, false, std::string("ipopt"))->Arg(2)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_OptimizeSegments, shaped_knots_ipopt, true, std::string("ipopt"))->Arg(2)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace amflat

BENCHMARK_MAIN();
