// amflat: trajectory planning and verification for aerial manipulators.
#include "commands.hpp"

#include "amflat/exports/exact_samples.hpp"
#include "amflat/io/sample_spacing.hpp"

#include "amflat/optimization/trajectory_optimizer.hpp"
#include "amflat/planning/waypoint_planner.hpp"

#include <CLI/CLI.hpp>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <sstream>

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The text is one whole number / one finite double (no trailing characters).
bool parse_whole(const std::string& text, long long& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  value = std::strtoll(text.c_str(), &end, 10);
  return errno == 0 && end == text.c_str() + text.size();
}
bool parse_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(value);  // an underflow (1e-320) is a number
}

// A finite number in an interval ("(0, 0.005] s"); CLI11 puts the option's name in front of
// the message ("--dt: must be a number in (0, 0.005] s, got 'nan'"). An infinite bound is open.
CLI::Validator number_in(double low, bool low_open, double high, bool high_open, const std::string& unit = "") {
  const std::string range = std::string(low_open ? "(" : "[") + amflat::cli::short_number(low) + ", " +
                            (std::isinf(high) ? "inf)" : amflat::cli::short_number(high) + (high_open ? ")" : "]")) +
                            (unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [=](const std::string& text) {
        double v = 0.0;
        const bool ok = parse_number(text, v) && (low_open ? v > low : v >= low) && (high_open ? v < high : v <= high);
        return ok ? std::string() : "must be a finite number in " + range + ", got '" + text + "'";
      },
      "NUMBER in " + range);
}

CLI::Validator whole_in(long long low, long long high) {
  const std::string range = "[" + std::to_string(low) + ", " + std::to_string(high) + "]";
  return CLI::Validator(
      [=](const std::string& text) {
        long long v = 0;
        const bool ok = parse_whole(text, v) && v >= low && v <= high;
        return ok ? std::string() : "must be a whole number in " + range + ", got '" + text + "'";
      },
      "INT in " + range);
}

const CLI::Validator kPlannerTimeLimit = number_in(0.0, true, amflat::kMaxPlannerTimeLimit, false, "s");
const CLI::Validator kSeed = whole_in(1, UINT_MAX);

void add_check_scene(CLI::App& app, amflat::cli::CheckSceneOptions& o) {
  auto* cmd = app.add_subcommand("check-scene", "Validate a scene file and print a summary of the robot and task");
  cmd->add_option("SCENE", o.scene_path, "Scene file (YAML)")->required();
}

void add_simulate(CLI::App& app, amflat::cli::SimulateOptions& o) {
  auto* cmd = app.add_subcommand(
      "simulate", "Integrate the dynamics from the task's start (hover) under open-loop inputs; write a trajectory file");
  cmd->add_option("SCENE", o.scene_path, "Scene file (YAML)")->required();
  cmd->add_option("--inputs", o.inputs_path,
                  "CSV with columns t, thrust, tau_x, tau_y, tau_z, tau1..tauk [, payload], held between rows "
                  "(default: the static hover inputs of the start)");
  cmd->add_option("--duration", o.duration, "Simulated time, s")->required();
  cmd->add_option("--out", o.out_path, "Trajectory file to write (CSV)")->required();
  cmd->add_option("--dt", o.dt, "Integration step, s (RK4)")->capture_default_str();
  cmd->add_option("--output-dt", o.output_dt, "Sample spacing of the output, s (multiple of --dt, <= " + amflat::max_sample_spacing_text() + ")")
      ->capture_default_str();
  cmd->add_option("--model", o.model, "Dynamics: rigid (floating-base rigid-body) or reduced (the paper's)")
      ->check(CLI::IsMember({"rigid", "reduced"}))
      ->capture_default_str();
}

void add_flatmap(CLI::App& app, amflat::cli::FlatmapOptions& o) {
  auto* cmd = app.add_subcommand(
      "flatmap", "Map flat-output samples (CoM, yaw, joint angles and derivatives) to states and inputs");
  cmd->add_option("SCENE", o.scene_path, "Scene file (YAML)")->required();
  cmd->add_option("FLAT", o.flat_path,
                  "CSV with t, cx..cz, dcx..dcz, d2cx..d2cz, d3cx..d3cz, d4cx..d4cz, yaw, dyaw, d2yaw, q1..qk, "
                  "dq1..dqk, d2q1..d2qk, payload; uniformly spaced by at most " + amflat::max_sample_spacing_text() + " s")
      ->required();
  cmd->add_option("--out", o.out_path, "Trajectory file to write (CSV), with extra columns thrust_dot, thrust_ddot")
      ->required();
}

