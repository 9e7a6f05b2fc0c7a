// The subcommands of `amflat`, kept free of CLI11 (which is slow to compile) so that each
// lives in its own file and main.cpp only maps options onto these structs.
#pragma once

#include <string>

namespace amflat::cli {

// Exit codes shared by every subcommand.
constexpr int kExitOk = 0;
constexpr int kExitInfeasible = 1;  // valid input, but the result is infeasible or diverged
constexpr int kExitBadInput = 2;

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
  double output_dt = 0.01;
  std::string model = "rigid";  // rigid | reduced
};
int run_simulate(const SimulateOptions& options);

struct FlatmapOptions {
  std::string scene_path;
  std::string flat_path;
  std::string out_path;
};
int run_flatmap(const FlatmapOptions& options);

}  // namespace amflat::cli
