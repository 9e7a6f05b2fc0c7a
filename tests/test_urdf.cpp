// Arms from URDF: a URDF written from a DH scene gives the same model (mass matrix, flatness
// map) and the same plan to 1e-12; the shipped URDF scene reads as its URDF says; and every
// kind of URDF the model cannot hold is a named error.
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/model/kinematics.hpp"
#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/plan/plan.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "cli_helpers.hpp"
#include "random_models.hpp"
#include "urdf_from_dh.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace amflat {
namespace {

namespace fs = std::filesystem;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// A folder of its own per test, under the build's temporary directory.
std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("amflat_test_urdf_" + name);
  fs::create_directories(dir);
  return dir.string() + "/";
}

struct Pair {
  Scene dh, urdf;
};

// A shipped DH scene and the same scene reading its robot from urdf_from_dh.
Pair scene_pair(const std::string& name) {
  const std::string path = std::string(AMFLAT_SOURCE_DIR) + "/scenes/" + name;
  Pair pair{load_scene_file(path), {}};
  // A folder per test as well as per scene: ctest runs this scene's tests side by side, and one
  // would read the files while another rewrites them ("the file is empty").
  std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  std::replace(test.begin(), test.end(), '/', '_');
  const std::string dir = scratch(name + "_" + test);
  write_text(dir + "robot.urdf", testing::urdf_from_dh(pair.dh.robot));
  write_text(dir + "scene.yaml", testing::with_urdf_robot(read_text(path), "robot.urdf"));
  pair.urdf = load_scene_file(dir + "scene.yaml");
  return pair;
}

double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / std::max(1.0, b.norm()); }

class UrdfEquivalence : public ::testing::TestWithParam<const char*> {};

TEST_P(UrdfEquivalence, SameMassMatrix) {
  const Pair pair = scene_pair(GetParam());
  ASSERT_TRUE(pair.urdf.robot.urdf);
  const Model dh = make_model(pair.dh), urdf = make_model(pair.urdf);
  ASSERT_EQ(urdf.dof(), dh.dof());
  EXPECT_NEAR(urdf.total_mass(), dh.total_mass(), 1e-12);
  testing::RandomRobots random(11);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random.vector(dh.dof(), -3, 3);
    EXPECT_LT(relative(rigid_body_mass_matrix(urdf, q), rigid_body_mass_matrix(dh, q)), 1e-12);
    ReducedTerms a, b;
    compute_reduced_terms(urdf, q, a);
    compute_reduced_terms(dh, q, b);
    EXPECT_LT(relative(a.M, b.M), 1e-12);
    // The tool point, where the payload hangs.
    ArmFrames<double> fa, fb;
    arm_frames<double>(urdf, q, fa);
    arm_frames<double>(dh, q, fb);
    EXPECT_LT((fa.p_B_i[dh.dof()] - fb.p_B_i[dh.dof()]).norm(), 1e-12);
  }
  for (std::size_t i = 0; i < dh.joints.size(); ++i) {
    EXPECT_NEAR(urdf.joints[i].capsule_radius, dh.joints[i].capsule_radius, 1e-15);
    EXPECT_NEAR(link_length(urdf.joints[i]), link_length(dh.joints[i]), 1e-12);
    EXPECT_EQ(urdf.joints[i].limits.q_max, dh.joints[i].limits.q_max);
    EXPECT_EQ(urdf.joints[i].limits.tau_max, dh.joints[i].limits.tau_max);
  }
}

TEST_P(UrdfEquivalence, SameFlatnessMap) {
  const Pair pair = scene_pair(GetParam());
  const Model dh = make_model(pair.dh), urdf = make_model(pair.urdf);
  testing::RandomRobots random(12);
  for (int trial = 0; trial < 10; ++trial) {
    FlatOutputs sigma;
    for (auto& c : sigma.c) c = random.vector(-1, 1);
    sigma.c[0] += Eigen::Vector3d(0, 0, 2);
    sigma.yaw = {random.uniform(-3, 3), random.uniform(-1, 1), random.uniform(-1, 1)};
    for (auto& eta : sigma.eta) eta = random.vector(dh.dof(), -1, 1);
    const FlatnessMap a = flatness_map(urdf, sigma), b = flatness_map(dh, sigma);
    ASSERT_EQ(a.singularity, Singularity::None);
    EXPECT_LT((a.p_WB - b.p_WB).norm(), 1e-12);
    EXPECT_LT((a.R_WB - b.R_WB).norm(), 1e-12);
    EXPECT_LT((a.w_B - b.w_B).norm(), 1e-12);
    EXPECT_LT((a.dw_B - b.dw_B).norm(), 1e-12 * std::max(1.0, b.dw_B.norm()));
    EXPECT_NEAR(a.thrust, b.thrust, 1e-12 * b.thrust);
    EXPECT_LT((a.tau_B - b.tau_B).norm(), 1e-12 * std::max(1.0, b.tau_B.norm()));
    EXPECT_LT((a.tau_joints - b.tau_joints).norm(), 1e-12 * std::max(1.0, b.tau_joints.norm()));
  }
}

