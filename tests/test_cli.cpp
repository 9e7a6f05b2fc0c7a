// The `amflat` binary end to end: exit codes, messages and the files it writes.
#include "amflat/io/trajectory_file.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/sim/plant.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "cli_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cstdio>
#include <functional>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace {

using namespace amflat::testing;

// Largest relative gap, over the rows of a trajectory file, between the rows' inputs and what
// rigid-body inverse dynamics needs for the rows' states and accelerations.
double worst_dynamics_residual(amflat::Model model, const std::vector<amflat::TrajectorySample>& samples) {
  double worst = 0.0;
  for (const auto& s : samples) {
    amflat::set_payload_mass(model, s.payload);
    const Eigen::VectorXd needed = amflat::rigid_body_inverse_dynamics(model, amflat::rigid_body_state(s),
                                                                       amflat::rigid_body_acceleration(s));
    const Eigen::VectorXd given = amflat::generalized_force({s.thrust, s.tau_B, s.tau_joints});
    worst = std::max(worst, (needed - given).norm() / given.norm());
  }
  return worst;
}

// A flat-output file for the default scene: a 2 s polynomial move from the start, the payload
// picked up at t = 1 s; `row_edit` may change a row's text.
std::string write_flat_file(const std::string& name, int rows,
                            const std::function<void(int, std::vector<double>&)>& row_edit = nullptr) {
  std::string text = "t,cx,cy,cz,dcx,dcy,dcz,d2cx,d2cy,d2cz,d3cx,d3cy,d3cz,d4cx,d4cy,d4cz,yaw,dyaw,d2yaw,"
                     "q1,q2,dq1,dq2,d2q1,d2q2,payload\n";
  for (int i = 0; i < rows; ++i) {
    const double t = 0.01 * i;
    // x(t) = 0.2 t^3 - 0.05 t^4 (and derivatives), yaw(t) = 0.1 t^2, q1(t) = -1.2 + 0.1 t^2.
    std::vector<double> v = {t, 0.2 * t * t * t - 0.05 * t * t * t * t, 0.0, 1.0,
                             0.6 * t * t - 0.2 * t * t * t, 0.0, 0.0,
                             1.2 * t - 0.6 * t * t, 0.0, 0.0,
                             1.2 - 1.2 * t, 0.0, 0.0,
                             -1.2, 0.0, 0.0,
                             0.1 * t * t, 0.2 * t, 0.2,
                             -1.2 + 0.1 * t * t, 0.6, 0.2 * t, 0.0, 0.2, 0.0,
                             t >= 1.0 ? 0.5 : 0.0};
    if (row_edit) row_edit(i, v);
    for (std::size_t c = 0; c < v.size(); ++c) text += (c ? "," : "") + std::to_string(v[c]);
    text += "\n";
  }
  const std::string path = temp(name);
  write_text(path, text);
  return path;
}

