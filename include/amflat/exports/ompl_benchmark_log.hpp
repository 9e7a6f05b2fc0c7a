// A batch of plans as OMPL's benchmark log (the text ompl::tools::Benchmark::saveResultsToStream
// writes and ompl_benchmark_statistics turns into a Planner Arena database): one experiment
// (the batch), one planner (amflat plan with its OMPL waypoint planner), one run per scene.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace amflat::exports {

struct BenchmarkRun {
  std::string scene;    // the batch's name of the scene
  std::string verdict;  // one of kBenchmarkVerdicts
  bool waypoints_solved = false;
  // s, s, s, s, m (the waypoint path's weighted length), m; none: no value (NULL in the database)
  std::optional<double> time, waypoint_time, optimization_time, trajectory_duration, solution_length, min_clearance;
};

// The values of the `verdict ENUM` run property, in the order of their codes.
inline const std::vector<std::string> kBenchmarkVerdicts = {"feasible", "infeasible", "timeout", "crash", "error"};

struct BenchmarkExperiment {
  std::string name;        // one word (the script keeps the line's last word)
  std::string host;
  std::string start_date;  // "2025-01-01T12:00:00"
  std::string setup;       // free text, any lines
  unsigned long seed = 1;
  std::optional<double> time_limit;  // s per run; none: unlimited (written inf)
  double total_time = 0.0;           // s, the batch's wall time
  std::string planner;               // the planner configuration's name (one line)
  std::vector<std::pair<std::string, std::string>> settings;  // its common properties
  std::vector<BenchmarkRun> runs;
};

// The log's text. OMPL's conventions: run properties sorted by name, "name TYPE" lines, each
// value followed by "; " (the script drops what follows the last one), booleans 1 / 0, missing
// values empty, reals with 17 significant digits. Throws std::invalid_argument for a verdict
// not in kBenchmarkVerdicts.
std::string ompl_benchmark_log(const BenchmarkExperiment& experiment);

// A log ompl_benchmark_log wrote, read back (to merge shards' logs): throws
// std::invalid_argument "FILE:LINE: expected ..." for anything else, another OMPL program's log
// included (its run properties differ).
BenchmarkExperiment read_ompl_benchmark_log(const std::string& path);

// The run properties' "name TYPE" lines, in the log's order.
const std::vector<std::string>& benchmark_run_properties();

}  // namespace amflat::exports
