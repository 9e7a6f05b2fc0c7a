// `amflat track` end to end: files, exit codes and the figures in tracking.json.
#include "amflat/flatness/flat_output_file.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "cli_helpers.hpp"

#include <gtest/gtest.h>
#include <filesystem>
#include <nlohmann/json.hpp>

namespace amflat {
namespace {

using namespace amflat::testing;
using nlohmann::json;

json read_json(const std::string& path) { return json::parse(read_text(path)); }

TEST(CliTrack, PaperScenarioFromAnOffsetWritesItsFilesAndSettles) {
  const std::string out = temp("track_paper");
  const CommandResult r =
      run_amflat("track " + scene("paper_delivery.yaml") + " --out " + out + " --initial-offset 0.1,0.1,0.1,0.1,0.1,0.1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tracking feasible"), std::string::npos);
  const json j = read_json(out + "/tracking.json");
  EXPECT_EQ(j["schema"], "amflat.tracking");
  EXPECT_EQ(j["version"], 1);
  EXPECT_TRUE(j["feasible"].get<bool>());
  EXPECT_LT(j["tube"]["entry_time_s"].get<double>(), 3.0);
  EXPECT_GE(j["decay_rate"]["measured_per_s"].get<double>(), j["decay_rate"]["guaranteed_per_s"].get<double>());
  ASSERT_EQ(j["errors"].size(), 9u);  // com x,y,z, momentum x,y,z, yaw, q1, q2
  EXPECT_NEAR(j["errors"][0]["max"].get<double>(), 0.1, 0.01);
  EXPECT_LT(j["errors"][0]["final"].get<double>(), 1e-6);

  // tracking.csv: the trajectory columns (readable as a trajectory file) plus the tracker's.
  const std::vector<TrajectorySample> motion = read_trajectory_csv(out + "/tracking.csv", 2);
  ASSERT_GT(motion.size(), 700u);
  EXPECT_NEAR(motion.front().p_WB.x() - motion.back().p_WB.x(), 0.1 - 3.0, 0.2);  // flew to the goal
  const CsvTable table = read_csv(out + "/tracking.csv");
  for (const char* column : {"cx_d", "yaw_d", "q2_d", "e_cx", "e_q2", "V", "slack", "thrust_ddot"})
    EXPECT_GE(table.find_column(column), 0) << column;
  // Full precision: the CoM error column is the difference of what the file's rows imply.
  EXPECT_NEAR(table.rows.front()[table.column("e_cx")], 0.1, 0.02);
  // The generated desired trajectory comes back as a valid flat-output file.
  EXPECT_EQ(read_flat_output_csv(out + "/desired.csv", 2).size(), motion.size());
  EXPECT_NE(read_text(out + "/tracking.svg").find("<svg"), std::string::npos);
}

TEST(CliTrack, TheWrittenDesiredTrajectoryTracksTheSameAsTheTask) {
  const std::string first = temp("track_task"), second = temp("track_file");
  ASSERT_EQ(run_amflat("track " + scene("paper_delivery.yaml") + " --out " + first).exit_code, 0);
  const CommandResult r =
      run_amflat("track " + scene("paper_delivery.yaml") + " --trajectory " + first + "/desired.csv --out " + second);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Sampled at 10 ms and interpolated by Hermite polynomials: the same motion to 1e-6.
  const auto a = read_trajectory_csv(first + "/tracking.csv", 2), b = read_trajectory_csv(second + "/tracking.csv", 2);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i].p_WB - b[i].p_WB).norm());
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT(read_json(second + "/tracking.json")["errors"][0]["max"].get<double>(), 1e-6);
}

TEST(CliTrack, ThePaperControllerIsSelectable) {
  const std::string out = temp("track_paper_form");
  const CommandResult r = run_amflat("track " + scene("paper_delivery.yaml") + " --paper --input-hold zoh --out " + out +
                                     " --initial-offset 0,0,0,0.1,0.1,0.1");
  const json j = read_json(out + "/tracking.json");
  EXPECT_EQ(j["controller"]["objective"], "paper");
  EXPECT_EQ(j["controller"]["output"], "momentum");
  EXPECT_EQ(j["controller"]["input_hold"], "zoh");
  EXPECT_NEAR(j["decay_rate"]["guaranteed_per_s"].get<double>(), 0.131, 0.005);
  // The slow paper rate does not settle the 0.1 rad offsets into the tube: exit 1, said why.
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("do not settle inside the tube"), std::string::npos);
}

