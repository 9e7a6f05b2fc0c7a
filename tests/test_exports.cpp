// The exports' pieces: the exact sampler (its jerk against finite differences of the exact
// acceleration and velocity, its values against the flatness map), the resampling grid, the
// ENU -> NED frame change (against a rotation built independently) and the OMPL benchmark log.
#include "amflat/exports/exact_samples.hpp"
#include "amflat/exports/frames.hpp"
#include "amflat/exports/ompl_benchmark_log.hpp"
#include "amflat/exports/trajectory_export.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

namespace amflat {
namespace {

using exports::ExactSample;
using exports::ExactSampler;

Scene paper_delivery() { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml"); }

FlatKnot knot(const Eigen::Vector3d& c, double yaw, const Eigen::Vector2d& eta, bool rest) {
  FlatKnot k;
  k.c_before = k.c_after = c;
  k.yaw = yaw;
  k.eta = eta;
  k.rest = rest;
  return k;
}

// A brisk flight through a moving middle knot: jerk of several m/s^3, yaw and joints turning.
PolynomialFlatTrajectory flight() {
  return minimum_snap_trajectory({knot({0.0, 0.0, 1.5}, 0.0, {-1.5, 0.2}, true),
                                  knot({1.2, 0.8, 1.9}, 0.9, {-0.9, 0.7}, false),
                                  knot({2.5, -0.4, 1.4}, -0.5, {-1.3, -0.3}, true)},
                                 {1.6, 1.9});
}

double max_abs(const Eigen::Vector3d& v) { return v.lpNorm<Eigen::Infinity>(); }

TEST(ExactSamples, JerkIsTheDerivativeOfTheAccelerationAndTheSecondOfTheVelocity) {
  const PolynomialFlatTrajectory trajectory = flight();
  ExactSampler sampler(paper_delivery(), trajectory);
  double largest = 0.0;
  for (double t : {0.3, 0.8, 1.1, 1.45, 2.2, 2.9, 3.3}) {
    const ExactSample s = sampler.at(t);
    largest = std::max(largest, max_abs(s.j_W));
    const double h = 1e-4;
    const Eigen::Vector3d from_a = (sampler.at(t + h).a_W - sampler.at(t - h).a_W) / (2 * h);
    EXPECT_LT(max_abs(s.j_W - from_a), 1e-6 * (1 + max_abs(s.j_W))) << "t = " << t;
    const double g = 1e-3;
    const Eigen::Vector3d from_v = (sampler.at(t + g).v_W - 2 * s.v_W + sampler.at(t - g).v_W) / (g * g);
    EXPECT_LT(max_abs(s.j_W - from_v), 1e-5 * (1 + max_abs(s.j_W))) << "t = " << t;
  }
  EXPECT_GT(largest, 1.0);  // a motion whose jerk matters, not a hover
}

TEST(ExactSamples, ValuesAreTheFlatnessMapOfThePolynomials) {
  const Scene scene = paper_delivery();
  const PolynomialFlatTrajectory trajectory = flight();
  ExactSampler sampler(scene, trajectory);
  Model model = make_model(scene);
  for (double t : {0.0, 1.6, 2.4, 3.5}) {
    const ExactSample s = sampler.at(t);
    const FlatnessMap m = flatness_map(model, trajectory.at(t));
    EXPECT_EQ(s.p_WB, m.p_WB);
    EXPECT_EQ(s.v_W, m.v_W);
    EXPECT_EQ(s.a_W, m.a_W);
    EXPECT_EQ(s.rpy, m.rpy);
    EXPECT_EQ(s.w_B, m.w_B);
    EXPECT_EQ(s.tau_joints, m.tau_joints);
    EXPECT_EQ(s.q, m.q);
    EXPECT_EQ(s.ddq, m.ddq);
  }
}

TEST(ExactSamples, ResampleTimesAreMultiplesOfThePeriodAndEndAtTheEnd) {
  std::vector<double> t = exports::resample_times(0.0, 1.234, 100.0);
  ASSERT_EQ(t.size(), 125u);  // 0 .. 1.23, then 1.234
  EXPECT_EQ(t[7], 7.0 / 100.0);
  EXPECT_EQ(t[123], 1.23);
  EXPECT_EQ(t.back(), 1.234);
  t = exports::resample_times(0.5, 1.5, 4.0);
  ASSERT_EQ(t.size(), 5u);  // the end on the grid is not repeated
  EXPECT_EQ(t.back(), 1.5);
  for (double bad : {0.0, -1.0, std::nan(""), HUGE_VAL})
    EXPECT_THROW(exports::resample_times(0.0, 1.0, bad), std::invalid_argument) << bad;
}

Eigen::Matrix3d zyx(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

TEST(ExportFrames, NedHeadingIsTheYawOfTheFrdBodyInNed) {
  Eigen::Matrix3d enu_to_ned;  // rows: north, east, down in ENU coordinates
  enu_to_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Eigen::Matrix3d flu_to_frd = Eigen::Vector3d(1, -1, -1).asDiagonal();
  for (double yaw : {0.0, 0.4, M_PI / 2, 2.5, -2.9, 7.1, -12.0})
    for (double roll : {0.0, 0.3, -0.2})
      for (double pitch : {0.0, -0.25, 0.4}) {
        const Eigen::Matrix3d R_ned = enu_to_ned * zyx(roll, pitch, yaw) * flu_to_frd;
        const double expected = std::atan2(R_ned(1, 0), R_ned(0, 0));
        const double got = exports::yaw_ned_from_enu(yaw);
        EXPECT_NEAR(std::remainder(got - expected, 2 * M_PI), 0.0, 1e-12);
        EXPECT_GT(got, -M_PI);
        EXPECT_LE(got, M_PI);
      }
  EXPECT_NEAR(exports::yaw_ned_from_enu(0.0), M_PI / 2, 1e-15);      // facing east
  EXPECT_NEAR(exports::yaw_ned_from_enu(M_PI / 2), 0.0, 1e-15);      // facing north
  EXPECT_EQ(exports::ned_from_enu({1, 2, 3}), Eigen::Vector3d(2, 1, -3));
}

TEST(ExportFrames, YawspeedIsTheRateAboutNedDown) {
  const Eigen::Matrix3d R = zyx(0.2, -0.3, 1.1);
  const Eigen::Vector3d w_B(0.3, -0.5, 0.7);
  const Eigen::Vector3d w_W = R * w_B;
  EXPECT_NEAR(exports::yawspeed_ned(R, w_B), -w_W.z(), 1e-15);
  // Against the Euler rates: d(yaw)/dt differs by roll_dot sin(pitch) (w_W.z = yaw_dot - roll_dot sin(pitch)).
  const double h = 1e-6, roll = 0.2, pitch = -0.3, yaw = 1.1, droll = 0.4, dpitch = -0.2, dyaw = 0.9;
  const Eigen::Matrix3d R1 = zyx(roll + h * droll, pitch + h * dpitch, yaw + h * dyaw), R0 = zyx(roll, pitch, yaw);
  const Eigen::Matrix3d S = R0.transpose() * (R1 - R0) / h;  // [w_B]x to O(h)
  const Eigen::Vector3d w(S(2, 1), S(0, 2), S(1, 0));
  EXPECT_NEAR(exports::yawspeed_ned(R0, w), -(dyaw - droll * std::sin(pitch)), 1e-5);
}

TEST(ExportFrames, QuaternionsStayOnOneHemisphere) {
  const Eigen::Quaterniond first = exports::continuous_quaternion(zyx(0.1, 0.2, 3.1), Eigen::Quaterniond::Identity());
  EXPECT_GE(first.w(), 0.0);
  Eigen::Quaterniond previous = first;
  previous.coeffs() = -previous.coeffs();
  const Eigen::Quaterniond next = exports::continuous_quaternion(zyx(0.1, 0.2, 3.15), previous);
  EXPECT_GT(next.coeffs().dot(previous.coeffs()), 0.99);
  EXPECT_LT((next.toRotationMatrix() - zyx(0.1, 0.2, 3.15)).norm(), 1e-15 * 10);
}

TEST(ExportPaths, JointsFileBesideTheBaseFile) {
  EXPECT_EQ(exports::joints_path_for("out/setpoints.csv"), "out/setpoints_joints.csv");
  EXPECT_EQ(exports::joints_path_for("plan.yaml"), "plan_joints.yaml");
  EXPECT_EQ(exports::joints_path_for("/tmp/sp"), "/tmp/sp_joints");
}

TEST(OmplBenchmarkLog, HeaderPropertiesAndRunsInOmplsLayout) {
  exports::BenchmarkExperiment x;
  x.name = "my batch";
  x.host = "node1";
  x.start_date = "2025-01-01T12:00:00";
  x.setup = "line one\n|>>> not the end\n";
  x.seed = 7;
  x.total_time = 12.5;
  x.planner = "amflat plan rrtconnect";
  x.settings = {{"seed", "7"}, {"planner", "rrtconnect"}};
  exports::BenchmarkRun a;
  a.scene = "a;b";
  a.verdict = "feasible";
  a.waypoints_solved = true;
  a.time = 0.1;
  exports::BenchmarkRun b;
  b.scene = "c";
  b.verdict = "timeout";
  x.runs = {a, b};
  const std::string log = exports::ompl_benchmark_log(x);
  EXPECT_EQ(log.substr(0, log.find("<<<|")),
            "OMPL version 1.5.2\nExperiment my_batch\nRunning on node1\nStarting at 2025-01-01T12:00:00\n");
  EXPECT_NE(log.find("<<<|\nline one\n |>>> not the end\n|>>>\n7 is the random seed\ninf seconds per run\n"
                     "inf MB per run\n2 runs per planner\n12.5 seconds spent to collect the data\n1 enum type\n"
                     "verdict|feasible|infeasible|timeout|crash|error\n1 planners\namflat plan rrtconnect\n"
                     "2 common properties\nplanner = rrtconnect\nseed = 7\n10 properties for each run\n"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("\n2 runs\n; ; a_b; ; 1; 0.10000000000000001; ; 0; ; 1; \n; ; c; ; 0; ; ; 2; ; 0; \n.\n"),
            std::string::npos)
      << log;
  x.runs[1].verdict = "unknown";
  EXPECT_THROW(exports::ompl_benchmark_log(x), std::invalid_argument);
}

}  // namespace
}  // namespace amflat
