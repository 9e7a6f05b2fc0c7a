// Bad input met by the planning stages, reported the same way by every subcommand that plans.
#pragma once

#include <exception>
#include <string>

namespace amflat::cli {

// Prints "error: ..." (an invalid task point prefixed with the scene file, as its message
// names the task field) and returns kExitBadInput. For what plan_waypoints and
// plan_trajectory throw: TaskPointError, std::invalid_argument for bad options, and
// std::runtime_error for a mesh file that does not read (its message names the field).
int report_planning_input_error(const std::string& scene_path, const std::exception& error);

}  // namespace amflat::cli
