// The one named limit set (LimitSet): its NLP rows and their Jacobians against central finite
// differences through the flatness map, each row against the named limit it stands for, the
// total tilt (not per-axis roll and pitch) in the set and in the trajectory audit, the rotor
// fields' bad input in scene files, the names of every limit, the reserves, and the per-rotor
// thrusts of a symmetric hexacopter's hover.
#include "amflat/limits/limit_set.hpp"

#include "amflat/flatness/flatness_map.hpp"
#include "amflat/model/hover.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rotor_actuation.hpp"
#include "amflat/scene/rotor_layout.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/verification/trajectory_audit.hpp"
#include "flat_polynomials.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace amflat {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kSource = "hex.yaml";

// ------------------------------------------------------------------ the scenes

std::string number(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

// One rotor as a flow map on its own line (so that each rotor's errors have their own line).
std::string rotor_line(double x, double y, const std::string& spin, const std::string& thrust = "[0, 15]",
                       const std::string& c = "0.016") {
  return "    - {xyz: [" + number(x) + ", " + number(y) + ", 0.02], spin: " + spin + ", thrust: " + thrust +
         ", torque_coefficient: " + c + "}\n";
}

// A 680 mm-class hexacopter: arms of 0.34 m every 60 degrees from +x_B, spins alternating
// (ccw first), each rotor [0, 15] N, drag torque 0.016 m.
std::vector<std::string> hex_rotor_lines() {
  std::vector<std::string> lines;
  for (int i = 0; i < 6; ++i) {
    const double a = i * kPi / 3.0;
    lines.push_back(rotor_line(0.34 * std::cos(a), 0.34 * std::sin(a), i % 2 == 0 ? "ccw" : "cw"));
  }
  return lines;
}

// Every optional limit given: the thrust and torque boxes, speed, body rates, ddq per joint.
const std::string kAllLimits = R"(  limits:
    thrust: [2.0, 80.0]
    tilt_max: 0.6
    base_torque: [4.0, 4.0, 2.0]
    speed_max: 4.0
    body_rate_max: [3.0, 1.5]
)";
// With rotors, the boxes left out (the rotors bound the wrench).
const std::string kNoBoxes = R"(  limits:
    tilt_max: 0.6
    speed_max: 4.0
    body_rate_max: [3.0, 1.5]
)";

// A k = 2 aerial manipulator: 3.0 kg base and two 0.25 kg links (3.5 kg overall), no obstacles.
std::string scene_yaml(const std::vector<std::string>& rotors, const std::string& limits = kAllLimits) {
  std::string yaml = R"(name: hex_limits
gravity: 9.81
robot:
  base:
    mass: 3.0
    inertia: [0.05, 0.05, 0.09]
    collision: {type: cylinder, radius: 0.3, length: 0.1}
)";
  if (!rotors.empty()) {
    yaml += "  rotors:\n";
    for (const std::string& r : rotors) yaml += r;
  }
  yaml += limits;
  yaml += R"(  arm:
    mount: {xyz: [0, 0, -0.05], rpy: [1.5707963, 0, 0]}
    links:
      - dh: {a: 0.25}
        mass: 0.25
        com: [-0.125, 0, 0]
        inertia: [1.0e-4, 1.3e-3, 1.3e-3]
        radius: 0.02
        limits: {q: [-2.8, 2.8], dq: 4.0, tau: 6.0, ddq: 20.0}
      - dh: {a: 0.2}
        mass: 0.25
        com: [-0.1, 0, 0]
        inertia: [1.0e-4, 8.5e-4, 8.5e-4]
        radius: 0.02
        limits: {q: [-2.5, 2.5], dq: 4.5, tau: 5.0, ddq: 25.0}
  payload: {offset: [0, 0, 0]}
world:
  bounds: {min: [-5, -5, 0], max: [5, 5, 4]}
task:
  payload: 0.0
  start: {xyz: [0, 0, 1], yaw: 0.0, q: [-1.2, 0.6]}
  goal: {xyz: [3, 3, 1.2], yaw: 1.0, q: [-1.2, 0.6]}
)";
  return yaml;
}

Scene hex_scene(const std::string& limits = kAllLimits) { return parse_scene(scene_yaml(hex_rotor_lines(), limits), kSource); }
Scene shipped(const std::string& name) { return load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name); }

int index_of(const LimitSet& set, LimitKind kind, int i = 0) {
  const int at = set.find({kind, i});
  EXPECT_GE(at, 0) << to_string(LimitId{kind, i}) << " missing";
  return at;
}

const Limit& limit_of(const LimitSet& set, LimitKind kind, int i = 0) {
  const int at = set.find({kind, i});
  if (at < 0) throw std::runtime_error("no limit " + to_string(LimitId{kind, i}));
  return set.limits()[static_cast<std::size_t>(at)];
}

std::vector<std::string> names_of(const LimitSet& set) {
  std::vector<std::string> n;
  for (const Limit& l : set.limits()) n.push_back(l.name);
  return n;
}

bool contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// ------------------------------------------------- 1. rows, their Jacobians and their meaning

// The rows' values alone at sigma (the Jacobian of the map is not needed for them).
bool rows_at(const LimitSet& set, const Model& model, const FlatOutputs& sigma, Eigen::VectorXd& g) {
  FlatnessJacobian plain;
  plain.value = flatness_map(model, sigma);
  return set.row_values(plain, g, nullptr);
}

FlatOutputs perturbed(const FlatOutputs& sigma, int column, double delta, int k) {
  FlatOutputs f = sigma;
  if (column < 15) f.c[column / 3][column % 3] += delta;
  else if (column < 18) f.yaw[column - 15] += delta;
  else f.eta[(column - 18) / k][(column - 18) % k] += delta;
  return f;
}

