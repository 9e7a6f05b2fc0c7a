// `amflat plan` and `amflat verify` end to end: every shipped scene plans to a trajectory that
// verifies, whose file is physically consistent (rigid-body inverse dynamics recomputed here)
// and whose polynomials reproduce it; infeasible limits are named; bad input exits 2.
#include "amflat/io/csv.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/io/trajectory_state.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "cli_helpers.hpp"

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <filesystem>
#include <map>

namespace amflat {
namespace {

using namespace amflat::testing;
using json = nlohmann::json;

json read_json(const std::string& path) { return json::parse(read_text(path)); }

// max |H nu_dot + C - B u| / (m_t g + |B u|) over the file's rows.
double max_relative_residual(const Scene& scene, const std::vector<TrajectorySample>& samples) {
  Model model = make_model(scene);
  double worst = 0.0;
  for (const TrajectorySample& s : samples) {
    set_payload_mass(model, s.payload);
    const RigidBodyState x = rigid_body_state(s);
    const RigidBodyAcceleration a = rigid_body_acceleration(s);
    const Eigen::VectorXd Bu = generalized_force({s.thrust, s.tau_B, s.tau_joints});
    const double r = (rigid_body_inverse_dynamics(model, x, a) - Bu).norm() / (model.total_mass() * model.gravity + Bu.norm());
    worst = std::max(worst, r);
  }
  return worst;
}

class ShippedScene : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScene, PlansAFeasibleTrajectoryThatVerifies) {
  const std::string name = GetParam();
  const std::string dir = temp("plan_" + name);
  std::filesystem::remove_all(dir);
  const CommandResult r = run_amflat("plan " + scene(name + ".yaml") + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* file : {"waypoints.csv", "trajectory.csv", "polynomials.json", "tracking.csv", "report.json"})
    EXPECT_TRUE(exists(dir + "/" + file)) << file;
  const json report = read_json(dir + "/report.json");
  EXPECT_EQ(report["schema"], "amflat.plan");
  EXPECT_TRUE(report["feasible"].get<bool>());
  EXPECT_TRUE(report["stages"]["tracking"]["feasible"].get<bool>());
  const std::map<std::string, std::string> passed = {{"waypoints", "solved"}, {"hover", "passed"},
                                                     {"optimization", "SQP_Solved"}, {"collision", "clear"},
                                                     {"audit", "passed"}, {"tracking", "passed"}};
  for (const auto& [stage, status] : passed) EXPECT_EQ(report["stages"][stage]["status"], status) << stage;
  EXPECT_EQ(report["stages"]["optimization"]["solver"], "sqp");  // no shipped scene needs Ipopt's fallback
  const double hover_with_payload = report["robot"]["hover_thrust_max_payload_N"].get<double>();
  EXPECT_LT(hover_with_payload, report["robot"]["thrust_max_N"].get<double>());
  for (const json& c : report["constraints"]) EXPECT_GE(c["margin"].get<double>(), 0.0) << c.dump();

  // The file's own physics, recomputed here: inverse dynamics against its inputs.
  const Scene s = load_scene_file(scene(name + ".yaml"));
  const std::vector<TrajectorySample> samples = read_trajectory_csv(dir + "/trajectory.csv", s.robot.dof());
  ASSERT_GE(samples.size(), 100u);
  EXPECT_LE(samples[1].t - samples[0].t, 0.005 + 1e-12);
  EXPECT_LT(max_relative_residual(s, samples), 1e-6);
  EXPECT_NEAR(samples.back().t, report["duration_s"].get<double>(), 1e-9);

