#include "amflat/exports/exact_samples.hpp"

#include "amflat/io/csv.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace amflat::exports {

Eigen::Vector3d base_jerk_W(const FlatnessJacobian& motion, const Eigen::MatrixXd& com, const Eigen::MatrixXd& angles) {
  const int k = static_cast<int>(angles.rows()) - 1;
  // Column order of the Jacobian: c, dc, .., d4c, yaw, dyaw, d2yaw, eta, deta, d2eta.
  Eigen::VectorXd sigma_dot(flat_output_count(k));
  for (int d = 0; d < 5; ++d) sigma_dot.segment<3>(3 * d) = com.col(d + 1);
  for (int d = 0; d < 3; ++d) sigma_dot[15 + d] = angles(0, d + 1);
  for (int d = 0; d < 3; ++d) sigma_dot.segment(18 + d * k, k) = angles.col(d + 1).tail(k);
  return motion.jacobian.block(FlatnessJacobian::kAcceleration, 0, 3, sigma_dot.size()) * sigma_dot;
}

ExactSampler::ExactSampler(const Scene& scene, const PolynomialFlatTrajectory& trajectory)
    : model_(make_model(scene)), trajectory_(trajectory) {}

ExactSample ExactSampler::at(double t) {
  const int segment = trajectory_.com().segment_at(t);
  const double payload = trajectory_.payload_at(t);
  set_payload_mass(model_, payload);
  // The flat outputs exactly as the trajectory file's sampler evaluates them, so that the
  // values at its rows come out the same to the last bit.
  const FlatOutputs sigma = trajectory_.at(segment, t);
  const FlatnessMap map = flatness_map(model_, sigma);
  if (map.singularity != Singularity::None)
    throw std::runtime_error("the trajectory is singular (" + std::string(to_string(map.singularity)) + ") at t = " +
                             format_double(t) + " s");
  Eigen::MatrixXd com, angles;
  trajectory_.com().derivatives(segment, t, 5, com);
  trajectory_.angles().derivatives(segment, t, 3, angles);
  ExactSample s;
  s.t = t;
  s.payload = payload;
  s.p_WB = map.p_WB;
  s.v_W = map.v_W;
  s.a_W = map.a_W;
  s.j_W = base_jerk_W(flatness_motion_with_jacobian(model_, sigma), com, angles);
  s.R_WB = map.R_WB;
  s.rpy = map.rpy;
  s.w_B = map.w_B;
  s.dw_B = map.dw_B;
  s.q = map.q;
  s.dq = map.dq;
  s.ddq = map.ddq;
  s.tau_joints = map.tau_joints;
  return s;
}

std::vector<double> resample_times(double t0, double t1, double rate_hz) {
  if (!std::isfinite(rate_hz) || !(rate_hz > 0.0)) throw std::invalid_argument("the rate must be finite and positive");
  std::vector<double> times;
  const double span = (t1 - t0) * rate_hz;
  const long last = static_cast<long>(std::floor(span + 1e-9));
  for (long i = 0; i <= last; ++i) times.push_back(std::min(t1, t0 + static_cast<double>(i) / rate_hz));
  if (t1 - times.back() > 1e-9) times.push_back(t1);
  else times.back() = t1;
  return times;
}

}  // namespace amflat::exports