TEST(Cli, FlatmapWritesATrajectoryThatSatisfiesTheEquationsOfMotion) {
  const std::string out = temp("flatmap.csv");
  const CommandResult r = run_amflat("flatmap " + scene("paper_delivery.yaml") + " " + write_flat_file("flat.csv", 201) +
                                     " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("mapped 201 samples"), std::string::npos) << r.output;
  const auto samples = amflat::read_trajectory_csv(out, 2);
  ASSERT_EQ(samples.size(), 201u);
  const amflat::Model model = amflat::make_model(amflat::load_scene_file(scene("paper_delivery.yaml")));
  EXPECT_LT(worst_dynamics_residual(model, samples), 1e-9);
  // At rest at t = 0 with the arm at q = (-1.2, 0.6): hover thrust, joint rates as given.
  EXPECT_NEAR(samples[0].thrust, 3.2 * 9.81, 1e-9);
  EXPECT_NEAR(samples[100].payload, 0.5, 0.0);
  EXPECT_NEAR(samples[150].dq[0], 0.3, 1e-12);
  EXPECT_NE(read_text(out).find(",thrust_dot,thrust_ddot\n"), std::string::npos);
}

TEST(Cli, FlatmapReportsASingularSampleWithItsTime) {
  const std::string out = temp("flatmap_singular.csv");
  std::remove(out.c_str());
  const std::string flat = write_flat_file("flat_singular.csv", 11, [](int i, std::vector<double>& v) {
    if (i == 5) v[7] = v[8] = 0.0, v[9] = -9.81;  // c_ddot = -g e3: free fall
  });
  const CommandResult r = run_amflat("flatmap " + scene("paper_delivery.yaml") + " " + flat + " --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("t = 0.050000000000000003 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("free fall"), std::string::npos) << r.output;
  EXPECT_FALSE(exists(out));
}

TEST(Cli, FlatmapReportsATiltSingularity) {
  const std::string out = temp("flatmap_tilt.csv");
  std::remove(out.c_str());
  const std::string flat = write_flat_file("flat_tilt.csv", 11, [](int i, std::vector<double>& v) {
    if (i == 3) v[7] = 5.0, v[8] = 0.0, v[9] = -9.81;  // thrust horizontal: pitch = pi/2
  });
  const CommandResult r = run_amflat("flatmap " + scene("paper_delivery.yaml") + " " + flat + " --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("t = 0.029999999999999999 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("|roll| or |pitch| at pi/2"), std::string::npos) << r.output;
  EXPECT_FALSE(exists(out));
}

TEST(Cli, FlatmapRejectsBadSampleFiles) {
  const std::string out = temp("flatmap_bad.csv");
  const std::string uneven = write_flat_file("flat_uneven.csv", 11, [](int i, std::vector<double>& v) {
    if (i == 7) v[0] -= 0.002;
  });
  CommandResult r = run_amflat("flatmap " + scene("paper_delivery.yaml") + " " + uneven + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("uniformly spaced"), std::string::npos) << r.output;
  // More joints in the file than in the scene.
  std::string text = read_text(write_flat_file("flat_k3.csv", 3));
  std::string widened;
  std::stringstream lines(text);
  for (std::string line; std::getline(lines, line);) widened += line + (line[0] == 't' ? ",q3,dq3,d2q3\n" : ",0,0,0\n");
  const std::string k3 = temp("flat_k3.csv");
  write_text(k3, widened);
  r = run_amflat("flatmap " + scene("paper_delivery.yaml") + " " + k3 + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("more joints than the scene's arm (k = 2)"), std::string::npos) << r.output;
  const std::string missing = temp("flat_missing.csv");
  write_text(missing, "t,cx,cy\n0,0,0\n");
  r = run_amflat("flatmap " + scene("paper_delivery.yaml") + " " + missing + " --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing column 'cz'"), std::string::npos) << r.output;
  EXPECT_FALSE(exists(out));
}

TEST(Cli, HelpAndUsage) {
  EXPECT_EQ(run_amflat("--help").exit_code, 0);
  EXPECT_EQ(run_amflat("simulate --help").exit_code, 0);
  EXPECT_EQ(run_amflat("check-scene --help").exit_code, 0);
  EXPECT_EQ(run_amflat("").exit_code, 2);
  EXPECT_EQ(run_amflat("no-such-command").exit_code, 2);
  EXPECT_EQ(run_amflat("simulate " + scene("paper_delivery.yaml")).exit_code, 2);  // --duration, --out missing
}

// The version of the build (the project's CMake version), exit 0, with no subcommand needed.
TEST(Cli, VersionPrintsTheProjectVersion) {
  const CommandResult r = run_amflat("--version");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, std::string("amflat ") + AMFLAT_TEST_VERSION + "\n");
}