TEST(CliTrack, TightLimitsAreInfeasibleWithTheSlackReported) {
  const std::string path = variant("tight_torque.yaml", "base_torque: [4.0, 4.0, 2.0]", "base_torque: [0.05, 0.05, 0.05]");
  const std::string out = temp("track_tight");
  const CommandResult r = run_amflat("track " + path + " --out " + out + " --initial-offset 0.1,0.1,0.1,0.1,0.1,0.1");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const json j = read_json(out + "/tracking.json");
  EXPECT_FALSE(j["feasible"].get<bool>());
  EXPECT_GT(j["slack"]["max"].get<double>(), 0.0);
  EXPECT_GT(j["slack"]["relaxed_updates"].get<int>(), 0);
  EXPECT_NE(r.output.find("could not be met within the input limits"), std::string::npos);
}

TEST(CliTrack, BadInputIsRejectedWithExitTwoAndNoFiles) {
  const std::string out = temp("track_bad");
  CommandResult r = run_amflat("track " + scene("paper_delivery.yaml") + " --out " + out + " --initial-offset 0.1,0.1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--initial-offset needs 6 values"), std::string::npos) << r.output;
  EXPECT_FALSE(exists(out + "/tracking.json"));
  r = run_amflat("track " + scene("paper_delivery.yaml") + " --out " + out + " --trajectory " + temp("missing.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("missing.csv"), std::string::npos) << r.output;
  r = run_amflat("track " + scene("paper_delivery.yaml") + " --out " + out + " --rate 0");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run_amflat("track " + scene("paper_delivery.yaml") + " --out " + out + " --paper --epsilon 0.5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // A payload change while moving is named with its file and time.
  const std::string moving = temp("moving_pickup.csv");
  {
    std::vector<FlatOutputSample> samples;
    for (int i = 0; i <= 100; ++i) {
      FlatOutputSample s;
      s.t = 0.01 * i;
      for (auto& c : s.sigma.c) c.setZero();
      s.sigma.c[0].z() = 1.0;
      s.sigma.c[1].x() = 0.1;  // moving at 0.1 m/s
      s.sigma.c[0].x() = 0.1 * s.t;
      s.sigma.yaw = {0.0, 0.0, 0.0};
      for (auto& e : s.sigma.eta) e = Eigen::VectorXd::Zero(2);
      s.sigma.eta[0] << -1.2, 0.6;
      s.payload = i >= 50 ? 0.5 : 0.0;
      samples.push_back(s);
    }
    write_flat_output_csv(moving, samples);
  }
  r = run_amflat("track " + scene("paper_delivery.yaml") + " --out " + out + " --trajectory " + moving);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("moving_pickup.csv: payload changes at t = 0.5"), std::string::npos) << r.output;
}

// A plan's own folder flies again with `track --plan`: undisturbed, exactly as plan's tracking
// stage flew it (the same figures), the payload change included; with a mass error, differently.
TEST(CliTrack, APlanFliesAgainFromItsFolderAsThePlanFlewIt) {
  const std::string plan = temp("track_plan_dir");
  ASSERT_EQ(run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + plan).exit_code, 0);
  const json planned = read_json(plan + "/report.json")["stages"]["tracking"];
  const std::string out = temp("track_plan_again");
  const CommandResult r = run_amflat("track " + scene("paper_delivery.yaml") + " --plan " + plan + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json flown = read_json(out + "/tracking.json");
  EXPECT_EQ(flown["duration_s"], planned["duration_s"]);
  EXPECT_EQ(flown["updates"], planned["updates"]);
  ASSERT_EQ(flown["errors"].size(), planned["errors"].size());
  for (std::size_t i = 0; i < flown["errors"].size(); ++i)
    EXPECT_NEAR(flown["errors"][i]["max"].get<double>(), planned["errors"][i]["max"].get<double>(),
                1e-9 * planned["errors"][i]["max"].get<double>())
        << flown["errors"][i]["name"];
  // The payload (0.5 kg from the pick-up on) is in the desired trajectory: a tracker told
  // nothing of it would sag; here the CoM stays within micrometres.
  EXPECT_LT(flown["errors"][0]["max"].get<double>(), 1e-5);
  const std::string heavy = temp("track_plan_heavy");
  const CommandResult h =
      run_amflat("track " + scene("paper_delivery.yaml") + " --plan " + plan + " --out " + heavy + " --mass-error 0.1");
  ASSERT_NE(h.exit_code, 2) << h.output;
  EXPECT_GT(read_json(heavy + "/tracking.json")["errors"][0]["max"].get<double>(), 1e-4);
  // The tube is the user's: at 1e-8 m the same undisturbed flight (errors of 1e-7 m) fails.
  const std::string tight = temp("track_plan_tight");
  const CommandResult t =
      run_amflat("track " + scene("paper_delivery.yaml") + " --plan " + plan + " --out " + tight + " --tube-position 1e-8");
  EXPECT_EQ(t.exit_code, 1) << t.output;
  EXPECT_NE(t.output.find("do not settle inside the tube (1e-08 m, 0.01 rad)"), std::string::npos) << t.output;
  const json tube = read_json(tight + "/tracking.json")["tube"];
  EXPECT_EQ(tube["position_m"].get<double>(), 1e-8);
  EXPECT_EQ(tube["angle_rad"].get<double>(), 0.01);
}

// Every robustness trial of a plan re-flies with `track --trial SEED`, drawn from the ranges
// report.json keeps, to the same verdict and the same worst errors as the plan's own trial.
TEST(CliTrack, ATrialOfThePlanFliesAgainExactly) {
  const std::string plan = temp("track_trial_plan");
  const CommandResult p = run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + plan +
                                     " --trials 3 --wind 2 --mass-error 0.08 --jobs 2");
  ASSERT_NE(p.exit_code, 2) << p.output;
  const json stage = read_json(plan + "/report.json")["stages"]["robustness"];
  ASSERT_EQ(stage["trials"], 3);
  EXPECT_EQ(stage["ranges"]["wind_m_per_s"].get<double>(), 2.0);
  EXPECT_EQ(stage["ranges"]["mass_error"].get<double>(), 0.08);
  EXPECT_TRUE(exists(plan + "/robustness.csv"));
  for (int seed = 1; seed <= 3; ++seed) {
    const json& planned = stage["outcomes"][seed - 1];
    ASSERT_EQ(planned["seed"], seed);
    const std::string out = temp("track_trial_" + std::to_string(seed));
    const CommandResult r = run_amflat("track " + scene("paper_delivery.yaml") + " --plan " + plan + " --out " + out +
                                       " --trial " + std::to_string(seed));
    ASSERT_NE(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.exit_code == 0, planned["success"].get<bool>()) << r.output;
    EXPECT_NE(r.output.find("trial " + std::to_string(seed) + (planned["success"].get<bool>() ? " succeeds" : " fails")),
              std::string::npos)
        << r.output;
    // The run's largest CoM error per axis is the plan's trial's, to the last bit.
    const json flown = read_json(out + "/tracking.json");
    double com = 0.0;
    for (int axis = 0; axis < 3; ++axis) com = std::max(com, flown["errors"][axis]["max"].get<double>());
    EXPECT_EQ(com, planned["max_com_error_m"].get<double>()) << seed;
    EXPECT_EQ(flown["disturbances"]["seed"], seed);
    EXPECT_EQ(flown["disturbances"]["control_delay"], true);
  }
}