// hex_delivery plans the same to 1e-12. arm3_nonplanar's plan is not that stable under any
// rounding: a change of one ulp in one link mass of the DH scene itself (0.25 kg to
// 0.25000000000000006) moves its trajectory by 4.6e-5 relative, and the URDF's rounding
// (urdfdom keeps rotations as quaternions) moves it by 5e-6; there the test asks for 1e-4.
// With the SQP's structured Hessian that ulp moves its duration by 1.1 ms (the solve stops
// within its tolerance on a flat optimum, elsewhere on it), so this comparison of the models
// plans it with BFGS.
double plan_tolerance(const std::string& scene) { return scene == "arm3_nonplanar.yaml" ? 1e-4 : 1e-12; }

TEST_P(UrdfEquivalence, SamePlan) {
  const Pair pair = scene_pair(GetParam());
  PlanOptions options;
  options.track = false;
  options.optimizer.structured_hessian = std::string(GetParam()) != "arm3_nonplanar.yaml";
  const PlanResult a = plan_trajectory(pair.urdf, options), b = plan_trajectory(pair.dh, options);
  ASSERT_EQ(a.feasible, b.feasible) << a.failure << " / " << b.failure;
  ASSERT_EQ(a.samples.size(), b.samples.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const TrajectorySample &x = a.samples[i], &y = b.samples[i];
    worst = std::max({worst, std::abs(x.t - y.t), (x.p_WB - y.p_WB).norm(), (x.rpy - y.rpy).norm(), (x.q - y.q).norm(),
                      (x.v_W - y.v_W).norm(), (x.dq - y.dq).norm(), std::abs(x.thrust - y.thrust) / std::max(1.0, y.thrust),
                      (x.tau_joints - y.tau_joints).norm() / std::max(1.0, y.tau_joints.norm())});
  }
  EXPECT_LT(worst, plan_tolerance(GetParam()));
  char shown[32];
  std::snprintf(shown, sizeof shown, "%.3g", worst);
  RecordProperty("worst_difference", shown);
}

INSTANTIATE_TEST_SUITE_P(ShippedDhScenes, UrdfEquivalence,
                         ::testing::Values("arm3_nonplanar.yaml", "hex_delivery.yaml", "paper_delivery.yaml"));

TEST(UrdfScene, ShippedHexacopterReadsAsItsUrdfSays) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/hex680_urdf_pick.yaml");
  ASSERT_TRUE(scene.robot.urdf);
  EXPECT_EQ(scene.robot.urdf->joints, (std::vector<std::string>{"arm_yaw", "shoulder", "elbow"}));
  EXPECT_EQ(scene.robot.urdf->links, (std::vector<std::string>{"base_link", "turret", "upper_arm", "forearm"}));
  const Model model = make_model(scene);
  EXPECT_NEAR(model.bodies[0].mass, 2.0 + 6 * 0.06, 1e-12);  // the rotor links merged into the base
  EXPECT_NEAR(model.bodies[3].mass, 0.1 + 0.1, 1e-12);       // the gripper merged into the forearm
  EXPECT_LT(model.bodies[0].com.norm(), 1e-12);               // as the URDF's comment says
  EXPECT_EQ(scene.robot.base.collision.type, Shape::Type::Cylinder);
  EXPECT_EQ(model.joints[1].limits.tau_max, 6.0);
  EXPECT_EQ(model.joints[1].limits.q_min, -0.5);
  // At q = 0 the arm reaches along +x_B: the tool 0.25 + 0.2 + 0.04 m out, 0.12 m down.
  ArmFrames<double> frames;
  arm_frames<double>(model, Eigen::Vector3d::Zero(), frames);
  EXPECT_LT((frames.p_B_i[3] - Eigen::Vector3d(0.49, 0, -0.12)).norm(), 1e-12);
  // Shoulder +0.5 rad about +y swings the arm down (x toward -z).
  arm_frames<double>(model, Eigen::Vector3d(0, 0.5, 0), frames);
  EXPECT_NEAR(frames.p_B_i[3].z(), -0.12 - 0.49 * std::sin(0.5), 1e-12);
  // The forearm's capsule holds its cylinder (radius 0.018, bounding box corner 0.018 sqrt 2)
  // and the gripper box beyond the tip (corner at (0.04, 0.025, 0.015) from the wrist).
  EXPECT_NEAR(model.joints[2].capsule_radius, std::hypot(0.025, 0.015), 1e-12);
  EXPECT_NEAR(model.joints[1].capsule_radius, 0.02 * std::sqrt(2.0), 1e-12);
}