  const CommandResult v = run_amflat("verify " + scene(name + ".yaml") + " " + dir + "/trajectory.csv --out " + dir + "/verify.json");
  ASSERT_EQ(v.exit_code, 0) << v.output;
  const json verified = read_json(dir + "/verify.json");
  EXPECT_EQ(verified["mode"], "verify");
  EXPECT_TRUE(verified["feasible"].get<bool>());
  for (const json& c : verified["constraints"]) EXPECT_GE(c["margin"].get<double>(), 0.0) << c.dump();
}

// plan and verify given paths relative to their working folder: report.json holds them made
// absolute, so that report DIR reads the scene and the trajectory from any other folder.
TEST(PlanReportPaths, AreAbsoluteSoThatReportReadsThemFromAnotherFolder) {
  const std::string work = temp("relative_paths");
  std::filesystem::remove_all(work);
  std::filesystem::create_directories(work + "/run");
  std::filesystem::create_directories(work + "/elsewhere");
  std::filesystem::create_directories(work + "/run/checked");
  std::filesystem::copy_file(scene("paper_delivery.yaml"), work + "/run/scene.yaml");
  const CommandResult p = run_amflat_in(work + "/run", "plan scene.yaml --out out --no-track");
  ASSERT_EQ(p.exit_code, 0) << p.output;
  const CommandResult v = run_amflat_in(work + "/run", "verify scene.yaml out/trajectory.csv --out checked/report.json");
  ASSERT_EQ(v.exit_code, 0) << v.output;
  const std::string run = std::filesystem::canonical(work + "/run").string();
  EXPECT_EQ(read_json(work + "/run/out/report.json")["scene"]["file"], run + "/scene.yaml");
  const json verified = read_json(work + "/run/checked/report.json");
  EXPECT_EQ(verified["scene"]["file"], run + "/scene.yaml");
  EXPECT_EQ(verified["trajectory_file"], run + "/out/trajectory.csv");
  for (const char* dir : {"../run/out", "../run/checked"}) {
    const CommandResult r = run_amflat_in(work + "/elsewhere", std::string("report ") + dir);
    EXPECT_EQ(r.exit_code, 0) << dir << ": " << r.output;
    EXPECT_NE(r.output.find("wrote " + std::string(dir) + "/report.html"), std::string::npos) << r.output;
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, ShippedScene,
                         ::testing::Values("paper_delivery", "window_fold", "shelf_pickup", "forest", "corridor",
                                           "open_field", "quad_k0", "arm3_nonplanar", "tall_stack",
                                           "arm6_pipe_inspection", "heavy_payload", "cluttered_room_cloud",
                                           "cluttered_room_octomap", "urdf_paddle_slot", "urdf_claw_pole", "forest_k0"));

TEST(CliPlan, PolynomialsReproduceTheTrajectoryFile) {
  const std::string dir = temp("plan_polynomials");
  ASSERT_EQ(run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + dir + " --no-track").exit_code, 0);
  const json p = read_json(dir + "/polynomials.json");
  const std::vector<TrajectorySample> samples = read_trajectory_csv(dir + "/trajectory.csv", 2);
  // yaw and the joints are flat outputs: the file's columns are the polynomials' values.
  int checked = 0;
  for (const TrajectorySample& s : samples) {
    for (const json& seg : p["segments"]) {
      const double t0 = seg["t0_s"], T = seg["duration_s"];
      if (s.t < t0 || s.t > t0 + T) continue;
      const double u = (s.t - t0) / T;
      std::vector<double> value;
      for (const json& channel : seg["angles"]) {
        double v = 0.0, power = 1.0;
        for (const json& a : channel) v += a.get<double>() * power, power *= u;
        value.push_back(v);
      }
      EXPECT_NEAR(value[0], s.rpy[2], 1e-9) << s.t;
      EXPECT_NEAR(value[1], s.q[0], 1e-9) << s.t;
      EXPECT_NEAR(value[2], s.q[1], 1e-9) << s.t;
      ++checked;
      break;
    }
  }
  EXPECT_EQ(checked, static_cast<int>(samples.size()));
  EXPECT_EQ(p["segments"].front()["payload_kg"], 0.0);
  EXPECT_EQ(p["segments"].back()["payload_kg"], 0.5);
}

// flat.csv holds the plan's flat outputs: without a payload change (window_fold) on the
// trajectory file's own times, so that `flatmap` rebuilds trajectory.csv from it bit for bit; with one (the
// pick-up of paper_delivery, an instant written twice), `flatmap` gives a file that verifies
// and `track --trajectory` flies it as closely as the plan's own tracking stage.
TEST(CliPlan, FlatCsvMapsBackToTheTrajectoryAndFlies) {
  const std::string window = temp("plan_flat_window");
  ASSERT_EQ(run_amflat("plan " + scene("window_fold.yaml") + " --out " + window + " --no-track").exit_code, 0);
  const std::string mapped = temp("plan_flat_window_mapped.csv");
  const CommandResult m = run_amflat("flatmap " + scene("window_fold.yaml") + " " + window + "/flat.csv --out " + mapped);
  ASSERT_EQ(m.exit_code, 0) << m.output;
  const CsvTable planned = read_csv(window + "/trajectory.csv"), rebuilt = read_csv(mapped);
  ASSERT_EQ(rebuilt.rows.size(), planned.rows.size());
  for (std::size_t c = 0; c < planned.header.size(); ++c) {
    const int column = rebuilt.column(planned.header[c]);
    for (std::size_t r = 0; r < planned.rows.size(); ++r)
      ASSERT_EQ(rebuilt.rows[r][column], planned.rows[r][c]) << planned.header[c] << " row " << r;
  }

  const std::string dir = temp("plan_flat_delivery");
  ASSERT_EQ(run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + dir + " --trials 0").exit_code, 0);
  const CsvTable flat = read_csv(dir + "/flat.csv");
  const int t = flat.column("t"), payload = flat.column("payload");
  int instants = 0;
  for (std::size_t r = 1; r < flat.rows.size(); ++r)
    if (flat.rows[r][t] == flat.rows[r - 1][t]) {
      ++instants;
      EXPECT_EQ(flat.rows[r - 1][payload], 0.0);
      EXPECT_EQ(flat.rows[r][payload], 0.5);
    }
  EXPECT_EQ(instants, 1);
  const std::string motion = temp("plan_flat_delivery_mapped.csv");
  ASSERT_EQ(run_amflat("flatmap " + scene("paper_delivery.yaml") + " " + dir + "/flat.csv --out " + motion).exit_code, 0);
  const CommandResult v = run_amflat("verify " + scene("paper_delivery.yaml") + " " + motion);
  EXPECT_EQ(v.exit_code, 0) << v.output;
  // Without an arm (k = 0: no joint columns to compare at the instant), the same.
  const std::string quad = temp("plan_flat_quad");
  ASSERT_EQ(run_amflat("plan " + scene("quad_k0.yaml") + " --out " + quad + " --no-track").exit_code, 0);
  const std::string quad_motion = temp("plan_flat_quad_mapped.csv");
  ASSERT_EQ(run_amflat("flatmap " + scene("quad_k0.yaml") + " " + quad + "/flat.csv --out " + quad_motion).exit_code, 0);
  EXPECT_EQ(run_amflat("verify " + scene("quad_k0.yaml") + " " + quad_motion).exit_code, 0);
  const std::string flown = temp("plan_flat_delivery_flown");
  const CommandResult f =
      run_amflat("track " + scene("paper_delivery.yaml") + " --trajectory " + dir + "/flat.csv --out " + flown);
  ASSERT_EQ(f.exit_code, 0) << f.output;
  const json stage = read_json(dir + "/report.json")["stages"]["tracking"], again = read_json(flown + "/tracking.json");
  EXPECT_EQ(again["errors"][0]["name"], stage["errors"][0]["name"]);
  EXPECT_LT(again["errors"][0]["max"].get<double>(), 1e-5);
  EXPECT_NEAR(again["duration_s"].get<double>(), stage["duration_s"].get<double>(), 1e-12);
}