// The random flat outputs: gentle ones (scale 0.5, the wrench inside the rotors' polytope) and
// wild ones (scale 6, large torques outside it), all off the singular set.
std::vector<FlatOutputs> random_flat_outputs(const Model& model, int k, int count) {
  testing::RandomRobots random(4242);
  std::vector<FlatOutputs> out;
  for (int attempt = 0; static_cast<int>(out.size()) < count && attempt < 20 * count; ++attempt) {
    const double scale = out.size() % 2 == 0 ? 0.5 : 6.0;
    const FlatOutputs f = testing::random_flat_trajectory(random, k, scale).at(random.uniform(0.0, 1.0));
    const FlatnessMap m = flatness_map(model, f);
    // Well off the singular set, so that +-1e-6 steps stay on one smooth branch.
    if (m.singularity != Singularity::None || m.margins.roll < 0.2 || m.margins.pitch < 0.2 || m.thrust < 5.0)
      continue;
    out.push_back(f);
  }
  EXPECT_EQ(static_cast<int>(out.size()), count);
  return out;
}

// Guards against a wrong chain rule in any row (tilt through roll and pitch, the squared speed
// and roll-pitch rate, the facets through thrust and torques) or a joint row pointing at the
// wrong flat-output column: the exact Jacobian must equal central differences of the values.
TEST(LimitSetRows, JacobianMatchesCentralFiniteDifferencesOverEveryFlatOutput) {
  const Scene scene = hex_scene();
  const LimitSet set(scene);
  Model model = make_model(scene);
  const int k = scene.robot.dof();
  ASSERT_EQ(k, 2);
  const int n = flat_output_count(k);
  const double h = 1e-6;
  double worst = 0.0, largest = 0.0;
  int samples = 0;
  for (const FlatOutputs& sigma : random_flat_outputs(model, k, 8)) {
    const FlatnessJacobian with = flatness_map_with_jacobian(model, sigma);
    Eigen::VectorXd g;
    Eigen::MatrixXd J;
    ASSERT_TRUE(set.row_values(with, g, &J));
    largest = std::max(largest, J.cwiseAbs().maxCoeff());
    ++samples;
    ASSERT_EQ(J.rows(), set.rows());
    ASSERT_EQ(J.cols(), n);
    Eigen::VectorXd plus, minus, plain;
    ASSERT_TRUE(rows_at(set, model, sigma, plain));
    EXPECT_LT((plain - g).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, g.cwiseAbs().maxCoeff()));
    for (int column = 0; column < n; ++column) {
      ASSERT_TRUE(rows_at(set, model, perturbed(sigma, column, h, k), plus));
      ASSERT_TRUE(rows_at(set, model, perturbed(sigma, column, -h, k), minus));
      const Eigen::VectorXd fd = (plus - minus) / (2.0 * h);
      for (int r = 0; r < set.rows(); ++r) {
        const double tolerance = 1e-6 * std::max(1.0, std::abs(fd[r]));
        EXPECT_NEAR(J(r, column), fd[r], tolerance) << "row " << r << " column " << column;
        worst = std::max(worst, std::abs(J(r, column) - fd[r]) / std::max(1.0, std::abs(fd[r])));
      }
    }
  }
  EXPECT_EQ(samples, 8);
  EXPECT_GT(largest, 1.0);  // not a vacuous comparison of zeros
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst);
  RecordProperty("worst_relative_jacobian_error", text);
  std::snprintf(text, sizeof text, "%.3g", largest);
  RecordProperty("largest_jacobian_entry", text);
  RecordProperty("samples", samples);
}

