// report.html: one self-contained page (nothing fetched: no network, no other file) for a
// person reading a plan: the verdict and findings, the constraint margins, and plots drawn by
// the project (thrust, torques, body and joint rates against their limits, tilt against
// tilt_max, joint angles, clearance over time against the clearance the plan was held to,
// tracking errors; every time plot marks the grasps and releases) with top and side views of
// the scene, the base and tool paths and the robot at 9 labelled instants, and a 3-D view that
// the reader rotates, with the robot animated along the trajectory (scene_3d.hpp: the one
// script of the page). Written as polyglot XHTML, so XML parsers read it too.
#pragma once

#include <string>

namespace amflat {

// The page for the plan in `dir`, from its files: report.json (schema amflat.plan, version 1;
// it names the scene file), trajectory.csv when report.json has a trajectory (duration_s; a
// verify report's trajectory_file) and tracking.csv when it has stages.tracking. Throws
// std::runtime_error naming the file (and the field, line or column) that is missing,
// unreadable, of another schema or version, or malformed.
std::string plan_report_html(const std::string& dir);

}  // namespace amflat