TEST(CliPlan, ThrustBelowHoverIsInfeasibleNamingTheThrust) {
  const std::string path = variant("plan_weak_thrust.yaml", "thrust: [2.0, 80.0]", "thrust: [2.0, 30.0]");
  const std::string dir = temp("plan_weak_thrust");
  const CommandResult r = run_amflat("plan " + path + " --out " + dir);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("thrust_max"), std::string::npos) << r.output;
  const json report = read_json(dir + "/report.json");
  EXPECT_FALSE(report["feasible"].get<bool>());
  EXPECT_EQ(report["stage"], "hover");
  // The hovers are checked first: no path is searched for a robot that cannot hover.
  EXPECT_EQ(report["stages"]["hover"]["status"], "failed");
  EXPECT_EQ(report["stages"]["hover"]["failure"], report["failure"]);
  EXPECT_NE(report["failure"].get<std::string>().find("hovering at task.start (payload 0 kg)"), std::string::npos);
  for (const char* later : {"waypoints", "optimization", "collision", "audit", "tracking"})
    EXPECT_EQ(report["stages"][later], json({{"status", "not_run"}})) << later;
  // 2.7 kg base, two 0.25 kg links, 0.5 kg parcel: 3.7 kg g.
  EXPECT_NEAR(report["robot"]["hover_thrust_max_payload_N"].get<double>(), 3.7 * 9.81, 1e-9);
  EXPECT_FALSE(exists(dir + "/trajectory.csv"));
}