// The tube a tracked run must settle within (track, and plan's tracking stage).
void add_tube_options(CLI::App* cmd, double& position, double& angle) {
  cmd->add_option("--tube-position", position, "The tube: CoM error per axis the run must settle within, m")
      ->check(number_in(0.0, true, 10.0, false, "m"))
      ->capture_default_str();
  cmd->add_option("--tube-angle", angle, "The tube: yaw and joint error the run must settle within, rad")
      ->check(number_in(0.0, true, M_PI, false, "rad"))
      ->capture_default_str();
}

// plan's robustness stage: what each trial draws from (README, "Robustness trials").
void add_robustness_options(CLI::App* cmd, amflat::RobustnessOptions& r, bool& no_control_delay) {
  const std::string group = "Robustness trials (after the tracking stage)";
  amflat::DisturbanceRanges& d = r.ranges;
  auto add = [&](const std::string& name, double& value, const std::string& help, double low, double high,
                 const char* unit) {
    cmd->add_option(name, value, help)->check(number_in(low, false, high, false, unit))->capture_default_str()->group(group);
  };
  cmd->add_option("--trials", r.trials, "Seeded closed-loop trials under drawn disturbances; 0: none")
      ->check(whole_in(0, amflat::kMaxTrials))
      ->capture_default_str()
      ->group(group);
  add("--mass-error", d.mass_error, "Each body's mass, its inertia and the payload: factors drawn uniformly in 1 +- this",
      0.0, 0.9, "");
  add("--com-offset", d.com_offset, "The base's CoM moved, each axis drawn uniformly in +- this, m", 0.0, 1.0, "m");
  add("--noise-position", d.noise.position, "Measurement noise std, m", 0.0, 10.0, "m");
  add("--noise-attitude", d.noise.attitude, "Measurement noise std, rad", 0.0, 10.0, "rad");
  add("--noise-velocity", d.noise.velocity, "Measurement noise std, m/s", 0.0, 10.0, "m/s");
  add("--noise-rate", d.noise.rate, "Measurement noise std, rad/s", 0.0, 10.0, "rad/s");
  add("--noise-joint", d.noise.joint, "Measurement noise std, rad", 0.0, 10.0, "rad");
  add("--noise-joint-rate", d.noise.joint_rate, "Measurement noise std, rad/s", 0.0, 10.0, "rad/s");
  add("--wind", d.wind, "Mean wind, m/s, horizontal, its direction drawn", 0.0, 50.0, "m/s");
  add("--turbulence", d.turbulence, "Gust std per axis over the mean wind", 0.0, 2.0, "");
  add("--gust-time", d.gust_time, "The gust's correlation time, s", 1e-3, 1e3, "s");
  cmd->add_option("--drag-area", d.drag_area, "C_d A of the base, m^2 (default: its collision shape's side area, C_d 1)")
      ->check(number_in(0.0, false, 100.0, false, "m^2"))
      ->group(group);
  add("--motor-lag", d.motor_lag, "First-order time constant of the rotors (thrust and base torques), s", 0.0, 1.0, "s");
  add("--joint-lag", d.joint_lag, "First-order time constant of the joint drives' torques, s", 0.0, 1.0, "s");
  cmd->add_flag("--no-control-delay", no_control_delay, "Apply each command at once (default: one control period late)")
      ->group(group);
  add("--min-success", r.min_success, "The plan is feasible only if at least this share of trials succeeds", 0.0, 1.0, "");
  add("--settle-time", r.settle_time, "s from the start after which a trial must keep the tube", 0.0, 1e4, "s");
  cmd->add_option("--jobs", r.jobs, "Threads: trials at a time, and plan's dense checks (default: the number of cores)")
      ->check(whole_in(1, 1024))
      ->group(group);
}

