// `amflat export` end to end on a plan of paper_delivery: the exported files parsed back, the
// frame change undone here independently, and compared with trajectory.csv to 1e-12; --rate
// against a Hermite interpolation of the file's rows (exact to 1e-9, which linear interpolation
// misses by 1e-6); bad input exits 2 and writes nothing.
#include "cli_helpers.hpp"

#include "amflat/io/csv.hpp"
#include "amflat/io/trajectory_file.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace amflat {
namespace {

using namespace amflat::testing;
namespace fs = std::filesystem;

constexpr int kDof = 2;

// A fresh plan of paper_delivery (its grasp included) in a folder of the test's own.
std::string planned(const std::string& name) {
  const std::string dir = temp("export_" + name);
  fs::remove_all(dir);
  const CommandResult r = run_amflat("plan " + scene("paper_delivery.yaml") + " --out " + dir + " --no-track");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return dir;
}

// trajectory.csv's rows, a payload change at an instant (two rows at one time) taken once.
std::vector<TrajectorySample> file_rows(const std::string& dir) {
  std::vector<TrajectorySample> rows;
  for (const TrajectorySample& s : read_trajectory_csv(dir + "/trajectory.csv", kDof))
    if (rows.empty() || s.t != rows.back().t) rows.push_back(s);
  return rows;
}

// The polynomials' knots: the jerk jumps there (the joints and yaw are continuous to their 2nd
// derivative only), so finite differences and interpolations across one say nothing.
std::vector<double> knots(const std::string& dir) {
  return nlohmann::json::parse(read_text(dir + "/polynomials.json"))["knot_times_s"].get<std::vector<double>>();
}

bool knot_within(const std::vector<double>& knots, double a, double b) {
  return std::any_of(knots.begin(), knots.end(), [&](double k) { return k > a && k < b; });
}

Eigen::Matrix3d zyx(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A vector of PX4's NED back in amflat's W (ENU): north, east, down -> east, north, up.
Eigen::Vector3d enu_of(const CsvTable& t, std::size_t row, const std::string& field) {
  auto cell = [&](int i) { return t.rows[row][t.column(field + "[" + std::to_string(i) + "]")]; };
  return {cell(1), cell(0), -cell(2)};
}

void expect_near(const Eigen::VectorXd& got, const Eigen::VectorXd& want, double tolerance, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  EXPECT_LE((got - want).lpNorm<Eigen::Infinity>(), tolerance * (1.0 + want.lpNorm<Eigen::Infinity>())) << what;
}

TEST(CliExport, Px4RowsAreTheTrajectoryFileInNed) {
  const std::string dir = planned("px4"), out = dir + "/setpoints.csv";
  const CommandResult r = run_amflat("export " + dir + " --format px4 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<TrajectorySample> rows = file_rows(dir);
  const CsvTable sp = read_csv(out), joints = read_csv(dir + "/setpoints_joints.csv");
  ASSERT_EQ(sp.rows.size(), rows.size());
  ASSERT_EQ(joints.rows.size(), rows.size());
  EXPECT_EQ(sp.header.front(), "timestamp");
  const std::vector<double> knot_times = knots(dir);
  double jerk_mismatch = 0.0, jerk_max = 0.0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TrajectorySample& f = rows[i];
    const std::string at = "row " + std::to_string(i);
    EXPECT_EQ(sp.rows[i][sp.column("t")], f.t) << at;
    EXPECT_EQ(sp.rows[i][sp.column("timestamp")], std::round(f.t * 1e6)) << at;
    if (i > 0) {
      EXPECT_GT(sp.rows[i][sp.column("timestamp")], sp.rows[i - 1][sp.column("timestamp")]) << at;
    }
    expect_near(enu_of(sp, i, "position"), f.p_WB, 1e-12, at);
    expect_near(enu_of(sp, i, "velocity"), f.v_W, 1e-12, at);
    expect_near(enu_of(sp, i, "acceleration"), f.a_W, 1e-12, at);
    const double yaw = M_PI / 2 - sp.rows[i][sp.column("yaw")];  // NED heading back to the ENU yaw
    EXPECT_NEAR(std::remainder(yaw - f.rpy.z(), 2 * M_PI), 0.0, 1e-12) << at;
    EXPECT_NEAR(-sp.rows[i][sp.column("yawspeed")], (zyx(f.rpy) * f.w_B).z(), 1e-12) << at;
    for (int j = 0; j < kDof; ++j) {
      const std::string n = std::to_string(j + 1);
      EXPECT_NEAR(joints.rows[i][joints.column("q" + n)], f.q[j], 1e-12) << at;
      EXPECT_NEAR(joints.rows[i][joints.column("dq" + n)], f.dq[j], 1e-12) << at;
      EXPECT_NEAR(joints.rows[i][joints.column("ddq" + n)], f.ddq[j], 1e-12) << at;
    }
    if (i == 0 || i + 1 == rows.size() || knot_within(knot_times, rows[i - 1].t, rows[i + 1].t)) continue;
    // The jerk against central differences of the file's accelerations (O(dt^2) apart).
    const Eigen::Vector3d fd = (rows[i + 1].a_W - rows[i - 1].a_W) / (rows[i + 1].t - rows[i - 1].t);
    const Eigen::Vector3d jerk = enu_of(sp, i, "jerk");
    jerk_mismatch = std::max(jerk_mismatch, (jerk - fd).lpNorm<Eigen::Infinity>());
    jerk_max = std::max(jerk_max, jerk.lpNorm<Eigen::Infinity>());
  }
  EXPECT_GT(jerk_max, 0.1);
  EXPECT_LT(jerk_mismatch, 1e-3 * jerk_max);
}

Eigen::Vector3d xyz(const YAML::Node& n) { return {n["x"].as<double>(), n["y"].as<double>(), n["z"].as<double>()}; }

Eigen::VectorXd list(const YAML::Node& n) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) v[static_cast<Eigen::Index>(i)] = n[i].as<double>();
  return v;
}

