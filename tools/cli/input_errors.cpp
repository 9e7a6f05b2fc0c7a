#include "input_errors.hpp"

#include "commands.hpp"

#include "amflat/planning/waypoint_planner.hpp"

#include <iostream>

namespace amflat::cli {

int report_planning_input_error(const std::string& scene_path, const std::exception& error) {
  std::cerr << "error: ";
  if (dynamic_cast<const TaskPointError*>(&error)) std::cerr << scene_path << ": ";
  std::cerr << error.what() << "\n";
  return kExitBadInput;
}

}  // namespace amflat::cli