void add_track(CLI::App& app, amflat::cli::TrackOptions& o) {
  auto* cmd = app.add_subcommand(
      "track", "Fly a desired trajectory closed-loop: the CLF-QP tracker on the rigid-body plant; write DIR/tracking.*");
  cmd->add_option("SCENE", o.scene_path, "Scene file (YAML)")->required();
  auto* trajectory = cmd->add_option("--trajectory", o.trajectory_path,
                                     "Desired flat outputs (the flatmap CSV format); default: the scene's task as "
                                     "rest-to-rest moves, written to DIR/desired.csv");
  auto* plan = cmd->add_option("--plan", o.plan_dir,
                  "Fly the plan in PLAN_DIR (its polynomials.json, payload events included), as plan's own tracking "
                  "stage does, with any of the disturbances below")
      ->excludes(trajectory);
  cmd->add_option("--out", o.out_dir, "Output directory")->required();
  cmd->add_option("--initial-offset", o.initial_offset, "Start offset dx,dy,dz (m),dyaw (rad),dq1..dqk (rad)")
      ->delimiter(',');
  cmd->add_option("--rate", o.rate, "Controller rate, Hz")->capture_default_str();
  auto* paper = cmd->add_flag("--paper", o.paper,
                              "The paper's controller: momentum output, Q = I, eps = 1, min-norm v objective");
  cmd->add_option("--objective", o.objective,
                  "QP objective: paper (min ||v||), feedforward (min ||u - u_ff||), feedback (min ||u - u_fl||, "
                  "default)")
      ->check(CLI::IsMember({"paper", "feedforward", "feedback"}))
      ->excludes(paper);
  cmd->add_option("--output", o.output, "Tracked p-channel: position (m_t c, default) or momentum (p_e, the paper)")
      ->check(CLI::IsMember({"position", "momentum"}))
      ->excludes(paper);
  cmd->add_option("--epsilon", o.epsilon, "CLF bandwidth scaling eps (rate x 1/eps; default 0.1, the paper 1)")
      ->check(number_in(0.0, true, kInf, true))
      ->excludes(paper);
  cmd->add_option("--thrust-ddot-max", o.thrust_ddot_max, "Bound on |T_ddot|, N/s^2 (default: none)")
      ->check(number_in(0.0, true, kInf, true));
  cmd->add_option("--observer-bandwidth", o.observer_bandwidth,
                  "CoM acceleration-bias observer, rad/s (removes the offset of a mass error); 0: off. Default 20, "
                  "0 with --paper")
      ->check(number_in(0.0, false, kInf, true, "rad/s"));
  cmd->add_option("--disturbance-observer-bandwidth", o.disturbance_observer_bandwidth,
                  "Observer of the input channel's bias, rad/s (removes what a torque on the base, a link's or the "
                  "payload's mass error leave); 0: off. Default 60 (at most rate / 5), 0 with --paper")
      ->check(number_in(0.0, false, kInf, true, "rad/s"));
  cmd->add_option("--hold", o.hold, "Seconds of hover at the final point after the trajectory")->capture_default_str();
  add_tube_options(cmd, o.tube_position, o.tube_angle);
  cmd->add_option("--input-hold", o.input_hold,
                  "Between updates: foh (feedforward ramped, default) or zoh (all inputs held, as the paper)")
      ->check(CLI::IsMember({"zoh", "foh"}))
      ->capture_default_str();
  cmd->add_option("--substeps", o.substeps, "Plant RK4 steps per control period")->capture_default_str();
  cmd->add_option("--output-dt", o.output_dt, "Spacing of tracking.csv rows, s (<= " + amflat::max_sample_spacing_text() + ")")->capture_default_str();
  cmd->add_option("--mass-error", o.mass_error, "Plant masses and inertias scaled by 1 + this (e.g. 0.1)");
  cmd->add_flag("--unknown-payload", o.unknown_payload, "The controller is not told of payload changes");
  cmd->add_option("--noise-position", o.noise_position, "Measurement noise std, m");
  cmd->add_option("--noise-attitude", o.noise_attitude, "Measurement noise std, rad");
  cmd->add_option("--noise-velocity", o.noise_velocity, "Measurement noise std, m/s");
  cmd->add_option("--noise-rate", o.noise_rate, "Measurement noise std, rad/s");
  cmd->add_option("--noise-joint", o.noise_joint, "Measurement noise std, rad");
  cmd->add_option("--noise-joint-rate", o.noise_joint_rate, "Measurement noise std, rad/s");
  auto* seed = cmd->add_option("--seed", o.seed, "Noise seed")->capture_default_str();
  auto* trial = cmd->add_option("--trial", o.trial,
                                "With --plan: fly robustness trial SEED of that plan exactly as plan did (the "
                                "disturbances drawn from the ranges in its report.json)")
                    ->check(whole_in(1, amflat::kMaxTrials));
  trial->needs(plan)->excludes(seed);
  // A trial flies as the plan flew it: its controller, loop and tube are the plan's.
  for (const char* name : {"--mass-error", "--unknown-payload", "--initial-offset", "--noise-position", "--noise-attitude",
                           "--noise-velocity", "--noise-rate", "--noise-joint", "--noise-joint-rate", "--tube-position",
                           "--tube-angle", "--rate", "--substeps", "--epsilon", "--objective", "--output",
                           "--observer-bandwidth", "--disturbance-observer-bandwidth", "--input-hold", "--hold",
                           "--thrust-ddot-max", "--output-dt"})
    trial->excludes(cmd->get_option(name));
  trial->excludes(paper);
}