// --- Named errors: each URDF below differs from a valid two-joint arm in one thing. ---

std::string arm_urdf(const std::string& joint2_type = "revolute", const std::string& link2_inertial = "",
                     const std::string& extra = "") {
  const std::string inertial =
      link2_inertial.empty() ? "<inertial><mass value=\"0.2\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/></inertial>"
                             : link2_inertial;
  return "<?xml version=\"1.0\"?><robot name=\"arm\">"
         "<link name=\"base\"><inertial><mass value=\"2\"/><inertia ixx=\"0.03\" ixy=\"0\" ixz=\"0\" iyy=\"0.03\" iyz=\"0\" izz=\"0.05\"/></inertial>"
         "<collision><geometry><cylinder radius=\"0.3\" length=\"0.1\"/></geometry></collision></link>"
         "<link name=\"l1\"><inertial><mass value=\"0.2\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/></inertial>"
         "<collision><geometry><sphere radius=\"0.02\"/></geometry></collision></link>"
         "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"l1\"/><origin xyz=\"0 0 -0.05\"/>"
         "<axis xyz=\"0 1 0\"/><limit lower=\"-2\" upper=\"2\" effort=\"5\" velocity=\"3\"/></joint>"
         "<link name=\"l2\">" + inertial + "<collision><geometry><sphere radius=\"0.02\"/></geometry></collision></link>"
         "<joint name=\"j2\" type=\"" + joint2_type + "\"><parent link=\"l1\"/><child link=\"l2\"/><origin xyz=\"0.25 0 0\"/>"
         "<axis xyz=\"0 1 0\"/><limit lower=\"-2\" upper=\"2\" effort=\"5\" velocity=\"3\"/></joint>"
         "<link name=\"tip\"/><joint name=\"tip_mount\" type=\"fixed\"><parent link=\"l2\"/><child link=\"tip\"/>"
         "<origin xyz=\"0.2 0 0\"/></joint>" + extra + "</robot>";
}

const std::string kSceneRest = R"(
  limits: {thrust: [2, 60], tilt_max: 0.5, base_torque: [4, 4, 2]}
world: {bounds: {min: [-5, -5, 0], max: [5, 5, 4]}}
task:
  start: {xyz: [0, 0, 1], q: [0, 0]}
  goal: {xyz: [1, 0, 1], q: [0, 0]}
)";

