// The model's general joint form (frame i = frame (i-1) Rz(q_i + q_offset) X_JF): its
// kinematics against a plain product of transforms, DH joints on their cheaper path against
// the general one, and both dynamics models on arms whose joints no DH table can describe.
#include "amflat/model/kinematics.hpp"
#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/model/state_conversion.hpp"
#include "random_models.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace amflat {
namespace {

// Frame k in B as a product of 4x4 transforms, independent of append_link's column form.
Eigen::Isometry3d reference_pose(const Model& model, const Eigen::VectorXd& q, int i) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = model.R_B0;
  X.translation() = model.p_B0;
  for (int j = 0; j < i; ++j) {
    const ArmJoint& joint = model.joints[static_cast<std::size_t>(j)];
    Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
    F.linear() = joint.R_JF;
    F.translation() = joint.p_JF;
    X = X * Eigen::AngleAxisd(q[j] + joint.q_offset, Eigen::Vector3d::UnitZ()) * F;
  }
  return X;
}

TEST(JointPlacement, GeneralKinematicsAreTheProductOfTransforms) {
  testing::RandomRobots random(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int k = 1 + trial % 8;
    const Model model = trial % 2 ? random.general_model(k) : random.model(k, false);
    const Eigen::VectorXd q = random.vector(k, -3, 3);
    ArmFrames<double> frames;
    arm_frames<double>(model, q, frames);
    for (int i = 0; i <= k; ++i) {
      const Eigen::Isometry3d X = reference_pose(model, q, i);
      EXPECT_LT((frames.R_B_i[i] - X.linear()).norm(), 1e-14) << "trial " << trial << " frame " << i;
      EXPECT_LT((frames.p_B_i[i] - X.translation()).norm(), 1e-14) << "trial " << trial << " frame " << i;
    }
  }
}

TEST(JointPlacement, DhJointsGiveTheSameFramesOnEitherPath) {
  testing::RandomRobots random(8);
  const Model dh = random.model(6, false);
  Model general = dh;
  for (ArmJoint& joint : general.joints) joint.dh_form = false;
  const Eigen::VectorXd q = random.vector(6, -3, 3);
  ArmFrames<double> a, b;
  arm_frames<double>(dh, q, a);
  arm_frames<double>(general, q, b);
  for (int i = 0; i <= 6; ++i) {
    EXPECT_LT((a.R_B_i[i] - b.R_B_i[i]).norm(), 1e-15);
    EXPECT_LT((a.p_B_i[i] - b.p_B_i[i]).norm(), 1e-15);
  }
}

TEST(JointPlacement, DhConversionIsExact) {
  DhParameters dh{0.25, 0.7, -0.05, 0.3};
  const ArmJoint joint = joint_from_dh(dh);
  EXPECT_TRUE(joint.dh_form);
  EXPECT_EQ(joint.q_offset, 0.3);
  EXPECT_EQ(joint.p_JF, Eigen::Vector3d(0.25, 0.0, -0.05));
  EXPECT_EQ(joint.R_JF(1, 1), std::cos(0.7));
  EXPECT_EQ(joint.R_JF(2, 1), std::sin(0.7));
  EXPECT_EQ(link_length(joint), std::hypot(0.25, -0.05));
}

TEST(JointPlacement, GeneralArmsAgreeInBothDynamicsModels) {
  testing::RandomRobots random(9);
  double worst_M = 0.0, worst_accel = 0.0;
  for (int trial = 0; trial < 24; ++trial) {
    const int k = 1 + trial % 8;
    const Model model = random.general_model(k, trial % 2 ? 0.4 : 0.0);
    const RigidBodyState s = random.state(k);
    ReducedTerms terms;
    compute_reduced_terms(model, s.q, terms);
    const Eigen::MatrixXd H = rigid_body_mass_matrix(model, s.q);
    worst_M = std::max(worst_M, (terms.M - H).norm() / H.norm());
    const ControlInput u = random.input(k);
    const RigidBodyAcceleration rigid = rigid_body_forward_dynamics(model, s, u);
    Eigen::VectorXd rigid_x_ddot(6 + k);
    rigid_x_ddot << rigid.dv_B, rigid.dw_B, rigid.ddq;
    const ReducedDerivative reduced = reduced_dynamics(model, terms, reduced_from_rigid(terms, s), u);
    worst_accel = std::max(worst_accel, (reduced.x_ddot - rigid_x_ddot).norm() / std::max(1.0, rigid_x_ddot.norm()));
  }
  EXPECT_LT(worst_M, 1e-13);
  EXPECT_LT(worst_accel, 1e-9);
}

}  // namespace
}  // namespace amflat
