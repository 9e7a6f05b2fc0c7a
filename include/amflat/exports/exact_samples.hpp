// Samples of a plan's exact trajectory (its piecewise polynomials through the flatness map) for
// the exports to flight stacks: the base origin with its derivatives up to the jerk, the
// attitude, the joints and their torques at any time, never interpolated between file rows.
#pragma once

#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/model/model.hpp"
#include "amflat/scene/scene.hpp"

#include <Eigen/Core>

#include <vector>

namespace amflat::exports {

struct ExactSample {
  double t = 0.0;        // s, the trajectory's own time
  double payload = 0.0;  // kg
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();  // m, base origin in W
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   // m/s
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();   // m/s^2
  Eigen::Vector3d j_W = Eigen::Vector3d::Zero();   // m/s^3
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();   // rad; the yaw is the flat (unwrapped) one
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();   // rad/s, in B
  Eigen::Vector3d dw_B = Eigen::Vector3d::Zero();  // rad/s^2
  Eigen::VectorXd q, dq, ddq;                      // rad, rad/s, rad/s^2
  Eigen::VectorXd tau_joints;                      // N m
};

// The highest export rate (Hz) and sample count: beyond them a typo (--rate 1e9) would fill
// the disk; flight stacks take setpoints at 1 kHz at most.
inline constexpr double kMaxExportRate = 10000.0;
inline constexpr long kMaxExportSamples = 2'000'000;

// The base's jerk, d a_W / dt, by the chain rule through the map's exact Jacobian (the map is a
// function of the flat outputs alone at a fixed payload): J_a sigma_dot, with sigma_dot the
// flat outputs' next derivatives. com: 3 x 6 (c .. c^(5)); angles: (1 + k) x 4 (yaw, eta to
// their 3rd derivative).
Eigen::Vector3d base_jerk_W(const FlatnessJacobian& motion, const Eigen::MatrixXd& com, const Eigen::MatrixXd& angles);

class ExactSampler {
 public:
  // Keeps a reference to `trajectory`, which must outlive the sampler.
  ExactSampler(const Scene& scene, const PolynomialFlatTrajectory& trajectory);
  // At t in [start, end]; within a knot's neighbours the segment that starts there (the jerk
  // jumps at knots: the joints and yaw are continuous to their 2nd derivative, the CoM to c^(4)).
  // Throws std::runtime_error where the map is singular.
  ExactSample at(double t);

 private:
  Model model_;
  const PolynomialFlatTrajectory& trajectory_;
};

// t0 + i / rate_hz for i = 0, 1, ... while within [t0, t1], then t1 unless the last is within
// 1e-9 s of it. Throws std::invalid_argument for a rate that is not finite and positive.
std::vector<double> resample_times(double t0, double t1, double rate_hz);

}  // namespace amflat::exports
