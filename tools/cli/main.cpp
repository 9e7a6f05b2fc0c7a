// amflat: trajectory planning and verification for aerial manipulators.
#include "commands.hpp"

#include <CLI/CLI.hpp>

#include <iostream>

namespace {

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
  cmd->add_option("--output-dt", o.output_dt, "Sample spacing of the output, s (multiple of --dt, <= 0.01)")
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
                  "dq1..dqk, d2q1..d2qk, payload; uniformly spaced by at most 0.01 s")
      ->required();
  cmd->add_option("--out", o.out_path, "Trajectory file to write (CSV), with extra columns thrust_dot, thrust_ddot")
      ->required();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"amflat: trajectories for aerial manipulators, planned through differential flatness"};
  app.require_subcommand(1);
  amflat::cli::CheckSceneOptions check_scene;
  amflat::cli::SimulateOptions simulate;
  amflat::cli::FlatmapOptions flatmap;
  add_check_scene(app, check_scene);
  add_simulate(app, simulate);
  add_flatmap(app, flatmap);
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
  } catch (const std::exception& e) {
    // Every expected failure is reported by the subcommand itself; this is the last guard
    // (e.g. running out of memory), so the tool never aborts.
    std::cerr << "error: " << e.what() << "\n";
  }
  return amflat::cli::kExitBadInput;
}