// Guards against rows that drift from the named limits they stand for (a row bounding roll
// instead of the total tilt, |v| instead of |v|^2, a facet set that disagrees with the
// allocation the rotor limits report, bounds that are not the reserved ones).
TEST(LimitSetRows, EachRowIsTheNamedLimitItStandsFor) {
  const Scene scene = hex_scene();
  const LimitSet set(scene);
  Model model = make_model(scene);
  const int k = scene.robot.dof();
  ASSERT_TRUE(set.reserved_rotors().has_value());
  const RotorActuation& rotors = *set.reserved_rotors();
  const WrenchPolytope& p = rotors.polytope();
  const int facets = static_cast<int>(p.h.size());
  ASSERT_GT(facets, 0);
  // thrust, facets, tilt, roll-pitch rate, yaw rate, speed, tau_x..z, tau1..2, q1..2, dq1..2,
  // ddq1..2, x..z.
  ASSERT_EQ(set.rows(), 1 + facets + 4 + 3 + 4 * k + 3);
  const double inf = std::numeric_limits<double>::infinity();
  auto bound = [&](LimitKind kind, int i = 0) { return limit_of(set, kind, i).bound; };

  // The bounds of the rows, in their order, at the reserved bounds of the limits.
  int r = 0;
  EXPECT_EQ(set.row_lower()[r], bound(LimitKind::ThrustMin));
  EXPECT_EQ(set.row_upper()[r], bound(LimitKind::ThrustMax));
  for (int j = 0; j < facets; ++j) {
    EXPECT_EQ(set.row_lower()[1 + j], -inf);
    EXPECT_EQ(set.row_upper()[1 + j], p.h[j]);
  }
  r = 1 + facets;
  const int tilt_row = r, rate_row = r + 1, yaw_row = r + 2, speed_row = r + 3, torque_row = r + 4,
            joint_torque_row = r + 7, joint_row = joint_torque_row + k, joint_rate_row = joint_row + k,
            joint_acc_row = joint_rate_row + k, position_row = joint_acc_row + k;
  EXPECT_DOUBLE_EQ(set.row_lower()[tilt_row], std::cos(0.95 * 0.6));
  EXPECT_EQ(set.row_upper()[tilt_row], inf);
  EXPECT_DOUBLE_EQ(set.row_upper()[rate_row], 9.0);
  EXPECT_EQ(set.row_lower()[rate_row], -inf);
  EXPECT_EQ(set.row_lower()[yaw_row], -1.5);
  EXPECT_EQ(set.row_upper()[yaw_row], 1.5);
  EXPECT_DOUBLE_EQ(set.row_upper()[speed_row], 16.0);
  for (int a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(set.row_upper()[torque_row + a], bound(LimitKind::BaseTorque, a));
    EXPECT_DOUBLE_EQ(set.row_lower()[torque_row + a], -bound(LimitKind::BaseTorque, a));
    EXPECT_EQ(set.row_lower()[position_row + a], scene.world.bounds_min[a]);
    EXPECT_EQ(set.row_upper()[position_row + a], scene.world.bounds_max[a]);
  }
  for (int j = 0; j < k; ++j) {
    EXPECT_DOUBLE_EQ(set.row_upper()[joint_torque_row + j], bound(LimitKind::JointTorque, j));
    EXPECT_EQ(set.row_lower()[joint_row + j], scene.robot.arm.links[j].limits.q_min);
    EXPECT_EQ(set.row_upper()[joint_row + j], scene.robot.arm.links[j].limits.q_max);
    EXPECT_DOUBLE_EQ(set.row_upper()[joint_rate_row + j], bound(LimitKind::JointRate, j));
    EXPECT_EQ(set.row_upper()[joint_acc_row + j], scene.robot.arm.links[j].limits.ddq_max);
    EXPECT_EQ(set.row_lower()[joint_acc_row + j], -scene.robot.arm.links[j].limits.ddq_max);
  }

  int inside = 0, outside = 0;
  for (const FlatOutputs& sigma : random_flat_outputs(model, k, 12)) {
    const FlatnessMap m = flatness_map(model, sigma);
    Eigen::VectorXd g, v;
    ASSERT_TRUE(rows_at(set, model, sigma, g));
    set.evaluate(limit_sample(m), true, v);
    auto value = [&](LimitKind kind, int i = 0) { return v[index_of(set, kind, i)]; };
    EXPECT_EQ(g[0], value(LimitKind::ThrustMin));
    EXPECT_NEAR(g[tilt_row], std::cos(value(LimitKind::Tilt)), 1e-12);
    EXPECT_NEAR(g[tilt_row], m.R_WB(2, 2), 1e-12);  // z_B . e_z: the total tilt
    const double rate = value(LimitKind::BodyRateRollPitch);
    EXPECT_NEAR(g[rate_row], rate * rate, 1e-12 * std::max(1.0, rate * rate));
    EXPECT_EQ(g[yaw_row], value(LimitKind::BodyRateYaw));
    const double speed = value(LimitKind::Speed);
    EXPECT_NEAR(g[speed_row], speed * speed, 1e-12 * std::max(1.0, speed * speed));
    EXPECT_NEAR(speed, m.v_W.norm(), 1e-15 * std::max(1.0, speed));
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(g[torque_row + a], value(LimitKind::BaseTorque, a));
      EXPECT_EQ(g[position_row + a], value(LimitKind::PositionMin, a));
    }
    for (int j = 0; j < k; ++j) {
      EXPECT_EQ(g[joint_torque_row + j], value(LimitKind::JointTorque, j));
      EXPECT_EQ(g[joint_row + j], value(LimitKind::JointMax, j));
      EXPECT_EQ(g[joint_rate_row + j], value(LimitKind::JointRate, j));
      EXPECT_EQ(g[joint_acc_row + j], value(LimitKind::JointAcceleration, j));
    }

    // The facet rows are H w and keep within h exactly when the reserved allocation fits.
    const Eigen::Vector4d w(m.thrust, m.tau_B[0], m.tau_B[1], m.tau_B[2]);
    const Eigen::VectorXd facet_rows = g.segment(1, facets);
    EXPECT_LT((facet_rows - p.H * w).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, w.norm()));
    const double excess = (facet_rows - p.h).maxCoeff();
    if (std::abs(excess) < 1e-9) continue;  // on a facet to rounding: either answer is right
    const RotorActuation::Allocation allocation = rotors.allocate(w);
    EXPECT_EQ(excess <= 0.0, allocation.within_ranges) << "facet excess " << excess;
    // ... and so do the rotor limits the set reports.
    bool rotors_within = true;
    for (int i = 0; i < rotors.rotors(); ++i) {
      const double f = value(LimitKind::RotorMin, i);
      EXPECT_EQ(f, value(LimitKind::RotorMax, i));
      EXPECT_EQ(f, allocation.f[i]);
      rotors_within = rotors_within && set.margin(index_of(set, LimitKind::RotorMin, i), f, true) >= -1e-9 &&
                      set.margin(index_of(set, LimitKind::RotorMax, i), f, true) >= -1e-9;
    }
    EXPECT_EQ(excess <= 0.0, rotors_within) << "facet excess " << excess;
    if (excess <= 0.0) {
      EXPECT_LT((rotors.A() * allocation.f - w).norm(), 1e-9 * std::max(1.0, w.norm()));
      ++inside;
    } else {
      ++outside;
    }
  }
  // Both sides of the polytope were exercised.
  RecordProperty("inside", inside);
  RecordProperty("outside", outside);
  EXPECT_GE(inside, 1);
  EXPECT_GE(outside, 1);
}

// ---------------------------------------------------------------------- 2. total tilt

// roll = pitch = 0.5 rad, each below tilt_max = 0.6, tilt acos(cos^2 0.5) = 0.6923 above it.
constexpr double kRoll = 0.5, kPitch = 0.5;