double seconds(const YAML::Node& duration) {
  return duration["sec"].as<long long>() + 1e-9 * static_cast<double>(duration["nanosec"].as<long long>());
}

TEST(CliExport, RosMessagesAreTheTrajectoryFileWithRos2FieldNames) {
  const std::string dir = planned("ros"), out = dir + "/base.yaml", arm = dir + "/arm.yaml";
  const CommandResult r = run_amflat("export " + dir + " --format ros --out " + out + " --joints-out " + arm);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<TrajectorySample> rows = file_rows(dir);
  const YAML::Node base = YAML::LoadFile(out), joints = YAML::LoadFile(arm);
  for (const YAML::Node& m : {base, joints}) {
    EXPECT_EQ(m["header"]["stamp"]["sec"].as<int>(), 0);
    EXPECT_EQ(m["header"]["stamp"]["nanosec"].as<int>(), 0);
    EXPECT_EQ(m["header"]["frame_id"].as<std::string>(), "world");
    ASSERT_EQ(m["points"].size(), rows.size());
  }
  EXPECT_EQ(base["joint_names"].as<std::vector<std::string>>(), std::vector<std::string>{"base"});
  EXPECT_EQ(joints["joint_names"].as<std::vector<std::string>>(), (std::vector<std::string>{"q1", "q2"}));
  Eigen::Vector4d previous(0, 0, 0, 1);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TrajectorySample& f = rows[i];
    const std::string at = "point " + std::to_string(i);
    const YAML::Node p = base["points"][i], q = joints["points"][i];
    const YAML::Node pose = p["transforms"][0], rot = pose["rotation"];
    const Eigen::Matrix3d R = zyx(f.rpy);
    expect_near(xyz(pose["translation"]), f.p_WB, 1e-12, at);
    const Eigen::Quaterniond quat(rot["w"].as<double>(), rot["x"].as<double>(), rot["y"].as<double>(), rot["z"].as<double>());
    EXPECT_NEAR(quat.norm(), 1.0, 1e-15) << at;
    EXPECT_GT(quat.coeffs().dot(previous), 0.0) << at << ": the sign flipped";
    previous = quat.coeffs();
    EXPECT_LT((quat.toRotationMatrix() - R).lpNorm<Eigen::Infinity>(), 1e-12) << at;
    expect_near(xyz(p["velocities"][0]["linear"]), f.v_W, 1e-12, at);
    expect_near(xyz(p["velocities"][0]["angular"]), R * f.w_B, 1e-12, at);
    expect_near(xyz(p["accelerations"][0]["linear"]), f.a_W, 1e-12, at);
    expect_near(xyz(p["accelerations"][0]["angular"]), R * f.dw_B, 1e-12, at);
    EXPECT_NEAR(seconds(p["time_from_start"]), f.t, 0.5e-9) << at;
    EXPECT_NEAR(seconds(q["time_from_start"]), f.t, 0.5e-9) << at;
    expect_near(list(q["positions"]), f.q, 1e-12, at);
    expect_near(list(q["velocities"]), f.dq, 1e-12, at);
    expect_near(list(q["accelerations"]), f.ddq, 1e-12, at);
    expect_near(list(q["effort"]), f.tau_joints, 1e-12, at);
  }
  // ROS 2's tools read YAML with PyYAML (YAML 1.1): every number must be a float there too.
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3 to read the YAML with PyYAML";
  const std::string check = "/usr/bin/python3 -c \"import yaml; m = yaml.safe_load(open('" + out +
                            "')); p = m['points'][0]; v = [p['transforms'][0]['translation'][a] for a in 'xyz'] + "
                            "[p['velocities'][0]['linear'][a] for a in 'xyz']; "
                            "assert all(type(x) is float for x in v), v; print('floats', len(m['points']))\"";
  const CommandResult py = run_shell(check);
  if (py.output.find("No module named") != std::string::npos) GTEST_SKIP() << "no PyYAML: " << py.output;
  EXPECT_EQ(py.exit_code, 0) << py.output;
}

