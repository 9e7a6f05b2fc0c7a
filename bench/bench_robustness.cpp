// Speed of plan's robustness stage (issue 18 item 4 target: 20 trials of a 10 s plan on 2
// cores within 1 s): the stage as plan runs it (draws, closed loops, outcomes, envelope) on
// tall_stack's plan (10.0 s, k = 2), planned once in the setup with plan's defaults, 20
// trials on 2 threads. Wall time is the figure (the trials run in threads) on two idle
// cores; on a shared machine the counter cpu_per_thread_ms (the process's CPU time over all
// threads, per iteration and thread) is what two idle cores would take.
#include "amflat/model/model.hpp"
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/sim/robustness.hpp"

#include <benchmark/benchmark.h>

#include <ctime>
#include <stdexcept>
#include <string>

namespace amflat {
namespace {

void BM_RobustnessTrials(benchmark::State& state, const std::string& name) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name + ".yaml");
  PlanOptions options;
  options.robustness.trials = 0;  // the stage is timed below
  const PlanResult plan = plan_trajectory(scene, options);
  if (!plan.feasible || !plan.optimization.trajectory) throw std::runtime_error(name + ": no feasible plan to fly");
  const Model model = make_model(scene);
  RobustnessOptions robustness;
  robustness.trials = static_cast<int>(state.range(0));
  robustness.jobs = static_cast<int>(state.range(1));
  robustness.ranges.drag_area = base_drag_area(scene);
  double success_rate = 0.0;
  const std::clock_t cpu_start = std::clock();
  for (auto _ : state) {
    const RobustnessResult r = run_robustness_trials(model, *plan.optimization.trajectory, options.controller,
                                                     options.closed_loop, robustness);
    success_rate = r.success_rate;
  }
  const double cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  state.counters["cpu_per_thread_ms"] =
      1e3 * cpu_s / static_cast<double>(state.iterations()) / static_cast<double>(robustness.jobs);
  state.counters["plan_s"] = plan.optimization.trajectory->end_time() - plan.optimization.trajectory->start_time();
  state.counters["success_rate"] = success_rate;
}

BENCHMARK_CAPTURE(BM_RobustnessTrials, tall_stack, std::string("tall_stack"))
    ->Args({20, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace amflat

BENCHMARK_MAIN();
