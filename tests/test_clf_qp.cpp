// The CLF-QP controller, one update at a time, checked against the independent rigid-body
// plant (the prediction of V_dot) and against its own constraints.
#include "amflat/control/clf_qp.hpp"
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/sim/plant.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include <random>

namespace amflat {
namespace {

class ClfQpUpdate : public ::testing::Test {
 protected:
  Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml");
  Model model = make_model(scene);
  RestToRestTrajectory desired = task_rest_to_rest(scene);
  std::mt19937 rng{11};

  double uniform(double a) { return std::uniform_real_distribution<double>(-a, a)(rng); }

  // A measurement near the desired motion at t (scale 0: exactly on it).
  ExtendedMeasurement perturbed(double t, double scale) {
    const FlatnessMap map = flatness_map(model, desired.at(t));
    ExtendedMeasurement x{rigid_body_state(map), map.thrust, map.thrust_dot, Eigen::Vector3d::Zero(), {}};
    for (int i = 0; i < 3; ++i) {
      x.state.p_WB[i] += uniform(0.1 * scale);
      x.state.v_B[i] += uniform(0.2 * scale);
      x.state.w_B[i] += uniform(0.2 * scale);
    }
    x.state.R_WB = x.state.R_WB * Eigen::AngleAxisd(uniform(0.1 * scale), Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(uniform(0.05 * scale), Eigen::Vector3d::UnitX());
    for (int j = 0; j < model.dof(); ++j) x.state.q[j] += uniform(0.1 * scale), x.state.dq[j] += uniform(0.2 * scale);
    x.thrust += uniform(2.0 * scale);
    x.thrust_dot += uniform(5.0 * scale);
    return x;
  }

  ClfQpCommand update(ClfQpController& c, const ExtendedMeasurement& x, double t) {
    const FlatOutputs d = desired.at(t);
    return c.update(x, d, flatness_map(c.model(), d));
  }
};

TEST_F(ClfQpUpdate, PredictedVDotIsTheRigidBodyMotionsRateOfV) {
  for (const ClfQpOptions& options : {default_clf_qp_options(), paper_clf_qp_options()}) {
    ClfQpController controller(model, options);
    for (int trial = 0; trial < 20; ++trial) {
      const double t = 0.5 + 0.1 * trial;
      const ExtendedMeasurement x = perturbed(t, 0.3);
      const ClfQpCommand cmd = update(controller, x, t);
      ASSERT_TRUE(cmd.ok);
      // Advance the independent plant by dt under the held command, with the thrust chain
      // integrated exactly, and difference V (one-sided, Richardson over dt and 2 dt).
      auto V_after = [&](double dt) {
        auto plant = make_plant(PlantModel::RigidBody, model, x.state);
        const int k = model.dof();
        plant->step(dt, [&](double tau) {
          ControlInput u;
          u.thrust = x.thrust + x.thrust_dot * tau + 0.5 * cmd.u_de[k] * tau * tau;
          u.tau_joints = cmd.u_de.head(k);
          u.tau_B = cmd.u_de.tail<3>();
          return u;
        });
        const double T_dt = x.thrust + x.thrust_dot * dt + 0.5 * cmd.u_de[k] * dt * dt;
        return update(controller, {plant->state(), T_dt, x.thrust_dot + cmd.u_de[k] * dt, Eigen::Vector3d::Zero(), {}}, t + dt).V;
      };
      const double dt = 1e-5;
      const double rate = 2.0 * (V_after(dt) - cmd.V) / dt - (V_after(2 * dt) - cmd.V) / (2 * dt);
      EXPECT_NEAR(rate, cmd.V_dot, 1e-5 * (std::abs(cmd.V_dot) + cmd.V)) << "trial " << trial;
    }
  }
}

TEST_F(ClfQpUpdate, TheCommandMeetsEveryConstraint) {
  const int k = model.dof();
  for (QpObjective objective : {QpObjective::MinimumNormV, QpObjective::Feedforward, QpObjective::FeedbackLinearizing}) {
    ClfQpOptions options = default_clf_qp_options();
    options.objective = objective;
    options.thrust_ddot_max = 400.0;
    ClfQpController controller(model, options);
    int relaxed = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const double t = 0.05 * trial;
      const ExtendedMeasurement x = perturbed(t, 1.0);
      const ClfQpCommand cmd = update(controller, x, t);
      ASSERT_TRUE(cmd.ok) << to_string(objective) << " trial " << trial;
      for (int i = 0; i < k; ++i) EXPECT_LE(std::abs(cmd.u_de[i]), model.joints[i].limits.tau_max * (1 + 1e-12));
      for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(cmd.u_de[k + 1 + i]), model.limits.base_torque_max[i] * (1 + 1e-12));
      // The thrust barrier, recomputed here.
      const double l = options.thrust_barrier_rate;
      const double upper = l * l * (model.limits.thrust_max - x.thrust) - 2 * l * x.thrust_dot;
      const double lower = -l * l * (x.thrust - model.limits.thrust_min) - 2 * l * x.thrust_dot;
      EXPECT_LE(cmd.u_de[k], std::min(upper, 400.0) + 1e-9);
      EXPECT_GE(cmd.u_de[k], std::max(lower, -400.0) - 1e-9);
      // The decay, up to the slack the command reports.
      EXPECT_GE(cmd.slack, 0.0);
      EXPECT_LE(cmd.V_dot + controller.clf().rate * cmd.V, cmd.slack + 1e-9 * (1.0 + std::abs(cmd.V_dot)));
      // The exact penalty: no slack unless a bound binds.
      if (!cmd.saturated) {
        EXPECT_EQ(cmd.slack, 0.0) << to_string(objective) << " trial " << trial;
      }
      relaxed += cmd.slack > 0.0;
    }
    EXPECT_LT(relaxed, 100) << to_string(objective);
  }
}

TEST_F(ClfQpUpdate, FeedbackObjectiveAwayFromTheLimitsIsTheLinearizingLaw) {
  Model loose = model;
  loose.limits.base_torque_max *= 1e3;
  for (ArmJoint& j : loose.joints) j.limits.tau_max *= 1e3;
  loose.limits.thrust_max = 1e4;
  loose.limits.thrust_min = -1e4;
  ClfQpController controller(loose, default_clf_qp_options());
  for (int trial = 0; trial < 20; ++trial) {
    const double t = 0.3 * trial;
    const ExtendedMeasurement x = perturbed(t, 0.3);
    const ClfQpCommand cmd = update(controller, x, t);
    ASSERT_TRUE(cmd.ok);
    EXPECT_FALSE(cmd.saturated);
    EXPECT_DOUBLE_EQ(cmd.slack, 0.0);
    // v = f_v + G_v u equals sigma_d^(r) + mu with mu the CARE's gain on h.
    const DynamicExtension ext = dynamic_extension(loose, x.state, x.thrust, x.thrust_dot);
    const FlatOutputs d = desired.at(t);
    Eigen::VectorXd sigma_r(4 + loose.dof());
    sigma_r << loose.total_mass() * d.c[4], d.yaw[2], d.eta[2];
    const Eigen::VectorXd v = ext.f_v + ext.G_v * cmd.u_de;
    const Eigen::VectorXd expected = sigma_r + clf_nominal_feedback(controller.clf(), cmd.h);
    EXPECT_LT((v - expected).norm(), 1e-8 * (1.0 + expected.norm())) << "trial " << trial;
  }
}

TEST_F(ClfQpUpdate, OnTheTrajectoryTheCommandIsTheFlatnessMapInput) {
  for (int trial = 0; trial < 10; ++trial) {
    const double t = 0.7 * trial;
    const ExtendedMeasurement x = perturbed(t, 0.0);
    for (QpObjective objective : {QpObjective::Feedforward, QpObjective::FeedbackLinearizing}) {
      ClfQpOptions options = default_clf_qp_options();
      options.objective = objective;
      ClfQpController controller(model, options);
      const ClfQpCommand cmd = update(controller, x, t);
      ASSERT_TRUE(cmd.ok);
      EXPECT_LT(cmd.h.norm(), 1e-9);
      EXPECT_LT((cmd.u_de - cmd.u_ff).norm(), 1e-7 * (1.0 + cmd.u_ff.norm())) << to_string(objective);
    }
  }
}

TEST_F(ClfQpUpdate, TightLimitsAreHeldAndTheSlackTakesTheRest) {
  Model tight = model;
  tight.limits.base_torque_max = Eigen::Vector3d::Constant(0.01);
  for (ArmJoint& j : tight.joints) j.limits.tau_max = 0.01;
  ClfQpOptions options = default_clf_qp_options();
  options.thrust_ddot_max = 1.0;
  ClfQpController controller(tight, options);
  const ExtendedMeasurement x = perturbed(1.0, 1.0);
  const ClfQpCommand cmd = update(controller, x, 1.0);
  ASSERT_TRUE(cmd.ok);
  EXPECT_TRUE(cmd.saturated);
  EXPECT_GT(cmd.slack, 0.0);
  EXPECT_LE(cmd.u_de.cwiseAbs().maxCoeff(), 1.0 + 1e-12);
  EXPECT_NEAR(cmd.u_de.tail<3>().cwiseAbs().maxCoeff(), 0.01, 1e-12);
  EXPECT_NEAR(cmd.V_dot + controller.clf().rate * cmd.V, cmd.slack, 1e-6 * (1.0 + cmd.slack));
}

TEST_F(ClfQpUpdate, SingularMeasurementsAreReportedNotSolved) {
  ClfQpController controller(model, default_clf_qp_options());
  ExtendedMeasurement x = perturbed(1.0, 0.0);
  x.thrust = 0.0;
  const ClfQpCommand cmd = update(controller, x, 1.0);
  EXPECT_FALSE(cmd.ok);
  EXPECT_EQ(cmd.singularity, Singularity::FreeFall);
  EXPECT_TRUE(cmd.u_de.allFinite());
  EXPECT_THROW(ClfQpController(model, [] {
                 ClfQpOptions o;
                 o.slack_weight = 0.0;
                 return o;
               }()),
               std::invalid_argument);
}

}  // namespace
}  // namespace amflat