// Guards against a per-axis tilt check (|roll| <= tilt_max and |pitch| <= tilt_max), which
// passes this attitude: the scene's tilt_max is the angle between z_B and the vertical.
TEST(LimitSetTilt, TotalTiltBeyondTheLimitIsViolatedWithRollAndPitchEachWithin) {
  const Scene scene = hex_scene();
  const LimitSet set(scene);
  const double tilt_max = scene.robot.limits.tilt_max;
  const double total = std::acos(std::cos(kRoll) * std::cos(kPitch));
  ASSERT_LT(kRoll, tilt_max);
  ASSERT_LT(kPitch, tilt_max);
  ASSERT_GT(total, tilt_max);
  const int tilt = index_of(set, LimitKind::Tilt);

  const Model model = make_model(scene);
  const ControlInput u = static_hover_input(model, scene.task.start.q);
  TrajectorySample t;
  t.rpy = Eigen::Vector3d(kRoll, kPitch, 0.3);
  t.p_WB = scene.task.start.xyz_W;
  t.q = scene.task.start.q;
  t.dq = t.ddq = Eigen::VectorXd::Zero(2);
  t.thrust = u.thrust;
  t.tau_B = u.tau_B;
  t.tau_joints = u.tau_joints;
  const LimitSample s = limit_sample(t);
  EXPECT_NEAR(s.cos_tilt, std::cos(kRoll) * std::cos(kPitch), 1e-15);
  Eigen::VectorXd values;
  set.evaluate(s, false, values);
  EXPECT_NEAR(values[tilt], total, 1e-12);
  EXPECT_NEAR(set.margin(tilt, values[tilt], false), tilt_max - total, 1e-12);
  for (bool reserved : {false, true}) {
    const std::vector<int> v = set.violated(s, reserved);
    EXPECT_NE(std::find(v.begin(), v.end(), tilt), v.end()) << "reserved " << reserved;
    // Nothing else: the hover's wrench and joints are well within.
    EXPECT_EQ(v.size(), 1u) << "reserved " << reserved;
  }
  // A LimitSample given the same cos(tilt) directly.
  LimitSample direct = hover_sample(u, t.p_WB, t.q);
  direct.cos_tilt = std::cos(kRoll) * std::cos(kPitch);
  EXPECT_EQ(set.violated(direct, false), std::vector<int>{tilt});

  // Roll = pitch = 0.41: total 0.5737 rad, within 0.6 but beyond the reserved 0.95 x 0.6 = 0.57.
  t.rpy = Eigen::Vector3d(0.41, 0.41, 0.3);
  const double within = std::acos(std::cos(0.41) * std::cos(0.41));
  ASSERT_LT(within, tilt_max);
  ASSERT_GT(within, 0.95 * tilt_max);
  set.evaluate(limit_sample(t), false, values);
  EXPECT_NEAR(values[tilt], within, 1e-12);
  EXPECT_TRUE(set.violated(limit_sample(t), false).empty());
  EXPECT_EQ(set.violated(limit_sample(t), true), std::vector<int>{tilt});
  // Pure pitch of 0.59: within, like a per-axis check would say.
  t.rpy = Eigen::Vector3d(0.0, 0.59, 0.0);
  EXPECT_TRUE(set.violated(limit_sample(t), false).empty());
  t.rpy = Eigen::Vector3d(0.0, -0.61, 0.0);
  EXPECT_EQ(set.violated(limit_sample(t), false), std::vector<int>{tilt});
}

// The same for the other norms: guards against per-axis checks of the roll-pitch body rate
// (|(w_x, w_y)|) and of the speed (|v_W|), and against a signed (not magnitude) check of the
// yaw rate and of ddq.
TEST(LimitSetTilt, RollPitchRateAndSpeedAreNormsYawRateAndDdqMagnitudes) {
  const Scene scene = hex_scene();
  const LimitSet set(scene);
  const Model model = make_model(scene);
  const LimitSample hover = hover_sample(static_hover_input(model, scene.task.start.q), scene.task.start.xyz_W,
                                         scene.task.start.q);
  ASSERT_TRUE(set.violated(hover, false).empty());
  auto only = [&](const LimitSample& s, LimitKind kind, int i = 0) {
    EXPECT_EQ(set.violated(s, false), std::vector<int>{index_of(set, kind, i)}) << to_string(LimitId{kind, i});
  };
  LimitSample s = hover;
  s.w_B = Eigen::Vector3d(2.5, -2.5, 0.0);  // each below 3 rad/s, |(w_x, w_y)| = 3.54
  only(s, LimitKind::BodyRateRollPitch);
  Eigen::VectorXd values;
  set.evaluate(s, false, values);
  EXPECT_NEAR(values[index_of(set, LimitKind::BodyRateRollPitch)], 2.5 * std::sqrt(2.0), 1e-12);
  s.w_B = Eigen::Vector3d(2.1, 2.1, 0.0);  // |(w_x, w_y)| = 2.97
  EXPECT_TRUE(set.violated(s, false).empty());
  s.w_B = Eigen::Vector3d(0.0, 0.0, -1.6);
  only(s, LimitKind::BodyRateYaw);
  s = hover;
  s.v_W = Eigen::Vector3d(3.0, 0.0, -3.0);  // each below 4 m/s, |v| = 4.24
  only(s, LimitKind::Speed);
  s.v_W = Eigen::Vector3d(2.3, 2.3, 2.3);  // |v| = 3.98
  EXPECT_TRUE(set.violated(s, false).empty());
  s = hover;
  s.ddq = Eigen::Vector2d(0.0, -25.5);
  only(s, LimitKind::JointAcceleration, 1);
}

// One second of constant hover inputs at the attitude rpy, every 10 ms (only the limits'
// fields matter: the audit's dynamics consistency is not asserted here).
std::vector<TrajectorySample> held_attitude(const Scene& scene, const Eigen::Vector3d& rpy) {
  const Model model = make_model(scene);
  const ControlInput u = static_hover_input(model, scene.task.start.q);
  std::vector<TrajectorySample> samples(101);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    TrajectorySample& s = samples[i];
    s.t = 0.01 * static_cast<double>(i);
    s.p_WB = scene.task.start.xyz_W;
    s.rpy = rpy;
    s.q = scene.task.start.q;
    s.dq = s.ddq = Eigen::VectorXd::Zero(model.dof());
    s.thrust = u.thrust;
    s.tau_B = u.tau_B;
    s.tau_joints = u.tau_joints;
  }
  return samples;
}

const ConstraintMargin& constraint(const TrajectoryAudit& audit, const std::string& name) {
  for (const ConstraintMargin& c : audit.constraints)
    if (c.name == name) return c;
  throw std::runtime_error("no constraint " + name);
}