TEST(CliPlan, AJointTorqueNoTrajectoryCanMeetIsNamed) {
  // The parcel's weight alone needs more than 1 N m at joint 1.
  const std::string path = variant("plan_weak_joint.yaml", "limits: {q: [-2.8, 2.8], dq: 4.0, tau: 6.0}",
                                   "limits: {q: [-2.8, 2.8], dq: 4.0, tau: 1.0}");
  const CommandResult r = run_amflat("plan " + path + " --out " + temp("plan_weak_joint"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("tau1"), std::string::npos) << r.output;
}

TEST(CliPlan, HoverInsideTheActuatorReserveNamesTheReserve) {
  // 38 N covers the 36.3 N hover with the parcel, the 10 % reserve (34.4 N) does not.
  const std::string path = variant("plan_reserve.yaml", "thrust: [2.0, 80.0]", "thrust: [2.0, 38.0]");
  const CommandResult r = run_amflat("plan " + path + " --out " + temp("plan_reserve"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("needs 36.3 N, above 34.4 N (the limit 38 N less the actuator reserve"), std::string::npos)
      << r.output;
  EXPECT_EQ(run_amflat("plan " + path + " --out " + temp("plan_reserve0") + " --actuator-reserve 0 --no-track").exit_code, 0);
}

TEST(CliPlan, APickUpAtTheGoalEndsWithAHoverCarryingIt) {
  // The via point is the goal: the parcel is picked up there and held for a final hover.
  const std::string path = variant("plan_pickup_at_goal.yaml", "{xyz: [1, 1, 1.5], yaw: 0.5, q: [-0.3, 0.2], payload: 0.5}",
                                   "{xyz: [3, 3, 1.2], yaw: 1.0, q: [-1.2, 0.6], payload: 0.5}");
  const std::string dir = temp("plan_pickup_at_goal");
  const CommandResult r = run_amflat("plan " + path + " --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<TrajectorySample> samples = read_trajectory_csv(dir + "/trajectory.csv", 2);
  EXPECT_EQ(samples.back().payload, 0.5);
  EXPECT_EQ(samples.front().payload, 0.0);
  // The base never jumps: consecutive samples 5 ms apart are within 5 ms of motion.
  for (std::size_t i = 1; i < samples.size(); ++i)
    EXPECT_LT((samples[i].p_WB - samples[i - 1].p_WB).norm(), 0.05) << samples[i].t;
}

TEST(CliPlan, NoPathIsInfeasibleAtTheWaypointStage) {
  const std::string dir = temp("plan_blocked");
  const CommandResult r = run_amflat("plan " + scene("blocked.yaml") + " --out " + dir + " --planner-time-limit 0.5");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(read_json(dir + "/report.json")["stage"], "waypoints");
}

TEST(CliVerify, ATamperedFileIsInconsistentAndBadFilesAreBadInput) {
  const std::string dir = temp("plan_tamper");
  ASSERT_EQ(run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + dir + " --no-track").exit_code, 0);
  CsvTable t = read_csv(dir + "/trajectory.csv");
  const auto thrust = std::find(t.header.begin(), t.header.end(), "thrust") - t.header.begin();
  t.rows[t.rows.size() / 2][thrust] *= 1.05;
  {
    CsvWriter out(dir + "/tampered.csv", t.header);
    for (const auto& row : t.rows) out.write_row(row);
    out.commit();
  }
  const CommandResult r = run_amflat("verify " + scene("paper_delivery.yaml") + " " + dir + "/tampered.csv");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("INCONSISTENT"), std::string::npos) << r.output;
  EXPECT_EQ(run_amflat("verify " + scene("paper_delivery.yaml") + " " + dir + "/missing.csv").exit_code, 2);
  EXPECT_EQ(run_amflat("verify " + scene("quad_k0.yaml") + " " + dir + "/trajectory.csv").exit_code, 2);
}

// `--out` naming a device (one of our own, with /dev/null's numbers, in a scratch folder) writes
// into it: the node stays a character device, and no temporary file is left beside it.
TEST(CliVerify, OutOnADeviceWritesIntoItAndKeepsTheDevice) {
  const std::string dir = temp("verify_device");
  std::filesystem::remove_all(dir);
  ASSERT_EQ(run_amflat("plan " + scene("quad_k0.yaml") + " --out " + dir + " --no-track").exit_code, 0);
  const std::string node = dir + "/devices/null";
  std::filesystem::create_directories(dir + "/devices");
  if (::mknod(node.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0) GTEST_SKIP() << "mknod needs root";
  const CommandResult r = run_amflat("verify " + scene("quad_k0.yaml") + " " + dir + "/trajectory.csv --out " + node);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  struct stat st {};
  ASSERT_EQ(::lstat(node.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << "verify --out replaced the device by a regular file";
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir + "/devices"), std::filesystem::directory_iterator{}), 1);
}

TEST(CliPlan, ByDefaultAViaPointBesideABoxIsPlannedThatTheTiltAllowanceRefuses) {
  // 0.2 m from the box: within world.clearance + r_base sin(tilt_max) = 0.2068 m, beyond
  // world.clearance. The default (motion clearance) plans it; --tilt-allowance refuses it as
  // bad input before planning, naming the point, the obstacle and the allowance.
  const std::string file = std::string(AMFLAT_SOURCE_DIR) + "/tests/data/motion_clearance/via_beside_box.yaml";
  const std::string dir = temp("plan_via_beside_box");
  const CommandResult planned = run_amflat("plan " + file + " --out " + dir + " --no-track");
  EXPECT_EQ(planned.exit_code, 0) << planned.output;
  const json report = read_json(dir + "/report.json");
  EXPECT_TRUE(report["feasible"].get<bool>());
  const CommandResult refused = run_amflat("plan " + file + " --out " + dir + "_tilt --no-track --tilt-allowance");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("task.via[0]"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("tilt allowance"), std::string::npos) << refused.output;
}

// The README's walkthrough, as it is written there.
TEST(CliPlan, TheReadmesFirstSceneChecksPlansAndFliesAgain) {
  const std::string file = std::string(AMFLAT_SOURCE_DIR) + "/examples/first.yaml";
  const CommandResult check = run_amflat("check-scene " + file);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(check.output.find("task points   clear of the obstacles"), std::string::npos) << check.output;
  const std::string out = temp("plan_first");
  const CommandResult plan = run_amflat("plan " + file + " --out " + out);
  ASSERT_EQ(plan.exit_code, 0) << plan.output;
  EXPECT_NE(plan.output.find("feasible: 5.443 s trajectory"), std::string::npos) << plan.output;  // as the README says
  EXPECT_TRUE(exists(out + "/report.html"));
  const CommandResult flown =
      run_amflat("track " + file + " --plan " + out + " --out " + temp("plan_first_flown") + " --mass-error 0.1 --hold 5");
  EXPECT_EQ(flown.exit_code, 0) << flown.output;
}

}  // namespace
}  // namespace amflat