void add_waypoints(CLI::App& app, amflat::cli::WaypointsOptions& o) {
  auto* cmd = app.add_subcommand(
      "waypoints", "Plan collision-free hover waypoints (OMPL, whole-body FCL checks) through the task's points");
  cmd->add_option("SCENE", o.scene_path, "Scene file (YAML)")->required();
  cmd->add_option("--out", o.out_path, "Waypoint file to write (CSV: leg, x, y, z, yaw, q1..qk)")->required();
  cmd->add_option("--planner", o.planner, "OMPL planner")
      ->check(CLI::IsMember({"rrtconnect", "rrtstar", "informedrrtstar", "bitstar", "prmstar", "lbkpiece"}))
      ->capture_default_str();
  // plan's names; --iterations and --time-limit are the older spellings.
  cmd->add_option("--planner-iterations,--iterations", o.iterations, "Planner iterations per leg: the budget (deterministic)")
      ->check(whole_in(1, amflat::kMaxPlannerIterations))
      ->capture_default_str();
  cmd->add_option("--planner-time-limit,--time-limit", o.time_limit,
                  "Safety cap, seconds per leg (reported when it stops a leg first)")
      ->check(kPlannerTimeLimit)
      ->capture_default_str();
  cmd->add_flag("--tilt-allowance", o.tilt_allowance,
                "Inflate every obstacle by r_base sin(tilt_max), as plan --tilt-allowance does (default: world.clearance "
                "alone, as plan by default)");
  cmd->add_option("--seed", o.seed, "Random seed (> 0): same seed, same plan")->check(kSeed)->capture_default_str();
  cmd->add_option("--objective", o.objective, "Optimizing planners: length (weighted) or clearance")
      ->check(CLI::IsMember({"length", "clearance"}))
      ->capture_default_str();
}

void add_plan(CLI::App& app, amflat::cli::PlanCommandOptions& o) {
  auto* cmd = app.add_subcommand(
      "plan", "Plan, optimize and verify a trajectory: OMPL waypoints, Ipopt flat outputs, collision refinement, CLF-QP tracking");
  cmd->add_option("SCENE", o.scene_path, "Scene file (YAML)")->required();
  cmd->add_option("--out", o.out_dir, "Directory for waypoints.csv, trajectory.csv, polynomials.json, tracking.csv, report.json")
      ->required();
  cmd->add_option("--planner", o.planner, "OMPL planner")
      ->check(CLI::IsMember({"rrtconnect", "rrtstar", "informedrrtstar", "bitstar", "prmstar", "lbkpiece"}))
      ->capture_default_str();
  cmd->add_option("--planner-iterations", o.planner_iterations, "Planner iterations per leg: the budget (deterministic)")
      ->check(whole_in(1, amflat::kMaxPlannerIterations))
      ->capture_default_str();
  cmd->add_option("--planner-time-limit", o.planner_time_limit,
                  "Safety cap, seconds per leg (reported when it stops a leg first)")
      ->check(kPlannerTimeLimit)
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "Planner seed (> 0)")->check(kSeed)->capture_default_str();
  cmd->add_option("--objective", o.objective, "smooth (snap + time weight x duration) or time (minimum time)")
      ->check(CLI::IsMember({"smooth", "time"}))
      ->capture_default_str();
  cmd->add_option("--solver", o.solver,
                  "The trajectory optimizer's solver: sqp (dense SQP), ipopt, or auto (the SQP, and Ipopt where it "
                  "does not solve)")
      ->check(CLI::IsMember({"auto", "sqp", "ipopt"}))
      ->capture_default_str();
  cmd->add_option("--time-weight", o.time_weight, "Cost per second of duration (objective smooth); default 2000")
      ->check(number_in(0.0, false, amflat::kMaxTimeWeight, false));
  cmd->add_option("--actuator-reserve", o.actuator_reserve,
                  "Fraction of the thrust range and torque limits kept for feedback, in [0, 0.5); default 0.1")
      ->check(number_in(0.0, false, amflat::kMaxReserve, true));
  cmd->add_option("--tilt-reserve", o.tilt_reserve,
                  "Fraction of tilt_max kept for feedback, in [0, 0.5); default 0.05")
      ->check(number_in(0.0, false, amflat::kMaxReserve, true));
  cmd->add_option("--joint-rate-reserve", o.joint_rate_reserve,
                  "Fraction of each joint's rate limit kept for feedback, in [0, 0.5); default 0.1")
      ->check(number_in(0.0, false, amflat::kMaxReserve, true));
  cmd->add_option("--dt", o.trajectory_dt, "Seconds between rows of trajectory.csv, in [0.0001, 0.005]")
      ->check(number_in(1e-4, false, 0.005, false, "s"))
      ->capture_default_str();
  cmd->add_flag("--no-track", o.no_track, "Skip the closed-loop tracking verification");
  add_tube_options(cmd, o.tube_position, o.tube_angle);
  cmd->add_flag("--motion-clearance,!--tilt-allowance", o.motion_clearance,
                "--motion-clearance (default): keep the real (tilted, moving) motion clear in the optimizer, which "
                "moves the planner's waypoints; --tilt-allowance: inflate every obstacle by r_base sin(tilt_max) at "
                "planning and keep the planner's waypoints (faster, more conservative)");
  cmd->add_option("--travel-weight", o.travel_weight,
                  "With motion clearance: cost per rad^2 of each yaw and joint step between knots; default 10")
      ->check(number_in(0.0, false, 1e6, false));
  cmd->add_option("--ipopt-print-level", o.ipopt_print_level, "Ipopt's console output (0 none .. 12)")
      ->check(CLI::Range(0, 12));
  add_robustness_options(cmd, o.robustness, o.no_control_delay);
}