// Guards against the audit judging roll and pitch separately (or reading tilt from one axis):
// `amflat verify` must reject this trajectory, and only for its tilt.
TEST(LimitSetTilt, AuditReportsTheTotalTiltViolation) {
  for (const Scene& scene : {hex_scene(), shipped("paper_delivery.yaml")}) {
    SCOPED_TRACE(scene.name);
    const double tilt_max = scene.robot.limits.tilt_max;
    ASSERT_DOUBLE_EQ(tilt_max, 0.6);
    const double total = std::acos(std::cos(kRoll) * std::cos(kPitch));

    const TrajectoryAudit level = audit_trajectory(scene, held_attitude(scene, Eigen::Vector3d(0, 0, 0.3)));
    EXPECT_TRUE(level.within_limits);  // the control: level, the same inputs pass
    EXPECT_NEAR(constraint(level, "tilt").worst, 0.0, 1e-7);

    const TrajectoryAudit audit = audit_trajectory(scene, held_attitude(scene, Eigen::Vector3d(kRoll, kPitch, 0.3)));
    const ConstraintMargin& c = constraint(audit, "tilt");
    EXPECT_EQ(c.unit, "rad");
    EXPECT_NEAR(c.worst, total, 1e-12);
    EXPECT_DOUBLE_EQ(c.limit, tilt_max);
    EXPECT_NEAR(c.margin, tilt_max - total, 1e-12);
    EXPECT_LT(c.margin, 0.0);
    EXPECT_FALSE(audit.within_limits);
    EXPECT_DOUBLE_EQ(audit.max_abs_roll, kRoll);
    EXPECT_DOUBLE_EQ(audit.max_abs_pitch, kPitch);
    // Only the tilt fails.
    for (const ConstraintMargin& m : audit.constraints) {
      if (m.name == "tilt") continue;
      EXPECT_GE(m.margin, 0.0) << m.name;
    }
    EXPECT_TRUE(std::any_of(audit.findings.begin(), audit.findings.end(), [](const std::string& f) {
      return f.find("tilt") != std::string::npos && f.find("above its maximum") != std::string::npos;
    }));
  }
}

// ----------------------------------------------------------- 3. rotor fields in scene files

struct Position {
  int line = 0;
  int column = 0;
};

Position position_of(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << "no '" << needle << "'";
  if (at == std::string::npos) return {};
  EXPECT_EQ(text.find(needle, at + 1), std::string::npos) << "'" << needle << "' is not unique";
  const std::size_t newline = at == 0 ? std::string::npos : text.rfind('\n', at - 1);
  const std::size_t line_start = newline == std::string::npos ? 0 : newline + 1;
  Position p;
  p.line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  p.column = 1 + static_cast<int>(at - line_start);
  return p;
}

// parse_scene(yaml) must throw a SceneError whose what() starts with "hex.yaml:LINE" (the line
// of `at`), names `field` and contains `words`.
void expect_rotor_error(const std::string& yaml, const std::string& at, const std::string& field,
                        std::initializer_list<std::string> words) {
  const Position where = position_of(yaml, at);
  try {
    parse_scene(yaml, kSource);
    ADD_FAILURE() << "no error; expected " << field;
  } catch (const SceneError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.file(), kSource);
    EXPECT_EQ(e.line(), where.line) << message;
    EXPECT_EQ(message.rfind(kSource + ":" + std::to_string(where.line) + ":", 0), 0u) << message;
    EXPECT_EQ(e.field(), field) << message;
    EXPECT_NE(message.find(": " + field + ": "), std::string::npos) << message;
    for (const std::string& w : words) EXPECT_NE(message.find(w), std::string::npos) << "no '" << w << "' in " << message;
  }
}

// Guards against rotor data the actuation model cannot use (non-finite or empty ranges,
// unknown spins, rank-deficient layouts) getting past the loader, or being reported without
// the file, line and field that hold it.
TEST(LimitSetScene, BadRotorFieldsAreNamedWithTheirLine) {
  const std::vector<std::string> hex = hex_rotor_lines();
  auto with_rotor2 = [&](const std::string& line) {
    std::vector<std::string> r = hex;
    r[2] = line;
    return scene_yaml(r);
  };
  const double x2 = 0.34 * std::cos(2 * kPi / 3), y2 = 0.34 * std::sin(2 * kPi / 3);
  ASSERT_NO_THROW(parse_scene(scene_yaml(hex), kSource));

  {
    const std::string yaml = with_rotor2(rotor_line(x2, y2, "ccw", "[.nan, 15]"));
    expect_rotor_error(yaml, ".nan", "robot.rotors[2].thrust[0]", {"must be a finite number"});
  }
  {
    const std::string yaml = with_rotor2(rotor_line(x2, y2, "ccw", "[5, 5]"));
    expect_rotor_error(yaml, "[5, 5]", "robot.rotors[2].thrust", {"minimum thrust must be < maximum thrust", "[5, 5]"});
  }
  {
    const std::string yaml = with_rotor2(rotor_line(x2, y2, "ccw", "[-1, 15]"));
    expect_rotor_error(yaml, "[-1, 15]", "robot.rotors[2].thrust", {"minimum thrust must be >= 0", "[-1, 15]"});
  }
  {
    std::string line = rotor_line(x2, y2, "ccw");
    line.erase(line.find(" spin: ccw,"), std::string(" spin: ccw,").size());
    const std::string yaml = with_rotor2(line);
    expect_rotor_error(yaml, line.substr(4), "robot.rotors[2].spin", {"required field is missing"});
  }
  {
    const std::string yaml = with_rotor2(rotor_line(x2, y2, "up"));
    expect_rotor_error(yaml, "spin: up", "robot.rotors[2].spin", {"expected 'cw' or 'ccw', got 'up'"});
  }
  {
    // Rotor 4 (index 3) at rotor 2's centre (index 1).
    std::vector<std::string> r = hex;
    const double x1 = 0.34 * std::cos(kPi / 3), y1 = 0.34 * std::sin(kPi / 3);
    r[3] = rotor_line(x1, y1, "ccw", "[0, 14]");
    const std::string yaml = scene_yaml(r);
    expect_rotor_error(yaml, "[0, 14]", "robot.rotors[3].xyz", {"the same position as robot.rotors[1]"});
  }
  const std::string first_rotor = hex[0].substr(4);  // "{xyz: ..." of the list's first item
  {
    const std::string yaml = scene_yaml({hex[0], hex[1], hex[2]});
    expect_rotor_error(yaml, first_rotor, "robot.rotors", {"has 3 rotors", "at least 4"});
  }
  {
    // Six rotors on the x axis: no roll torque.
    std::vector<std::string> r;
    for (int i = 0; i < 6; ++i) r.push_back(rotor_line(-0.5 + 0.2 * i, 0.0, i % 2 == 0 ? "ccw" : "cw"));
    const std::string yaml = scene_yaml(r);
    expect_rotor_error(yaml, r[0].substr(4), "robot.rotors", {"rank 3 < 4", "collinear"});
  }
  {
    // All spinning the same way: the drag torque row is c times the thrust row.
    std::vector<std::string> r;
    for (int i = 0; i < 6; ++i) r.push_back(rotor_line(0.34 * std::cos(i * kPi / 3), 0.34 * std::sin(i * kPi / 3), "cw"));
    const std::string yaml = scene_yaml(r);
    expect_rotor_error(yaml, r[0].substr(4), "robot.rotors", {"rank 3 < 4", "all spin the same way"});
  }
  {
    // c = 0: no yaw torque at all.
    std::vector<std::string> r;
    for (int i = 0; i < 6; ++i)
      r.push_back(rotor_line(0.34 * std::cos(i * kPi / 3), 0.34 * std::sin(i * kPi / 3), i % 2 ? "cw" : "ccw",
                             "[0, 15]", "0"));
    const std::string yaml = scene_yaml(r);
    expect_rotor_error(yaml, r[0].substr(4), "robot.rotors", {"rank 3 < 4"});
  }
}