// Cubic Hermite interpolation of x with its derivative dx between two rows.
Eigen::Vector3d hermite(double t, double t0, double t1, const Eigen::Vector3d& x0, const Eigen::Vector3d& dx0,
                        const Eigen::Vector3d& x1, const Eigen::Vector3d& dx1) {
  const double h = t1 - t0, u = (t - t0) / h, u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * x0 + (u3 - 2 * u2 + u) * h * dx0 + (-2 * u3 + 3 * u2) * x1 + (u3 - u2) * h * dx1;
}

TEST(CliExport, RateResamplesTheExactTrajectory) {
  const std::string dir = planned("rate"), out = dir + "/sp.csv";
  const CommandResult r = run_amflat("export " + dir + " --format px4 --out " + out + " --rate 333");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<TrajectorySample> rows = file_rows(dir);
  const CsvTable sp = read_csv(out);
  const double T = rows.back().t;
  ASSERT_EQ(sp.rows.size(), static_cast<std::size_t>(std::floor(T * 333)) + 2);  // the end added
  const std::vector<double> knot_times = knots(dir);
  ASSERT_GT(knot_times.size(), 2u);
  double worst_p = 0.0, worst_v = 0.0;
  std::size_t k = 0, compared = 0;
  for (std::size_t i = 0; i < sp.rows.size(); ++i) {
    const double t = sp.rows[i][sp.column("t")];
    EXPECT_EQ(t, i + 1 == sp.rows.size() ? T : static_cast<double>(i) / 333) << i;
    while (k + 2 < rows.size() && rows[k + 1].t < t) ++k;
    const TrajectorySample &a = rows[k], &b = rows[k + 1];
    if (knot_within(knot_times, a.t, b.t)) continue;
    ++compared;
    const Eigen::Vector3d p = hermite(t, a.t, b.t, a.p_WB, a.v_W, b.p_WB, b.v_W);
    const Eigen::Vector3d v = hermite(t, a.t, b.t, a.v_W, a.a_W, b.v_W, b.a_W);
    worst_p = std::max(worst_p, (enu_of(sp, i, "position") - p).lpNorm<Eigen::Infinity>());
    worst_v = std::max(worst_v, (enu_of(sp, i, "velocity") - v).lpNorm<Eigen::Infinity>());
  }
  EXPECT_GT(compared, sp.rows.size() - 4);
  EXPECT_LT(worst_p, 1e-9);
  EXPECT_LT(worst_v, 1e-8);
  expect_near(enu_of(sp, 0, "position"), rows.front().p_WB, 1e-12, "first");
  expect_near(enu_of(sp, sp.rows.size() - 1, "position"), rows.back().p_WB, 1e-12, "last");
}

