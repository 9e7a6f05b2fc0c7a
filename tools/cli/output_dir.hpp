// The --out folder of the subcommands that write several files (plan, track, batch).
#pragma once

#include <string>

namespace amflat::cli {

// Creates DIR and its parents before the work starts, so that an unusable --out (a file, a
// folder under a file, no permission) fails at once rather than after minutes of planning.
// Returns "" when DIR is a folder, else the message ("DIR: ...").
std::string prepare_output_dir(const std::string& dir);

}  // namespace amflat::cli