TEST(CliTrack, ATrialNeedsAPlanThatRanTrials) {
  const std::string plan = temp("track_trial_none");
  ASSERT_EQ(run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + plan + " --trials 0").exit_code, 0);
  EXPECT_EQ(read_json(plan + "/report.json")["stages"]["robustness"]["status"], "skipped");
  CommandResult r = run_amflat("track " + scene("paper_delivery.yaml") + " --plan " + plan + " --out " + plan +
                               "/out --trial 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("stages.robustness: the plan ran no trials (status skipped)"), std::string::npos) << r.output;
  EXPECT_FALSE(exists(plan + "/out/tracking.json"));
  r = run_amflat("track " + scene("paper_delivery.yaml") + " --out " + plan + "/out --trial 1");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--trial requires --plan"), std::string::npos) << r.output;
  for (const char* option : {"--mass-error 0.1", "--tube-position 0.05", "--epsilon 0.25", "--rate 500", "--paper"}) {
    r = run_amflat("track " + scene("paper_delivery.yaml") + " --plan " + plan + " --out " + plan + "/out --trial 1 " +
                   option);
    EXPECT_EQ(r.exit_code, 2) << option << "\n" << r.output;
    EXPECT_NE(r.output.find("excludes"), std::string::npos) << r.output;
  }
}