// Guards against the thrust and torque boxes being required with rotors, or being filled with
// anything but the rotors' extents when left out.
TEST(LimitSetScene, RotorsWithoutBoxesLoadAndTheBoxesAreTheRotorsExtents) {
  const Scene scene = hex_scene(kNoBoxes);
  const ActuatorLimits& a = scene.robot.limits;
  EXPECT_FALSE(a.thrust_given);
  EXPECT_FALSE(a.base_torque_given);
  EXPECT_DOUBLE_EQ(a.thrust_min, 0.0);   // 6 x 0 N
  EXPECT_DOUBLE_EQ(a.thrust_max, 90.0);  // 6 x 15 N
  // tau_x: the two rotors at y = +0.34 sin 60; tau_y: the three at x < 0; tau_z: three of a spin.
  EXPECT_NEAR(a.base_torque_max[0], 2 * 0.34 * std::sin(kPi / 3) * 15.0, 1e-12);
  EXPECT_NEAR(a.base_torque_max[1], (0.34 + 2 * 0.17) * 15.0, 1e-12);
  EXPECT_NEAR(a.base_torque_max[2], 3 * 0.016 * 15.0, 1e-12);
  EXPECT_EQ(a.speed_max, 4.0);
  EXPECT_EQ(a.body_rate_roll_pitch_max, 3.0);
  EXPECT_EQ(a.body_rate_yaw_max, 1.5);
  ASSERT_EQ(scene.robot.rotors.size(), 6u);
  EXPECT_EQ(scene.robot.rotors[1].spin, RotorDescription::Spin::Cw);
  EXPECT_EQ(scene.robot.rotors[2].spin, RotorDescription::Spin::Ccw);
  EXPECT_EQ(scene.robot.rotors[4].thrust_max, 15.0);
  EXPECT_EQ(scene.robot.rotors[4].torque_coefficient, 0.016);
  // And the set built from it bounds the wrench by the rotors alone.
  const LimitSet set(scene);
  ASSERT_TRUE(set.rotors().has_value());
  EXPECT_NEAR(set.rotors()->thrust_min(), 0.0, 1e-12);
  EXPECT_NEAR(set.rotors()->thrust_max(), 90.0, 1e-12);
}

// ---------------------------------------------------------------------------- 4. names

// Guards against a limit missing from (or spuriously in) the set, which every stage and
// report would then miss or invent, and against a drift of the one spelling of each name.
TEST(LimitSetNames, EveryLimitOfAHexWithAnArmIsNamedInOrder) {
  const LimitSet set(hex_scene());
  const std::vector<std::string> expected = {
      "thrust_min", "thrust_max", "rotor1_min", "rotor1_max", "rotor2_min", "rotor2_max", "rotor3_min", "rotor3_max",
      "rotor4_min", "rotor4_max", "rotor5_min", "rotor5_max", "rotor6_min", "rotor6_max", "tilt", "body_rate_roll_pitch",
      "body_rate_yaw", "speed", "tau_x", "tau_y", "tau_z", "tau1", "tau2", "q1_min", "q1_max", "q2_min", "q2_max", "dq1",
      "dq2", "ddq1", "ddq2", "x_min", "x_max", "y_min", "y_max", "z_min", "z_max"};
  EXPECT_EQ(names_of(set), expected);
  EXPECT_EQ(set.dof(), 2);
  for (std::size_t i = 0; i < set.limits().size(); ++i) {
    const Limit& l = set.limits()[i];
    EXPECT_EQ(l.name, to_string(l.id));
    EXPECT_EQ(set.find(l.id), static_cast<int>(i));
  }
  EXPECT_EQ(limit_of(set, LimitKind::RotorMax, 2).label, "rotor 3 thrust");
  EXPECT_EQ(limit_of(set, LimitKind::RotorMin, 5).unit, std::string("N"));
  EXPECT_EQ(limit_of(set, LimitKind::Tilt).side, BoundSide::Upper);
  EXPECT_EQ(limit_of(set, LimitKind::BodyRateYaw).side, BoundSide::Magnitude);
  EXPECT_EQ(limit_of(set, LimitKind::RotorMin, 0).side, BoundSide::Lower);
  EXPECT_EQ(set.find({LimitKind::RotorMin, 6}), -1);
  EXPECT_EQ(set.find({LimitKind::JointAcceleration, 2}), -1);

  // audited_constraint_names: the same, then the clearances.
  std::vector<std::string> audited = expected;
  audited.insert(audited.end(), {"clearance", "self_clearance"});
  EXPECT_EQ(audited_constraint_names(hex_scene()), audited);
}