void add_verify(CLI::App& app, amflat::cli::VerifyOptions& o) {
  auto* cmd = app.add_subcommand(
      "verify", "Audit a trajectory file against a scene: limits, clearance, and dynamic consistency");
  cmd->add_option("SCENE", o.scene_path, "Scene file (YAML)")->required();
  cmd->add_option("TRAJECTORY", o.trajectory_path, "Trajectory file (CSV, the trajectory-file columns)")->required();
  cmd->add_option("--out", o.out_path, "report.json to write");
  cmd->add_option("--clearance", o.clearance, "Required clearance (m); default the scene's world.clearance")
      ->check(number_in(0.0, false, kInf, true, "m"));
}

void add_report(CLI::App& app, amflat::cli::ReportOptions& o) {
  auto* cmd = app.add_subcommand("report", "Regenerate DIR/report.html from a plan's files (report.json, trajectory.csv, tracking.csv)");
  cmd->add_option("DIR", o.dir, "The folder `amflat plan --out` wrote")->required();
}

void add_batch(CLI::App& app, amflat::cli::BatchOptions& o) {
  auto* cmd = app.add_subcommand(
      "batch", "Run `amflat plan` on every scene (files, or folders of *.yaml), in parallel; write DIR/summary.csv and .md");
  cmd->add_option("SCENES", o.scenes, "Scene files and folders (their *.yaml files, not recursive)")->required();
  cmd->add_option("--out", o.out_dir, "Output directory: one sub-folder per scene (the file's stem), summary.csv, summary.md")
      ->required();
  cmd->add_option("--jobs,-j", o.jobs, "Plans at a time (default: the number of cores)")->check(whole_in(1, 1024));
  cmd->add_option("--shard", o.shard, "I/N: only every N-th scene of the sorted set, from the I-th (1-based)");
  cmd->add_option("--timeout", o.timeout, "Seconds per scene; a plan still running then is killed (verdict timeout)")
      ->check(number_in(0.0, true, kInf, true, "s"));
  cmd->add_flag("--check-expect", o.check_expect,
                "Exit 0 exactly when every scene that declares `expect` meets it (default: when all are feasible)");
  cmd->add_option("--planner-time-limit", o.planner_time_limit, "Forwarded to amflat plan: seconds per leg")
      ->check(kPlannerTimeLimit);
  cmd->add_option("--seed", o.seed, "Forwarded to amflat plan: planner seed (> 0)")->check(kSeed);
  cmd->add_flag("--no-track", o.no_track, "Forwarded to amflat plan: skip the closed-loop tracking");
  cmd->add_option("--trials", o.trials, "Forwarded to amflat plan: robustness trials per scene (each plan runs them on one thread)")
      ->check(whole_in(0, amflat::kMaxTrials));
  cmd->add_option("--ompl-log", o.ompl_log,
                  "Also write the runs as an OMPL benchmark log (for ompl_benchmark_statistics and Planner Arena)");
}