TEST(CliTrack, ATrialSeedBeyondThePlansTrialsIsRefused) {
  const std::string plan = temp("track_trial_few");
  ASSERT_NE(run_amflat("plan " + scene("window_fold.yaml") + " --out " + plan + " --trials 2").exit_code, 2);
  const CommandResult r =
      run_amflat("track " + scene("window_fold.yaml") + " --plan " + plan + " --out " + plan + "/out --trial 3");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("ran 2 trials (seeds 1..2"), std::string::npos) << r.output;
  EXPECT_FALSE(exists(plan + "/out/tracking.json"));
}

TEST(CliTrack, ABadPlanFolderIsNamedWithExitTwo) {
  const std::string plan = temp("track_plan_bad");
  ASSERT_EQ(run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + plan + " --no-track").exit_code, 0);
  const std::string good = read_text(plan + "/polynomials.json");
  struct Case {
    std::string from, to, expect;
  };
  const std::vector<Case> cases = {
      {"\"schema\": \"amflat.polynomials\"", "\"schema\": \"amflat.plan\"", "schema"},
      {"\"duration_s\": ", "\"duration_s\": -", "segments[0].duration_s: must be positive"},
      {"\"payload_kg\": 0.5", "\"payload_kg\": -0.5", "payload_kg: must not be negative"},
      {"\"t0_s\": 0.0", "\"t0_s\": 1.0", "t0_s"},
  };
  for (const Case& c : cases) {
    ASSERT_NE(good.find(c.from), std::string::npos) << c.from;
    std::string bad = good;  // every occurrence (the knots repeat the segments' payloads)
    for (std::size_t at = bad.find(c.from); at != std::string::npos; at = bad.find(c.from, at + c.to.size()))
      bad.replace(at, c.from.size(), c.to);
    const std::string dir = temp("track_plan_bad_case");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    write_text(dir + "/polynomials.json", bad);
    const CommandResult r = run_amflat("track " + scene("paper_delivery.yaml") + " --plan " + dir + " --out " + dir + "/out");
    EXPECT_EQ(r.exit_code, 2) << c.to << "\n" << r.output;
    EXPECT_NE(r.output.find(dir + "/polynomials.json"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << r.output;
    EXPECT_FALSE(exists(dir + "/out/tracking.json"));
  }
  // Another robot's plan (k = 0 against the k = 2 scene), a missing folder, and both inputs.
  const std::string quad = temp("track_plan_quad");
  ASSERT_EQ(run_amflat("plan " + scene("quad_k0.yaml") + " --out " + quad + " --no-track").exit_code, 0);
  CommandResult r = run_amflat("track " + scene("paper_delivery.yaml") + " --plan " + quad + " --out " + quad + "/out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("channels.angles"), std::string::npos) << r.output;
  r = run_amflat("track " + scene("paper_delivery.yaml") + " --plan " + quad + "/missing --out " + quad + "/out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("polynomials.json: cannot open the file (No such file or directory)"), std::string::npos) << r.output;
  r = run_amflat("track " + scene("paper_delivery.yaml") + " --plan " + plan + " --trajectory x.csv --out " + quad + "/out");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace amflat