TEST(LimitSetNames, WithoutRotorsNoRotorNamesAndWithoutBoxesNoThrustOrTorqueNames) {
  const LimitSet plain(shipped("paper_delivery.yaml"));
  const std::vector<std::string> names = names_of(plain);
  EXPECT_FALSE(plain.rotors().has_value());
  EXPECT_FALSE(plain.reserved_rotors().has_value());
  for (const std::string& n : names) EXPECT_EQ(n.rfind("rotor", 0), std::string::npos) << n;
  // paper_delivery gives neither speed, body rates nor ddq.
  for (const char* n : {"speed", "body_rate_roll_pitch", "body_rate_yaw", "ddq1", "ddq2"}) EXPECT_FALSE(contains(names, n)) << n;
  for (const char* n : {"thrust_min", "thrust_max", "tilt", "tau_x", "tau_y", "tau_z", "tau1", "dq2"})
    EXPECT_TRUE(contains(names, n)) << n;

  // Without rotors, the rows have no facets: thrust, tilt, tau_x..z, 4 per joint less ddq, x..z.
  EXPECT_EQ(plain.rows(), 1 + 1 + 3 + 3 * 2 + 3);

  const Scene hex = hex_scene(kNoBoxes);
  const LimitSet boxless(hex);
  const std::vector<std::string> b = names_of(boxless);
  for (const char* n : {"thrust_min", "thrust_max", "tau_x", "tau_y", "tau_z"}) EXPECT_FALSE(contains(b, n)) << n;
  for (int i = 1; i <= 6; ++i)
    for (const char* side : {"_min", "_max"}) EXPECT_TRUE(contains(b, "rotor" + std::to_string(i) + side));
  for (const char* n : {"tilt", "body_rate_roll_pitch", "body_rate_yaw", "speed", "tau1", "tau2", "ddq1", "ddq2"})
    EXPECT_TRUE(contains(b, n)) << n;
  EXPECT_EQ(b.size(), names_of(LimitSet(hex_scene())).size() - 5);
  // Nor their rows: facets, tilt, rates, speed, 4 per joint, x..z.
  ASSERT_TRUE(boxless.reserved_rotors().has_value());
  EXPECT_EQ(boxless.rows(), boxless.reserved_rotors()->polytope().h.size() + 4 + 4 * 2 + 3);
}

TEST(LimitSetNames, ToStringOfEveryKind) {
  using K = LimitKind;
  EXPECT_EQ(to_string({K::ThrustMin, 0}), "thrust_min");
  EXPECT_EQ(to_string({K::ThrustMax, 0}), "thrust_max");
  EXPECT_EQ(to_string({K::RotorMin, 0}), "rotor1_min");
  EXPECT_EQ(to_string({K::RotorMax, 7}), "rotor8_max");
  EXPECT_EQ(to_string({K::Tilt, 0}), "tilt");
  EXPECT_EQ(to_string({K::BodyRateRollPitch, 0}), "body_rate_roll_pitch");
  EXPECT_EQ(to_string({K::BodyRateYaw, 0}), "body_rate_yaw");
  EXPECT_EQ(to_string({K::Speed, 0}), "speed");
  EXPECT_EQ(to_string({K::BaseTorque, 0}), "tau_x");
  EXPECT_EQ(to_string({K::BaseTorque, 1}), "tau_y");
  EXPECT_EQ(to_string({K::BaseTorque, 2}), "tau_z");
  EXPECT_EQ(to_string({K::JointTorque, 2}), "tau3");
  EXPECT_EQ(to_string({K::JointMin, 0}), "q1_min");
  EXPECT_EQ(to_string({K::JointMax, 7}), "q8_max");
  EXPECT_EQ(to_string({K::JointRate, 1}), "dq2");
  EXPECT_EQ(to_string({K::JointAcceleration, 3}), "ddq4");
  EXPECT_EQ(to_string({K::PositionMin, 0}), "x_min");
  EXPECT_EQ(to_string({K::PositionMax, 1}), "y_max");
  EXPECT_EQ(to_string({K::PositionMin, 2}), "z_min");
  EXPECT_EQ(to_string({K::PositionMax, 2}), "z_max");
}

// ------------------------------------------------------------------------- 5. reserves

