// The subcommands of `amflat`, kept free of CLI11 (which is slow to compile) so that each
// lives in its own file and main.cpp only maps options onto these structs.
#pragma once

#include "amflat/io/sample_spacing.hpp"
#include "amflat/sim/robustness.hpp"

#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace amflat::cli {

// Exit codes shared by every subcommand.
constexpr int kExitOk = 0;
constexpr int kExitInfeasible = 1;  // valid input, but the result is infeasible or diverged
constexpr int kExitBadInput = 2;

// A number as a message prints it: the stream's default, 6 significant digits ("0.6", "1e-08").
inline std::string short_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

struct CheckSceneOptions {
  std::string scene_path;
};
int run_check_scene(const CheckSceneOptions& options);

struct SimulateOptions {
  std::string scene_path;
  std::string inputs_path;  // empty: hold the static hover inputs of the task start
  std::string out_path;
  double duration = 0.0;
  double dt = 1e-3;
  double output_dt = kMaxSampleSpacing;
  std::string model = "rigid";  // rigid | reduced
};
int run_simulate(const SimulateOptions& options);

struct FlatmapOptions {
  std::string scene_path;
  std::string flat_path;
  std::string out_path;
};
int run_flatmap(const FlatmapOptions& options);

struct TrackOptions {
  std::string scene_path;
  std::string trajectory_path;  // flat-output CSV; empty: the scene's task as rest-to-rest moves
  std::string plan_dir;         // a plan's output folder (its polynomials.json), instead
  std::string out_dir;
  std::vector<double> initial_offset;  // dx, dy, dz, dyaw, dq1..dqk
  double rate = 1000.0;                // Hz
  bool paper = false;                  // the paper's controller (momentum output, Q = I, eps = 1, min-norm v)
  std::string objective;               // paper | feedforward | feedback; empty: the preset's
  std::string output;                  // momentum | position; empty: the preset's
  std::optional<double> epsilon;
  std::optional<double> thrust_ddot_max;  // N/s^2
  std::optional<double> observer_bandwidth;  // rad/s; default 20 (0 with --paper)
  std::optional<double> disturbance_observer_bandwidth;  // rad/s, the v channel's bias; default 60 (0 with --paper)
  double hold = 0.0;                   // s of hover after the trajectory
  double tube_position = 0.01;         // m, the tube's CoM tolerance per axis
  double tube_angle = 0.01;            // rad, the tube's yaw and joint tolerance
  std::string input_hold = "foh";      // zoh | foh
  int substeps = 1;
  double output_dt = kMaxSampleSpacing;
  double mass_error = 0.0;
  bool unknown_payload = false;
  double noise_position = 0.0, noise_attitude = 0.0, noise_velocity = 0.0, noise_rate = 0.0, noise_joint = 0.0,
         noise_joint_rate = 0.0;
  unsigned seed = 1;
  std::optional<unsigned> trial;  // re-fly robustness trial SEED of the plan in plan_dir
};
int run_track(const TrackOptions& options);

struct WaypointsOptions {
  std::string scene_path;
  std::string out_path;
  std::string planner = "rrtconnect";
  double time_limit = 30.0;  // s per leg, a safety cap
  unsigned iterations = 10000;  // the planner's budget per leg
  unsigned seed = 1;
  std::string objective = "length";
  double bridge_share = 0.6;  // PlannerOptions::bridge_share
  bool tilt_allowance = false;  // inflate every obstacle by the tilt allowance (plan --tilt-allowance)
};
int run_waypoints(const WaypointsOptions& options);

struct PlanCommandOptions {
  std::string scene_path;
  std::string out_dir;
  std::string planner = "rrtconnect";
  double planner_time_limit = 30.0;  // s per leg, a safety cap
  unsigned planner_iterations = 10000;  // the planner's budget per leg
  double bridge_share = 0.6;            // PlannerOptions::bridge_share
  unsigned seed = 1;
  std::string objective = "smooth";  // smooth | time
  std::string solver = "auto";       // auto | sqp | ipopt
  std::optional<double> time_weight;
  std::optional<double> actuator_reserve, tilt_reserve, joint_rate_reserve;
  double trajectory_dt = 0.005;      // s between rows of trajectory.csv
  bool no_track = false;
  bool motion_clearance = true;
  double tube_position = 0.01;  // m, the tracking stage's tube: CoM tolerance per axis
  double tube_angle = 0.01;     // rad, yaw and each joint
  std::optional<double> travel_weight;
  int ipopt_print_level = 0;
  RobustnessOptions robustness;
  bool no_control_delay = false;
};
int run_plan(const PlanCommandOptions& options);

struct VerifyOptions {
  std::string scene_path;
  std::string trajectory_path;
  std::string out_path;  // report.json to write; empty: print only
  std::optional<double> clearance;  // m; default the scene's world.clearance
};
int run_verify(const VerifyOptions& options);

struct ReportOptions {
  std::string dir;  // a plan's output folder
};
int run_report(const ReportOptions& options);

struct BatchOptions {
  std::vector<std::string> scenes;  // scene files and folders (their *.yaml files)
  std::string out_dir;
  int jobs = 0;                     // plans at a time; 0: the number of cores
  std::string shard;                // "I/N": every N-th scene of the sorted set from the I-th; empty: all
  std::optional<double> timeout;    // s per scene, then the plan is killed; none: no limit
  bool check_expect = false;        // exit by the scenes' `expect`, not by feasibility
  // Forwarded to every `amflat plan`.
  std::optional<double> planner_time_limit;
  std::optional<unsigned> seed;
  bool no_track = false;
  std::optional<int> trials;
  std::string ompl_log;  // OMPL benchmark log to write (one run per scene); empty: none
};
int run_batch(const BatchOptions& options);

struct BatchMergeOptions {
  std::vector<std::string> dirs;  // the shards' --out folders
  std::string out_dir;
  std::string ompl_log;  // the merged OMPL log to write; empty: none
};
int run_batch_merge(const BatchMergeOptions& options);

struct ExportOptions {
  std::string dir;         // a plan's output folder
  std::string format;      // px4 | ros
  std::string out_path;    // the base's setpoints
  std::string joints_out;  // the arm's joint trajectory; empty: out_path with "_joints" before its extension
  std::optional<double> rate;  // Hz; none: trajectory.csv's rows
  std::string scene_path;  // empty: the scene report.json names
};
int run_export(const ExportOptions& options);

}  // namespace amflat::cli