// Exit 2, the message naming `named`, and neither file (nor a temporary one) left.
void expect_refused(const std::string& args, const std::string& named, const std::vector<std::string>& files) {
  const CommandResult r = run_amflat("export " + args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(named), std::string::npos) << args << "\n" << r.output;
  for (const std::string& file : files) {
    EXPECT_FALSE(fs::exists(file)) << args << ": " << file;
    EXPECT_EQ(temporary_files_of(file), "") << args;
  }
}

TEST(CliExport, BadInputExitsTwoAndWritesNothing) {
  const std::string dir = planned("bad"), out = dir + "/x.csv";
  const std::vector<std::string> files = {out, dir + "/x_joints.csv"};
  expect_refused(temp("export_nowhere") + " --format px4 --out " + out, "export_nowhere: no such folder", files);
  expect_refused(dir + " --format mavlink --out " + out, "--format", files);
  for (const std::string rate : {"0", "-5", "nan", "inf", "1e9", "abc"})
    expect_refused(dir + " --format px4 --out " + out + " --rate " + rate,
                   "--rate: must be a finite number in (0, 10000] Hz, got '" + rate + "'", files);
  expect_refused(dir + " --format px4 --out " + dir, dir + ": ", {dir + "_joints"});  // a folder
  expect_refused(dir + " --format ros --out " + dir + "/missing/x.yaml", dir + "/missing/x.yaml",
                 {dir + "/missing/x.yaml", dir + "/missing/x_joints.yaml"});
  expect_refused(dir + " --format px4 --out " + out + " --joints-out " + out, "the same file as --out", files);
  const std::string trajectory = read_text(dir + "/trajectory.csv");
  expect_refused(dir + " --format px4 --out " + out + " --joints-out " + dir + "/trajectory.csv",
                 dir + "/trajectory.csv: the plan's own trajectory.csv", files);
  EXPECT_EQ(read_text(dir + "/trajectory.csv"), trajectory);
  const std::string copy = dir + "_copy";
  fs::remove_all(copy);
  fs::copy(dir, copy, fs::copy_options::recursive);
  write_text(copy + "/polynomials.json", "{\"schema\": \"amflat.polynomials\"}");
  expect_refused(copy + " --format px4 --out " + out, copy + "/polynomials.json: version", files);
  fs::remove(copy + "/trajectory.csv");
  expect_refused(copy + " --format px4 --out " + out, copy + "/trajectory.csv: missing", files);
  fs::remove(copy + "/report.json");
  expect_refused(copy + " --format px4 --out " + out, copy + "/report.json: missing", files);
  fs::remove_all(copy);
}

TEST(CliExport, FilesOfAnotherSceneAreRefused) {
  const std::string dir = planned("scene"), out = dir + "/x.csv";
  const std::string heavier = variant("export_heavier.yaml", "mass: 2.7", "mass: 2.8");
  expect_refused(dir + " --format px4 --out " + out + " --scene " + heavier,
                 "trajectory.csv: row 1 (t = 0 s): the base position differs", {out, dir + "/x_joints.csv"});
  EXPECT_EQ(run_amflat("export " + dir + " --format px4 --out " + out + " --scene " + scene("paper_delivery.yaml")).exit_code, 0);
}

}  // namespace
}  // namespace amflat