// Guards against a reserve applied at one end only, to the wrong limits, or by the wrong rule
// (the documented one: ranges shrink by r x range at both ends, torques and joint rates scale
// by 1 - r, the tilt by 1 - r_tilt; speed, body rates, ddq, angles and positions keep theirs).
TEST(LimitSetReserves, BoundsAreTheLimitsLessTheirReserves) {
  const Scene scene = hex_scene();
  const LimitReserves reserves{0.2, 0.1, 0.25};
  const LimitSet set(scene, reserves);
  EXPECT_EQ(set.reserves().actuator, 0.2);
  auto check = [&](LimitKind kind, int i, double limit, double bound, ReserveKind reserve) {
    const Limit& l = limit_of(set, kind, i);
    EXPECT_DOUBLE_EQ(l.limit, limit) << l.name;
    EXPECT_NEAR(l.bound, bound, 1e-12) << l.name;
    EXPECT_EQ(l.reserve, reserve) << l.name;
  };
  using K = LimitKind;
  using R = ReserveKind;
  check(K::ThrustMin, 0, 2.0, 2.0 + 0.2 * 78.0, R::Actuator);   // 17.6
  check(K::ThrustMax, 0, 80.0, 80.0 - 0.2 * 78.0, R::Actuator);  // 64.4
  for (int i = 0; i < 6; ++i) {
    check(K::RotorMin, i, 0.0, 3.0, R::Actuator);
    check(K::RotorMax, i, 15.0, 12.0, R::Actuator);
  }
  check(K::Tilt, 0, 0.6, 0.9 * 0.6, R::Tilt);
  check(K::BodyRateRollPitch, 0, 3.0, 3.0, R::None);
  check(K::BodyRateYaw, 0, 1.5, 1.5, R::None);
  check(K::Speed, 0, 4.0, 4.0, R::None);
  check(K::BaseTorque, 0, 4.0, 3.2, R::Actuator);
  check(K::BaseTorque, 2, 2.0, 1.6, R::Actuator);
  check(K::JointTorque, 0, 6.0, 4.8, R::Actuator);
  check(K::JointTorque, 1, 5.0, 4.0, R::Actuator);
  check(K::JointRate, 0, 4.0, 3.0, R::JointRate);
  check(K::JointRate, 1, 4.5, 3.375, R::JointRate);
  check(K::JointAcceleration, 1, 25.0, 25.0, R::None);
  check(K::JointMin, 1, -2.5, -2.5, R::None);
  check(K::PositionMax, 2, 4.0, 4.0, R::None);
  EXPECT_DOUBLE_EQ(reserve_fraction(set.reserves(), R::Tilt), 0.1);
  EXPECT_DOUBLE_EQ(reserve_fraction(set.reserves(), R::JointRate), 0.25);
  EXPECT_EQ(reserve_fraction(set.reserves(), R::None), 0.0);
  EXPECT_STREQ(reserve_option(R::Actuator), "--actuator-reserve");
  EXPECT_STREQ(reserve_name(R::JointRate), "joint rate");

  // The reserved rotor model uses the reserved ranges; the true one the scene's.
  ASSERT_TRUE(set.rotors() && set.reserved_rotors());
  EXPECT_EQ(set.rotors()->reserve(), 0.0);
  EXPECT_EQ(set.reserved_rotors()->reserve(), 0.2);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(set.reserved_rotors()->rotor_min()[i], 3.0, 1e-12);
    EXPECT_NEAR(set.reserved_rotors()->rotor_max()[i], 12.0, 1e-12);
    EXPECT_EQ(set.rotors()->rotor_min()[i], 0.0);
    EXPECT_EQ(set.rotors()->rotor_max()[i], 15.0);
  }
  // Margins and signed bounds measure against the bound (reserved) or the limit.
  const int tau_x = set.find({K::BaseTorque, 0});
  EXPECT_NEAR(set.margin(tau_x, -3.5, true), -0.3, 1e-12);
  EXPECT_NEAR(set.margin(tau_x, -3.5, false), 0.5, 1e-12);
  EXPECT_NEAR(set.signed_bound(tau_x, -3.5, true), -3.2, 1e-12);
  const int thrust_min = set.find({K::ThrustMin, 0});
  EXPECT_NEAR(set.margin(thrust_min, 10.0, true), 10.0 - 17.6, 1e-12);
  EXPECT_NEAR(set.margin(thrust_min, 10.0, false), 8.0, 1e-12);

  // The defaults: 10 % actuator, 5 % tilt, 10 % joint rate.
  const LimitSet defaults(scene);
  EXPECT_NEAR(limit_of(defaults, K::RotorMin, 0).bound, 1.5, 1e-12);
  EXPECT_NEAR(limit_of(defaults, K::RotorMax, 0).bound, 13.5, 1e-12);
  EXPECT_NEAR(limit_of(defaults, K::Tilt).bound, 0.57, 1e-12);
  EXPECT_NEAR(limit_of(defaults, K::JointRate, 0).bound, 3.6, 1e-12);

  // None: bounds are the limits.
  const LimitSet none(scene, LimitReserves{0.0, 0.0, 0.0});
  for (const Limit& l : none.limits()) EXPECT_EQ(l.bound, l.limit) << l.name;
}

// Guards against a reserve of half a range or more (nothing left to plan in), a negative one,
// or NaN slipping through the range check.
TEST(LimitSetReserves, OutOfRangeReservesAreRejected) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double bad : {0.5, -0.1, nan}) {
    for (int which = 0; which < 3; ++which) {
      LimitReserves r;
      (which == 0 ? r.actuator : which == 1 ? r.tilt : r.joint_rate) = bad;
      const std::string name = which == 0 ? "actuator_reserve" : which == 1 ? "tilt_reserve" : "joint_rate_reserve";
      try {
        validate_reserves(r);
        ADD_FAILURE() << name << " = " << bad << " accepted";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      }
      EXPECT_THROW(LimitSet(hex_scene(), r), std::invalid_argument) << name << " = " << bad;
    }
  }
  EXPECT_NO_THROW(validate_reserves(LimitReserves{0.0, 0.0, 0.0}));
  EXPECT_NO_THROW(validate_reserves(LimitReserves{0.4999, 0.4999, 0.4999}));
}

// ---------------------------------------------------------------------- 6. hover per rotor

// Guards against an allocation through the set that is not the symmetric one (a wrong sign
// of a drag column, rotors swapped against their limits, the reserved ranges misapplied):
// a symmetric hex holding m g with zero torque shares it equally.
TEST(LimitSetHover, SymmetricHexHoverGivesEachRotorASixth) {
  const Scene scene = hex_scene();
  const LimitSet set(scene);
  const Model model = make_model(scene);
  const double weight = model.total_mass() * scene.gravity;
  EXPECT_NEAR(model.total_mass(), 3.5, 1e-12);
  ControlInput u;
  u.thrust = weight;
  u.tau_joints = Eigen::VectorXd::Zero(2);
  const LimitSample s = hover_sample(u, scene.task.start.xyz_W, scene.task.start.q);
  for (bool reserved : {false, true}) {
    Eigen::VectorXd values;
    set.evaluate(s, reserved, values);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(values[index_of(set, LimitKind::RotorMin, i)], weight / 6.0, 1e-12) << "rotor " << i + 1;
      EXPECT_NEAR(values[index_of(set, LimitKind::RotorMax, i)], weight / 6.0, 1e-12) << "rotor " << i + 1;
    }
    EXPECT_TRUE(set.violated(s, reserved).empty());
  }
}

}  // namespace
}  // namespace amflat