TEST(Cli, CheckSceneSummarizesTheDefaultScene) {
  const CommandResult r = run_amflat("check-scene " + scene("paper_delivery.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("k = 2 joints"), std::string::npos) << r.output;
  // 2.7 kg base + 2 x 0.25 kg links: hover 3.2 * 9.81 = 31.392 N, thrust-to-weight 80 / 31.392.
  EXPECT_NE(r.output.find("mass          3.2000 kg"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("hover at start 31.392 N; thrust-to-weight 2.548"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("feasible at start, via points and goal"), std::string::npos) << r.output;
}

TEST(Cli, CheckSceneRejectsAnInvalidSceneNamingFileLineAndField) {
  const std::string path = variant("negative_mass.yaml", "mass: 2.7", "mass: -2.7");
  const CommandResult r = run_amflat("check-scene " + path);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(path + ":"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("robot.base.mass"), std::string::npos) << r.output;
  EXPECT_EQ(run_amflat("check-scene " + temp("no_such_scene.yaml")).exit_code, 2);
}

TEST(Cli, CheckSceneReportsAHoverBeyondTheThrustLimit) {
  // With the 0.5 kg payload the robot weighs 3.7 kg: 36.297 N of hover thrust.
  const std::string path = variant("weak.yaml", "thrust: [2.0, 80.0]", "thrust: [2.0, 34.0]");
  const CommandResult r = run_amflat("check-scene " + path);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("infeasible    thrust_max: hovering at task.via[0] (payload 0.5 kg) needs 36.3 N, above 34 N"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("hovering at task.start"), std::string::npos) << r.output;
}

// The line of the scene file that holds `text` (1-based).
int line_of(const std::string& path, const std::string& text) {
  const std::string file = read_text(path);
  const std::size_t at = file.find(text);
  EXPECT_NE(at, std::string::npos) << text;
  return 1 + static_cast<int>(std::count(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

TEST(Cli, CheckSceneRefusesATaskPointInAnObstacleNamingItsLine) {
  // paper_delivery's goal base is at (3, 3, 1.2); a box around it, and one 0.04 m from the
  // start's base rim (cylinder radius 0.3 at the origin): within world.clearance (0.05 m).
  const std::string boxes = "obstacles:\n    - {type: box, size: [0.4, 0.4, 0.4], xyz: [3.0, 3.0, 1.2]}\n"
                            "    - {type: box, size: [0.2, 0.2, 4.0], xyz: [0.0, -0.44, 1.0]}\n";
  std::string text = read_text(scene("paper_delivery.yaml"));
  const std::size_t at = text.find("obstacles:");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, text.find('\n', at) - at + 1, boxes);
  const std::string path = temp("task_point_in_box.yaml");
  write_text(path, text);
  const CommandResult r = run_amflat("check-scene " + path);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const std::string goal_line = path + ":" + std::to_string(line_of(path, "xyz: [3.0, 3.0, 1.2]"));
  const std::string start_line = path + ":" + std::to_string(line_of(path, "xyz: [0.0, -0.44, 1.0]"));
  EXPECT_NE(r.output.find("infeasible    task.goal: base and obstacle 0 (box at (3, 3, 1.2)) are in collision"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("(obstacle 0 is at " + goal_line + ")"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("infeasible    task.start: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("are 0.04 m apart; the plan needs 0.05 m (world.clearance) (obstacle 1 is at " + start_line + ")"),
            std::string::npos)
      << r.output;
}

TEST(Cli, CheckScenePrintsEachTaskPointsEndEffectorAndWarnsOfLikelyUnitMistakes) {
  // One link of 0.45 m along the mount's x (the mount turned about x only): at q = 0 the tip
  // is 0.45 m ahead of the mount, 0.1 m below the base origin.
  const std::string path = temp("units.yaml");
  write_text(path, R"(name: units
robot:
  base: {mass: 1600, inertia: [0.03, 0.03, 0.05], collision: {type: box, size: [0.4, 0.4, 0.1]}}
  limits: {thrust: [2, 40], tilt_max: 0.5, base_torque: [2, 2, 1]}
  arm:
    mount: {xyz: [0, 0, -0.1], rpy: [1.5707963267948966, 0, 0]}
    links:
      - {dh: {a: 0.45, alpha: 90}, mass: 0.2, com: [-0.2, 0, 0], inertia: [1e-4, 1e-3, 1e-3], radius: 0.02,
         limits: {q: [-180, 180], dq: 2, tau: 2}}
world:
  bounds: {min: [-5, -5, 0], max: [5, 5, 5]}
  obstacles:
    - {type: box, size: [2000, 2000, 500], xyz: [0, 0, -300]}
task:
  start: {xyz: [0, 0, 1], q: [0]}
  goal: {xyz: [2, 0, 1], yaw: 1.5707963267948966, q: [0]}
)");
  const CommandResult r = run_amflat("check-scene " + path);
  EXPECT_EQ(r.exit_code, 1) << r.output;  // 1600 kg: no hover
  EXPECT_NE(r.output.find("task.start    base at [0.0000, 0.0000, 1.0000] m, yaw 0.0000 rad, end effector at [0.4500, 0.0000, 0.9000] m"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("task.goal     base at [2.0000, 0.0000, 1.0000] m, yaw 1.5708 rad, end effector at [2.0000, 0.4500, 0.9000] m"),
            std::string::npos)
      << r.output;
  for (const char* warning : {"warning       robot.arm.links[0].limits.q: [-180, 180] goes beyond 2 pi",
                              "warning       robot.arm.links[0].dh.alpha: 90 rad is beyond 2 pi",
                              "warning       world.obstacles[0] (line 13): even its smallest extent, 500 m, is larger than the world (10 m)",
                              "warning       the robot weighs 15698 N, over 100 times the thrust limit of 40 N"})
    EXPECT_NE(r.output.find(warning), std::string::npos) << warning << "\n" << r.output;
  // The shipped scene has none of them.
  EXPECT_EQ(run_amflat("check-scene " + scene("paper_delivery.yaml")).output.find("warning"), std::string::npos);
}

TEST(Cli, CheckSceneSaysWhatThePlansReserveLeaves) {
  // 36.297 N of hover is within 38 N but not within the 34.4 N a plan allows (10 % reserve).
  const std::string path = variant("reserve.yaml", "thrust: [2.0, 80.0]", "thrust: [2.0, 38.0]");
  const CommandResult r = run_amflat("check-scene " + path);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("hover         feasible at start, via points and goal"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("plan          infeasible with the default actuator reserve of 10 %: thrust_max: hovering at "
                          "task.via[0] (payload 0.5 kg) needs 36.3 N, above 34.4 N"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(run_amflat("check-scene " + scene("paper_delivery.yaml")).output.find("plan          "), std::string::npos);
}

TEST(Cli, SimulateHoverStaysAtTheStartForBothModels) {
  for (const std::string model : {"rigid", "reduced"}) {
    const std::string out = temp("hover_" + model + ".csv");
    std::remove(out.c_str());
    const CommandResult r = run_amflat("simulate " + scene("paper_delivery.yaml") + " --duration 1 --out " + out + " --model " + model);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto samples = amflat::read_trajectory_csv(out, 2);
    ASSERT_EQ(samples.size(), 101u);
    EXPECT_DOUBLE_EQ(samples.back().t, 1.0);
    for (const auto& s : samples) {
      EXPECT_LT((s.p_WB - Eigen::Vector3d(0, 0, 1)).norm(), 1e-9);
      EXPECT_LT((s.q - Eigen::Vector2d(-1.2, 0.6)).norm(), 1e-9);
      EXPECT_NEAR(s.thrust, 3.2 * 9.81, 1e-12);
      EXPECT_LT(s.a_W.norm() + s.ddq.norm(), 1e-9);
    }
  }
}

TEST(Cli, EveryRowOfASimulatedFileSatisfiesTheEquationsOfMotion) {
  // The demo's arm swing plus a grasp mid-motion: rigid-body inverse dynamics of each row's
  // state and accelerations must give back that row's inputs.
  const std::string inputs = temp("inputs_swing_grasp.csv");
  std::string text = read_text(scene("inputs/paper_delivery_arm_swing.csv"));
  text.replace(text.find("tau1,tau2"), 9, "tau1,tau2,payload");
  std::string with_payload;
  std::stringstream lines(text);
  std::string line;
  int row = 0;
  while (std::getline(lines, line)) {
    if (!line.empty() && line[0] != '#' && line[0] != 't') line += (row++ == 2 ? ",0.5" : ",0");
    with_payload += line + "\n";
  }
  write_text(inputs, with_payload);
  for (const std::string model_name : {"rigid", "reduced"}) {
    const std::string out = temp("swing_" + model_name + ".csv");
    const CommandResult r = run_amflat("simulate " + scene("paper_delivery.yaml") + " --inputs " + inputs +
                                       " --duration 1 --output-dt 0.005 --out " + out + " --model " + model_name);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    amflat::Model model = amflat::make_model(amflat::load_scene_file(scene("paper_delivery.yaml")));
    const auto samples = amflat::read_trajectory_csv(out, 2);
    ASSERT_EQ(samples.size(), 201u);
    EXPECT_DOUBLE_EQ(samples[120].payload, 0.5);  // grasped at 0.5 s, released at 0.8 s
    EXPECT_DOUBLE_EQ(samples.back().payload, 0.0);
    EXPECT_LT(worst_dynamics_residual(model, samples), 1e-9) << model_name;
  }
}

TEST(Cli, SimulateRejectsBadInputsWithoutWritingOutput) {
  const std::string out = temp("bad.csv");
  std::remove(out.c_str());
  const std::string inputs = temp("inputs_missing_column.csv");
  write_text(inputs, "t,thrust,tau_x,tau_y,tau_z,tau1\n0,31,0,0,0,0\n");
  CommandResult r = run_amflat("simulate " + scene("paper_delivery.yaml") + " --inputs " + inputs + " --duration 1 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing column 'tau2'"), std::string::npos) << r.output;
  EXPECT_FALSE(exists(out));

  r = run_amflat("simulate " + scene("paper_delivery.yaml") + " --duration 1 --dt 0.003 --out " + out);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("multiple of dt"), std::string::npos) << r.output;
  EXPECT_FALSE(exists(out));

  r = run_amflat("simulate " + scene("paper_delivery.yaml") + " --duration 1 --out " + out + " --model magic");
  EXPECT_EQ(r.exit_code, 2);

  for (const std::string bad : {"--duration 1e9", "--duration 1 --dt 1e-9 --output-dt 1e-9", "--duration -1",
                                "--duration 1.005", "--duration nan"}) {
    r = run_amflat("simulate " + scene("paper_delivery.yaml") + " " + bad + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.output;
    EXPECT_FALSE(exists(out));
  }
}

TEST(Cli, SimulateStopsADivergingRunWithExitOne) {
  const std::string out = temp("diverge.csv");
  std::remove(out.c_str());
  const std::string inputs = temp("inputs_diverge.csv");
  write_text(inputs, "t,thrust,tau_x,tau_y,tau_z,tau1,tau2\n0,31,1e8,0,0,0,0\n");
  const CommandResult r = run_amflat("simulate " + scene("paper_delivery.yaml") + " --inputs " + inputs + " --duration 2 --out " + out);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("diverged at t ="), std::string::npos) << r.output;
  EXPECT_FALSE(exists(out));
}

}  // namespace