// The scene (reading arm.urdf with `urdf_fields` added) and the error it must raise.
std::string error_of(const std::string& urdf, const std::string& urdf_fields = "", const std::string& name = "e") {
  const std::string dir = scratch(name);
  write_text(dir + "arm.urdf", urdf);
  const std::string scene = "name: t\nrobot:\n  urdf: {file: arm.urdf, base_link: base, end_link: tip" + urdf_fields + "}" + kSceneRest;
  try {
    parse_scene(scene, dir + "scene.yaml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "no error";
}

TEST(UrdfErrors, TheValidArmReads) { EXPECT_EQ(error_of(arm_urdf()), "no error"); }

TEST(UrdfErrors, PrismaticFloatingAndPlanarJointsAreNamed) {
  for (const std::string type : {"prismatic", "floating", "planar"}) {
    const std::string e = error_of(arm_urdf(type), "", type);
    EXPECT_NE(e.find("arm.urdf: joint 'j2': is " + type), std::string::npos) << e;
  }
}

TEST(UrdfErrors, ContinuousJointNeedsTheScenesLimits) {
  const std::string e = error_of(arm_urdf("continuous"), "", "continuous");
  EXPECT_NE(e.find("arm.urdf: joint 'j2': is continuous: give its limits in the scene, robot.urdf.joints"), std::string::npos) << e;
  EXPECT_EQ(error_of(arm_urdf("continuous"), ", joints: [{name: j2, q: [-3, 3], dq: 2, tau: 4}]", "continuous_given"), "no error");
}

TEST(UrdfErrors, SceneLimitsForAJointNotOnTheChain) {
  const std::string e = error_of(arm_urdf(), ", joints: [{name: j9, q: [-3, 3], dq: 2, tau: 4}]", "j9");
  EXPECT_NE(e.find("robot.urdf.joints[0].name: 'j9' is no revolute or continuous joint"), std::string::npos) << e;
}

// A coupled joint (a gripper's second finger, a four-bar link) is no degree of freedom of its own.
TEST(UrdfErrors, MimicJointsAreNamed) {
  std::string urdf = arm_urdf();
  const std::string j2_axis = "<axis xyz=\"0 1 0\"/><limit lower=\"-2\" upper=\"2\" effort=\"5\" velocity=\"3\"/></joint><link name=\"tip\"/>";
  const std::size_t at = urdf.find(j2_axis);
  ASSERT_NE(at, std::string::npos);
  urdf.insert(at + j2_axis.size() - std::string("</joint><link name=\"tip\"/>").size(), "<mimic joint=\"j1\" multiplier=\"1\"/>");
  const std::string e = error_of(urdf, "", "mimic");
  EXPECT_NE(e.find("arm.urdf: joint 'j2': mimics joint 'j1'"), std::string::npos) << e;
}

// Links above base_link would be left out of the base's mass and shape.
TEST(UrdfErrors, BaseLinkMustBeTheRoot) {
  std::string urdf = arm_urdf();
  const std::string above =
      "<link name=\"airframe\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>"
      "<joint name=\"frame_mount\" type=\"fixed\"><parent link=\"airframe\"/><child link=\"base\"/></joint>";
  urdf.insert(urdf.find("</robot>"), above);
  const std::string e = error_of(urdf, "", "not_root");
  EXPECT_NE(e.find("link 'base': base_link is below link 'airframe'"), std::string::npos) << e;
}

TEST(UrdfErrors, BranchingChain) {
  const std::string branch =
      "<link name=\"side\"><inertial><mass value=\"0.1\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial></link>"
      "<joint name=\"side_joint\" type=\"revolute\"><parent link=\"l1\"/><child link=\"side\"/><axis xyz=\"1 0 0\"/>"
      "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
  const std::string e = error_of(arm_urdf("revolute", "", branch), "", "branch");
  EXPECT_NE(e.find("joint 'side_joint': is revolute and leaves the chain"), std::string::npos) << e;
  EXPECT_NE(e.find("at link 'l1': a branching chain is not supported"), std::string::npos) << e;
}

TEST(UrdfErrors, LinkWithoutInertial) {
  const std::string urdf = std::regex_replace(arm_urdf(), std::regex("<link name=\"l2\"><inertial>.*?</inertial>"), "<link name=\"l2\">");
  const std::string e = error_of(urdf, "", "no_inertial");
  EXPECT_NE(e.find("arm.urdf: link 'l2': has no <inertial>"), std::string::npos) << e;
}

TEST(UrdfErrors, ZeroAndNonPhysicalInertia) {
  const std::string zero = "<inertial><mass value=\"0.2\"/><inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial>";
  std::string e = error_of(arm_urdf("revolute", zero), "", "zero_inertia");
  EXPECT_NE(e.find("link 'l2' <inertial><inertia>: not positive definite"), std::string::npos) << e;
  const std::string triangle = "<inertial><mass value=\"0.2\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-3\"/></inertial>";
  e = error_of(arm_urdf("revolute", triangle), "", "triangle");
  EXPECT_NE(e.find("link 'l2' <inertial><inertia>: principal moments"), std::string::npos) << e;
  const std::string massless = "<inertial><mass value=\"0\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/></inertial>";
  e = error_of(arm_urdf("revolute", massless), "", "massless");
  EXPECT_NE(e.find("link 'l2' <inertial><mass>: must be > 0"), std::string::npos) << e;
}

TEST(UrdfErrors, BrokenSubElementFailsTheRead) {
  // urdfdom drops a mass of "abc" with a logged error and returns the model anyway.
  const std::string bad = "<inertial><mass value=\"abc\"/><inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/></inertial>";
  const std::string e = error_of(arm_urdf("revolute", bad), "", "abc");
  EXPECT_NE(e.find("arm.urdf: not a valid URDF"), std::string::npos) << e;
}

TEST(UrdfErrors, MissingFileAndLinks) {
  std::string e = error_of("<robot name=\"x\"><link name=\"base\"/></robot>", "", "links");
  EXPECT_NE(e.find("robot.urdf.end_link: no link 'tip'"), std::string::npos) << e;
  const std::string dir = scratch("missing");
  try {
    parse_scene("name: t\nrobot:\n  urdf: {file: nowhere.urdf, base_link: base, end_link: tip}" + kSceneRest, dir + "scene.yaml");
    e = "no error";
  } catch (const SceneError& error) {
    e = error.what();
  }
  EXPECT_NE(e.find("scene.yaml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("robot.urdf.file: cannot read the URDF file"), std::string::npos) << e;
}

TEST(UrdfErrors, BaseAndArmAreNotWrittenBesideTheUrdf) {
  const std::string dir = scratch("both");
  write_text(dir + "arm.urdf", arm_urdf());
  std::string e = "no error";
  try {
    parse_scene("name: t\nrobot:\n  urdf: {file: arm.urdf, base_link: base, end_link: tip}\n  arm: {links: []}" + kSceneRest,
                dir + "scene.yaml");
  } catch (const SceneError& error) {
    e = error.what();
  }
  EXPECT_NE(e.find("robot.arm: not with robot.urdf"), std::string::npos) << e;
}

TEST(UrdfErrors, ZeroAxisAndLinkWithoutCollision) {
  std::string urdf = arm_urdf();
  urdf.replace(urdf.find("<axis xyz=\"0 1 0\"/>"), 19, "<axis xyz=\"0 0 0\"/>");
  std::string e = error_of(urdf, "", "zero_axis");
  EXPECT_NE(e.find("joint 'j1' <axis>: is zero"), std::string::npos) << e;
  urdf = arm_urdf();
  const std::string collision = "<collision><geometry><sphere radius=\"0.02\"/></geometry></collision></link><joint name=\"j2\"";
  urdf.replace(urdf.find(collision), collision.size(), "</link><joint name=\"j2\"");
  e = error_of(urdf, "", "no_collision");
  EXPECT_NE(e.find("link 'l2': has no <collision> geometry"), std::string::npos) << e;
}

TEST(UrdfErrors, PackageMeshPathsAreNamed) {
  const std::string mesh = "<collision><geometry><mesh filename=\"package://arm/l2.stl\"/></geometry></collision></link>";
  std::string urdf = arm_urdf();
  const std::string l2 = "<collision><geometry><sphere radius=\"0.02\"/></geometry></collision></link><joint name=\"j2\"";
  urdf.replace(urdf.find(l2), l2.size(), mesh + "<joint name=\"j2\"");
  const std::string e = error_of(urdf, "", "package");
  EXPECT_NE(e.find("link 'l2' <collision><mesh>: 'package://arm/l2.stl': package:// paths"), std::string::npos) << e;
}

TEST(UrdfErrors, BadJointLimitsNameTheUrdfJoint) {
  std::string urdf = arm_urdf();
  urdf.replace(urdf.find("effort=\"5\""), 10, "effort=\"0\"");
  const std::string e = error_of(urdf, "", "effort");
  EXPECT_NE(e.find("arm.urdf: joint 'j1' <limit effort>: must be > 0"), std::string::npos) << e;
}

// The CLI: a URDF error is exit 2 with the message, before any planning.
TEST(UrdfErrors, PlanExitsWithTwo) {
  const std::string dir = scratch("cli");
  write_text(dir + "arm.urdf", arm_urdf("prismatic"));
  write_text(dir + "scene.yaml", "name: t\nrobot:\n  urdf: {file: arm.urdf, base_link: base, end_link: tip}" + kSceneRest);
  const testing::CommandResult r = testing::run_amflat("plan " + dir + "scene.yaml --out " + dir + "out");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("arm.urdf: joint 'j2': is prismatic"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace amflat
