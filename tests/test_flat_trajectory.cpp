// Desired flat-output trajectories: sampled (Hermite) and rest-to-rest.
#include "amflat/flatness/flat_trajectory.hpp"

#include <gtest/gtest.h>

namespace amflat {
namespace {

TEST(RestToRest, EndsAtRest) {
  FlatHoverPoint a, b;
  a.eta = Eigen::VectorXd::Zero(1);
  b.c_W = Eigen::Vector3d(1.0, 2.0, 3.0);
  b.yaw = 0.5;
  b.eta = Eigen::VectorXd::Constant(1, 0.3);
  const RestToRestTrajectory r({{0.0, 2.0, a, b}});
  EXPECT_TRUE(at_rest(r.at(0.0)));
  EXPECT_TRUE(at_rest(r.at(2.0)));
  EXPECT_EQ(r.at(2.0).c[0], b.c_W);
  EXPECT_NEAR(r.at(1.0).c[0].x(), 0.5, 1e-15);  // the smoothstep is odd about its midpoint
}

}  // namespace
}  // namespace amflat