void add_batch_merge(CLI::App& app, amflat::cli::BatchMergeOptions& o) {
  auto* cmd = app.add_subcommand(
      "batch-merge", "Combine the shards of one batch (each batch --shard I/N --out DIR_I) into one summary and OMPL log");
  cmd->add_option("DIRS", o.dirs, "The shards' --out folders (their summary.csv and batch.json)")->required();
  cmd->add_option("--out", o.out_dir, "Output directory: summary.csv, summary.md and batch.json of the whole set")
      ->required();
  cmd->add_option("--ompl-log", o.ompl_log, "Also merge the shards' OMPL benchmark logs (each batch ran with --ompl-log) into this one");
}

void add_export(CLI::App& app, amflat::cli::ExportOptions& o) {
  auto* cmd = app.add_subcommand(
      "export", "Write a plan's trajectory as PX4 TrajectorySetpoint rows (NED) or ROS 2 trajectory messages (YAML)");
  cmd->add_option("DIR", o.dir, "The folder `amflat plan --out` wrote (trajectory.csv, polynomials.json, report.json)")
      ->required();
  cmd->add_option("--format", o.format, "px4 (CSV, NED) or ros (YAML, ENU)")
      ->check(CLI::IsMember({"px4", "ros"}))
      ->required();
  cmd->add_option("--out", o.out_path, "The base's file (setpoints, or the MultiDOFJointTrajectory)")->required();
  cmd->add_option("--joints-out", o.joints_out,
                  "The arm's file (joint trajectory); default: --out with _joints before its extension");
  cmd->add_option("--rate", o.rate, "Resample the exact trajectory at this rate, Hz (default: trajectory.csv's rows)")
      ->check(number_in(0.0, true, amflat::exports::kMaxExportRate, false, "Hz"));
  cmd->add_option("--scene", o.scene_path, "The plan's scene file (default: the one report.json names)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"amflat: trajectories for aerial manipulators, planned through differential flatness"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("amflat ") + AMFLAT_VERSION, "Print the version and exit");
  amflat::cli::CheckSceneOptions check_scene;
  amflat::cli::SimulateOptions simulate;
  amflat::cli::FlatmapOptions flatmap;
  amflat::cli::TrackOptions track;
  amflat::cli::WaypointsOptions waypoints;
  amflat::cli::PlanCommandOptions plan;
  amflat::cli::VerifyOptions verify;
  amflat::cli::ReportOptions report;
  amflat::cli::BatchOptions batch;
  add_check_scene(app, check_scene);
  add_simulate(app, simulate);
  add_flatmap(app, flatmap);
  add_track(app, track);
  add_waypoints(app, waypoints);
  add_plan(app, plan);
  add_verify(app, verify);
  add_report(app, report);
  add_batch(app, batch);
  amflat::cli::BatchMergeOptions batch_merge;
  add_batch_merge(app, batch_merge);
  amflat::cli::ExportOptions export_options;
  add_export(app, export_options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? amflat::cli::kExitOk : amflat::cli::kExitBadInput;
  }
  try {
    if (app.got_subcommand("check-scene")) return amflat::cli::run_check_scene(check_scene);
    if (app.got_subcommand("simulate")) return amflat::cli::run_simulate(simulate);
    if (app.got_subcommand("flatmap")) return amflat::cli::run_flatmap(flatmap);
    if (app.got_subcommand("track")) return amflat::cli::run_track(track);
    if (app.got_subcommand("waypoints")) return amflat::cli::run_waypoints(waypoints);
    if (app.got_subcommand("plan")) return amflat::cli::run_plan(plan);
    if (app.got_subcommand("verify")) return amflat::cli::run_verify(verify);
    if (app.got_subcommand("report")) return amflat::cli::run_report(report);
    if (app.got_subcommand("batch")) return amflat::cli::run_batch(batch);
    if (app.got_subcommand("batch-merge")) return amflat::cli::run_batch_merge(batch_merge);
    if (app.got_subcommand("export")) return amflat::cli::run_export(export_options);
  } catch (const std::exception& e) {
    // Every expected failure is reported by the subcommand itself; this is the last guard
    // (e.g. running out of memory), so the tool never aborts.
    std::cerr << "error: " << e.what() << "\n";
  }
  return amflat::cli::kExitBadInput;
}
