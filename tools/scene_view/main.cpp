// amflat-scene-view SCENE.yaml OUT.svg [WAYPOINTS.csv]
//
// Draws a scene (top and side views, task points labelled) as a standalone SVG; with a waypoint
// file as written by `amflat waypoints` (columns leg, x, y, z, yaw, q1..qk), also the base path
// through the waypoints and the robot at each waypoint, lighter. Used by tools/scene-pictures.
#include "amflat/collision/collision_checker.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/report/scene_view.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <exception>
#include <algorithm>
#include <iostream>
#include <string>

namespace {

constexpr int kExitOk = 0, kExitUsage = 2, kExitBadInput = 3;

void add_waypoints(const std::string& path, const amflat::Scene& scene, amflat::SceneViewOptions& options) {
  const amflat::CsvTable table = amflat::read_csv(path);
  const int k = scene.robot.dof();
  const int x = table.column("x"), y = table.column("y"), z = table.column("z"), yaw = table.column("yaw");
  table.column("leg");  // present in every waypoint file: a check that this is one
  std::vector<int> q_columns;
  for (int j = 1; j <= k; ++j) q_columns.push_back(table.column("q" + std::to_string(j)));
  if (table.find_column("q" + std::to_string(k + 1)) >= 0)
    throw amflat::CsvError(path + ": has a column q" + std::to_string(k + 1) + ", but the scene's arm has " +
                           std::to_string(k) + " joints");
  // The path through every waypoint; the robot at about a dozen of them, so that the
  // picture stays readable (smoothed legs have dozens of waypoints).
  const std::size_t n = table.rows.size(), every = std::max<std::size_t>(1, (n + 11) / 12);
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<double>& row = table.rows[i];
    const Eigen::Vector3d p(row[x], row[y], row[z]);
    options.base_path.push_back(p);
    if (i % every != 0 && i + 1 != n) continue;
    Eigen::VectorXd q(k);
    for (int j = 0; j < k; ++j) q[j] = row[q_columns[j]];
    options.robots.push_back(amflat::hover_configuration(p, row[yaw], q));
    options.robot_colors.push_back("#0072B2");
  }
  options.robot_opacity = 0.3;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::cerr << "usage: amflat-scene-view SCENE.yaml OUT.svg [WAYPOINTS.csv]\n";
    return kExitUsage;
  }
  const std::string scene_path = argv[1], out_path = argv[2];
  try {
    const amflat::Scene scene = amflat::load_scene_file(scene_path);
    amflat::SceneViewOptions options;
    if (argc == 4) add_waypoints(argv[3], scene, options);
    amflat::write_scene_svg(out_path, scene, options);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::cout << "wrote " << out_path << "\n";
  return kExitOk;
}
