// Roll-pitch-yaw conversions and Euler-rate maps.
#include "amflat/model/control_input.hpp"
#include "amflat/model/rotation.hpp"

#include <gtest/gtest.h>

#include <random>

namespace amflat {
namespace {

TEST(Rotation, RollPitchYawRoundTripsIncludingNearGimbalLock) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), half(-1.5, 1.5);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d rpy(angle(rng), half(rng), angle(rng));
    const Eigen::Matrix3d R = rotation_from_rpy(rpy);
    EXPECT_LT((rotation_from_rpy(rpy_from_rotation(R)) - R).norm(), 1e-14);
    EXPECT_LT((rpy_from_rotation(R) - rpy).norm(), 1e-12);
  }
  // 1e-9 rad from pitch = pi/2 the matrix still comes back to rounding.
  const Eigen::Matrix3d R = rotation_from_rpy({0.4, M_PI / 2 - 1e-9, -0.7});
  EXPECT_LT((rotation_from_rpy(rpy_from_rotation(R)) - R).norm(), 1e-14);
  // R_WB = Rz(yaw) Ry(pitch) Rx(roll): a pure yaw of pi/2 takes x_B to y_W.
  EXPECT_LT((rotation_from_rpy({0, 0, M_PI / 2}) * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

TEST(Rotation, EulerRateMapsAreInverseAndMatchTheRotationDerivative) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d rpy(u(rng), u(rng), u(rng)), rates(u(rng), u(rng), u(rng));
    const Eigen::Vector3d w = euler_rate_to_body_rate(rpy) * rates;
    EXPECT_LT((body_rate_to_euler_rate(rpy, w) - rates).norm(), 1e-12);
    // S(w_B) = R^T dR/dt, by central differences along rpy(t) = rpy + rates t.
    const double h = 1e-6;
    const Eigen::Matrix3d R = rotation_from_rpy(rpy);
    const Eigen::Matrix3d dR = (rotation_from_rpy(rpy + h * rates) - rotation_from_rpy(rpy - h * rates)) / (2 * h);
    EXPECT_LT((R.transpose() * dR - skew<double>(w)).norm(), 1e-8);
    // Euler accelerations: rpy'' for constant rates is zero, so w_dot = d/dt(Xi) rates.
    const Eigen::Vector3d w_dot =
        (euler_rate_to_body_rate(rpy + h * rates) - euler_rate_to_body_rate(rpy - h * rates)) / (2 * h) * rates;
    EXPECT_LT(euler_acceleration(rpy, w, w_dot).norm(), 1e-8);
  }
}

TEST(ControlInput, PaperInputVectorRoundTrips) {
  const ControlInput u{31.4, Eigen::Vector3d(0.1, -0.2, 0.3), Eigen::Vector2d(0.5, -0.6)};
  const Eigen::VectorXd v = to_paper_input_vector(u);
  ASSERT_EQ(v.size(), 6);
  EXPECT_EQ(v[0], 0.5);  // u = [tau_L, T, tau_x, tau_y, tau_z]
  EXPECT_EQ(v[2], 31.4);
  const ControlInput back = from_paper_input_vector(v, 2);
  EXPECT_EQ(back.thrust, u.thrust);
  EXPECT_EQ(back.tau_B, u.tau_B);
  EXPECT_EQ(back.tau_joints, u.tau_joints);
}

}  // namespace
}  // namespace amflat
