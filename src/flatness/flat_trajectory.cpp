#include "amflat/flatness/flat_trajectory.hpp"

#include "amflat/io/sample_spacing.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/math/falling_factorial.hpp"
#include "amflat/model/hover.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace amflat {
namespace {

// Two-point Hermite interpolation on u in [0, 1] matching N derivatives (0..N-1) at each
// end: p(u) = sum_j m_j u^j, j < 2N. The low coefficients come from u = 0 directly, the high
// ones from a constant N x N system at u = 1.
template <int N>
class Hermite {
 public:
  static const Hermite& instance() {
    static const Hermite h;
    return h;
  }
  // a, b: derivatives with respect to t at the ends; h: interval length. Writes d^n/dt^n at
  // u for n = 0..N-1.
  void evaluate(const double* a, const double* b, double h, double u, double* out) const {
    Eigen::Matrix<double, 2 * N, 1> m;
    Eigen::Matrix<double, N, 1> rhs;
    double hn = 1.0;
    for (int n = 0; n < N; ++n, hn *= h) {
      m[n] = a[n] * hn / falling_factorial(n, n);
      rhs[n] = b[n] * hn;
    }
    for (int n = 0; n < N; ++n)
      for (int j = n; j < N; ++j) rhs[n] -= falling_factorial(j, n) * m[j];
    m.template tail<N>() = high_inverse_ * rhs;
    double h_inv_n = 1.0;
    for (int n = 0; n < N; ++n, h_inv_n /= h) {
      double sum = 0.0;  // Horner in u over j >= n
      for (int j = 2 * N - 1; j >= n; --j) sum = sum * u + falling_factorial(j, n) * m[j];
      out[n] = sum * h_inv_n;
    }
  }

 private:
  Hermite() {
    Eigen::Matrix<double, N, N> A;
    for (int n = 0; n < N; ++n)
      for (int j = 0; j < N; ++j) A(n, j) = falling_factorial(N + j, n);
    high_inverse_ = A.inverse();
  }
  Eigen::Matrix<double, N, N> high_inverse_;
};

FlatOutputs held_at_rest(const FlatOutputs& sigma) {
  FlatOutputs rest = sigma;
  for (int d = 1; d < 5; ++d) rest.c[d].setZero();
  rest.yaw[1] = rest.yaw[2] = 0.0;
  rest.eta[1].setZero(rest.eta[0].size());
  rest.eta[2].setZero(rest.eta[0].size());
  return rest;
}

std::string time_text(double t) {
  std::ostringstream s;
  s.precision(17);
  s << t;
  return s.str();
}

}  // namespace

bool at_rest(const FlatOutputs& sigma, double tolerance) {
  for (int d = 1; d < 5; ++d)
    if (!(sigma.c[d].cwiseAbs().maxCoeff() <= tolerance)) return false;
  if (!(std::abs(sigma.yaw[1]) <= tolerance && std::abs(sigma.yaw[2]) <= tolerance)) return false;
  for (int d = 1; d < 3; ++d)
    if (sigma.eta[d].size() && !(sigma.eta[d].cwiseAbs().maxCoeff() <= tolerance)) return false;
  return true;
}

// ---- sampled ----

SampledFlatTrajectory::SampledFlatTrajectory(std::vector<FlatOutputSample> samples) : samples_(std::move(samples)) {
  if (samples_.size() < 2) throw std::invalid_argument("a flat-output trajectory needs at least 2 samples");
  dof_ = static_cast<int>(samples_.front().sigma.eta[0].size());
  for (std::size_t i = 0; i < samples_.size(); ++i) {
    const FlatOutputSample& s = samples_[i];
    for (int d = 0; d < 3; ++d)
      if (s.sigma.eta[d].size() != dof_)
        throw std::invalid_argument("sample at t = " + time_text(s.t) + " has a different joint count");
    if (i == 0) continue;
    // A payload change at an instant repeats its time: the state before it, then after it.
    const bool instant = s.t == samples_[i - 1].t && s.payload != samples_[i - 1].payload && i >= 2 &&
                         i + 1 < samples_.size() && samples_[i + 1].t > s.t && samples_[i - 2].t < s.t;
    if (!(s.t > samples_[i - 1].t) && !instant)
      throw std::invalid_argument("sample times must increase (t = " + time_text(s.t) +
                                  "; a time repeats once, at a payload change with samples before and after it)");
    // Rest within 1e-6 in SI units: file values are printed at finite precision.
    if (s.payload != samples_[i - 1].payload && !(at_rest(s.sigma, 1e-6) && at_rest(samples_[i - 1].sigma, 1e-6)))
      throw std::invalid_argument("payload changes at t = " + time_text(s.t) +
                                  " while moving: payload events must happen at hover (all derivatives zero)");
  }
}

FlatOutputs SampledFlatTrajectory::at(double t) const {
  if (t < samples_.front().t) return held_at_rest(samples_.front().sigma);
  if (t > samples_.back().t) return held_at_rest(samples_.back().sigma);
  if (t == samples_.back().t) return samples_.back().sigma;  // upper_bound finds no interval there
  const auto after = std::upper_bound(samples_.begin(), samples_.end(), t,
                                      [](double time, const FlatOutputSample& s) { return time < s.t; });
  const FlatOutputSample& s1 = *after;
  const FlatOutputSample& s0 = *(after - 1);
  if (s1.payload != s0.payload) return s0.sigma;  // at rest until the event
  const double h = s1.t - s0.t, u = (t - s0.t) / h;
  FlatOutputs out;
  for (int d = 0; d < 3; ++d) out.eta[d].resize(dof_);
  double a[5], b[5], v[5];
  for (int i = 0; i < 3; ++i) {
    for (int d = 0; d < 5; ++d) a[d] = s0.sigma.c[d][i], b[d] = s1.sigma.c[d][i];
    Hermite<5>::instance().evaluate(a, b, h, u, v);
    for (int d = 0; d < 5; ++d) out.c[d][i] = v[d];
  }
  for (int d = 0; d < 3; ++d) a[d] = s0.sigma.yaw[d], b[d] = s1.sigma.yaw[d];
  Hermite<3>::instance().evaluate(a, b, h, u, v);
  for (int d = 0; d < 3; ++d) out.yaw[d] = v[d];
  for (int j = 0; j < dof_; ++j) {
    for (int d = 0; d < 3; ++d) a[d] = s0.sigma.eta[d][j], b[d] = s1.sigma.eta[d][j];
    Hermite<3>::instance().evaluate(a, b, h, u, v);
    for (int d = 0; d < 3; ++d) out.eta[d][j] = v[d];
  }
  return out;
}

double SampledFlatTrajectory::payload_at(double t) const {
  const auto after = std::upper_bound(samples_.begin(), samples_.end(), t,
                                      [](double time, const FlatOutputSample& s) { return time < s.t; });
  return after == samples_.begin() ? samples_.front().payload : (after - 1)->payload;
}

std::vector<double> SampledFlatTrajectory::payload_events() const {
  std::vector<double> events;
  for (std::size_t i = 1; i < samples_.size(); ++i)
    if (samples_[i].payload != samples_[i - 1].payload) events.push_back(samples_[i].t);
  return events;
}

// ---- rest to rest ----

namespace {

// s(u) = 126u^5 - 420u^6 + 540u^7 - 315u^8 + 70u^9 and its derivatives with respect to u.
void smoothstep9(double u, double* s) {
  static const double coeff[10] = {0, 0, 0, 0, 0, 126, -420, 540, -315, 70};
  for (int n = 0; n < 5; ++n) {
    double sum = 0.0;
    for (int j = 9; j >= n; --j) sum = sum * u + falling_factorial(j, n) * coeff[j];
    s[n] = sum;
  }
}

// Peaks over [0, 1]: |s'| at u = 1/2, |s''| where s''' = 0, u = (1 - 1/sqrt(7)) / 2.
const double kSmoothstepPeakRate = 630.0 / 256.0;
const double kSmoothstepPeakAcceleration = 2520.0 * std::pow(6.0 / 7.0, 3) / (64.0 * std::sqrt(7.0));

}  // namespace

RestToRestTrajectory::RestToRestTrajectory(std::vector<Piece> pieces) : pieces_(std::move(pieces)) {
  if (pieces_.empty()) throw std::invalid_argument("a rest-to-rest trajectory needs at least one piece");
  const int k = static_cast<int>(pieces_.front().from.eta.size());
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const Piece& p = pieces_[i];
    if (!(p.t1 > p.t0)) throw std::invalid_argument("piece " + std::to_string(i) + " has no duration");
    if (i > 0 && p.t0 != pieces_[i - 1].t1) throw std::invalid_argument("pieces must be contiguous in time");
    if (p.from.eta.size() != k || p.to.eta.size() != k) throw std::invalid_argument("joint counts differ");
    // At a payload change only the CoM may differ (it shifts with the new mass).
    if (p.from.payload != p.to.payload && (p.from.yaw != p.to.yaw || p.from.eta != p.to.eta))
      throw std::invalid_argument("piece " + std::to_string(i) + ": payload changes within a move");
    if (p.from.payload != p.to.payload) events_.push_back(0.5 * (p.t0 + p.t1));
  }
}

int RestToRestTrajectory::dof() const { return static_cast<int>(pieces_.front().from.eta.size()); }

FlatOutputs RestToRestTrajectory::at(double t) const {
  FlatOutputs out;
  const int k = dof();
  for (int d = 0; d < 3; ++d) out.eta[d].setZero(k);
  for (int d = 0; d < 5; ++d) out.c[d].setZero();
  out.yaw = {0.0, 0.0, 0.0};
  auto hold = [&](const FlatHoverPoint& p) {
    out.c[0] = p.c_W;
    out.yaw[0] = p.yaw;
    out.eta[0] = p.eta;
    return out;
  };
  if (!(t > start_time())) return hold(pieces_.front().from);
  if (!(t < end_time())) return hold(pieces_.back().to);
  const auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t,
                                   [](double time, const Piece& p) { return time < p.t1; });
  const Piece& p = *it;
  if (p.from.payload != p.to.payload) return hold(t < 0.5 * (p.t0 + p.t1) ? p.from : p.to);
  const double h = p.t1 - p.t0;
  double s[5];
  smoothstep9((t - p.t0) / h, s);
  double scale = 1.0;
  for (int d = 0; d < 5; ++d, scale /= h) {
    const double f = d == 0 ? s[0] : s[d] * scale;
    out.c[d] = (d == 0 ? p.from.c_W : Eigen::Vector3d::Zero()) + f * (p.to.c_W - p.from.c_W);
    if (d < 3) {
      out.yaw[d] = (d == 0 ? p.from.yaw : 0.0) + f * (p.to.yaw - p.from.yaw);
      // In place (no temporaries: this runs at every control update); from zero, not
      // assigned, for d > 0, so that a -0 stays +0 as before.
      if (d == 0) out.eta[d] = p.from.eta;
      out.eta[d] += f * (p.to.eta - p.from.eta);
    }
  }
  return out;
}

double RestToRestTrajectory::payload_at(double t) const {
  double payload = pieces_.front().from.payload;
  for (const Piece& p : pieces_)
    if (p.from.payload != p.to.payload && t >= 0.5 * (p.t0 + p.t1)) payload = p.to.payload;
  return payload;
}

// ---- piecewise polynomials ----

PolynomialFlatTrajectory::PolynomialFlatTrajectory(PiecewisePolynomial com, PiecewisePolynomial angles,
                                                   std::vector<double> knot_payloads)
    : com_(std::move(com)), angles_(std::move(angles)), payloads_(std::move(knot_payloads)) {
  if (com_.channels() != 3 || angles_.channels() < 1) throw std::invalid_argument("need 3 CoM channels and 1 + k angles");
  if (com_.knots() != angles_.knots()) throw std::invalid_argument("the CoM and angle polynomials need the same knots");
  if (payloads_.size() != com_.knots().size()) throw std::invalid_argument("need one payload per knot");
}

FlatOutputs PolynomialFlatTrajectory::at(double t) const {
  const double tc = std::clamp(t, start_time(), end_time());
  const FlatOutputs out = at(com_.segment_at(tc), tc);
  return t == tc ? out : held_at_rest(out);
}

FlatOutputs PolynomialFlatTrajectory::at(int s, double t) const {
  FlatOutputs out;
  Eigen::MatrixXd c, a;
  com_.derivatives(s, t, 4, c);
  angles_.derivatives(s, t, 2, a);
  for (int d = 0; d < 5; ++d) out.c[d] = c.col(d);
  for (int d = 0; d < 3; ++d) {
    out.yaw[d] = a(0, d);
    out.eta[d] = a.col(d).tail(a.rows() - 1);
  }
  return out;
}

double PolynomialFlatTrajectory::payload_at(double t) const {
  const std::vector<double>& knots = com_.knots();
  const auto after = std::upper_bound(knots.begin(), knots.end(), t);
  return after == knots.begin() ? payloads_.front() : payloads_[std::min<std::size_t>(after - knots.begin() - 1, payloads_.size() - 1)];
}

std::vector<double> PolynomialFlatTrajectory::payload_events() const {
  std::vector<double> events;
  for (std::size_t i = 1; i < payloads_.size(); ++i)
    if (payloads_[i] != payloads_[i - 1]) events.push_back(com_.knots()[i]);
  return events;
}

std::vector<FlatOutputSample> sample_flat_outputs(const PolynomialFlatTrajectory& trajectory, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("the sampling interval must be positive");
  const std::vector<double>& knots = trajectory.com().knots();
  std::vector<double> bounds = trajectory.payload_events();
  bounds.insert(bounds.begin(), trajectory.start_time());
  bounds.push_back(trajectory.end_time());
  auto knot_index = [&](double t) {
    return static_cast<int>(std::lower_bound(knots.begin(), knots.end(), t) - knots.begin());
  };
  std::vector<FlatOutputSample> samples;
  for (std::size_t p = 0; p + 1 < bounds.size(); ++p) {
    const double a = bounds[p], b = bounds[p + 1];
    // The phase's own segments: at its ends the side within it (the CoM jumps at a change).
    const int first = knot_index(a), last = std::max(first, knot_index(b) - 1);
    if (!(b > a)) continue;  // a change at the very end: nothing of the new payload to sample
    const double payload = trajectory.payload_at(a);
    const long steps = uniform_steps(b - a, dt);
    const double step = (b - a) / static_cast<double>(steps);
    for (long i = 0; i <= steps; ++i) {
      const double t = i == steps ? b : a + static_cast<double>(i) * step;
      const int segment = std::clamp(trajectory.com().segment_at(t), first, last);
      samples.push_back({t, trajectory.at(segment, t), payload});
    }
  }
  return samples;
}

PolynomialFlatTrajectory minimum_snap_trajectory(const std::vector<FlatKnot>& knots, const std::vector<double>& durations,
                                                 double t0) {
  if (knots.size() != durations.size() + 1) throw std::invalid_argument("need one more knot than segments");
  MinimumDerivativeProblem com, angles;
  com.t0 = angles.t0 = t0;
  com.durations = angles.durations = durations;
  angles.cost_order = 3;
  angles.continuity = angles.rest_order = 2;
  std::vector<double> payloads;
  for (std::size_t i = 0; i < knots.size(); ++i) {
    const FlatKnot& k = knots[i];
    if (i > 0 && k.payload != knots[i - 1].payload && !k.rest)
      throw std::invalid_argument("knot " + std::to_string(i) + ": a payload change needs a rest knot");
    com.values_before.push_back(k.c_before);
    com.values_after.push_back(k.c_after);
    Eigen::VectorXd a(1 + k.eta.size());
    a << k.yaw, k.eta;
    angles.values_before.push_back(a);
    com.rest.push_back(k.rest);
    angles.rest.push_back(k.rest);
    payloads.push_back(k.payload);
  }
  return PolynomialFlatTrajectory(minimum_derivative_fit(com), minimum_derivative_fit(angles), payloads);
}

RestToRestTrajectory task_rest_to_rest(const Scene& scene, const TaskTrajectoryOptions& options) {
  Model model = make_model(scene);
  std::vector<const TaskPoint*> points = {&scene.task.start};
  for (const TaskPoint& via : scene.task.via) points.push_back(&via);
  points.push_back(&scene.task.goal);

  auto hover_point = [&](const TaskPoint& point, double payload) {
    set_payload_mass(model, payload);
    FlatHoverPoint h;
    h.c_W = system_com_W(model, hover_state(point));
    h.yaw = point.yaw;
    h.eta = point.q;
    h.payload = payload;
    return h;
  };
  const double s1 = kSmoothstepPeakRate, s2 = kSmoothstepPeakAcceleration;
  std::vector<RestToRestTrajectory::Piece> pieces;
  double t = 0.0, payload = scene.task.payload;
  FlatHoverPoint from = hover_point(*points[0], payload);
  for (std::size_t i = 1; i < points.size(); ++i) {
    FlatHoverPoint to = hover_point(*points[i], payload);
    // The short way round, from the unwrapped yaw reached so far.
    to.yaw = from.yaw + std::remainder(points[i]->yaw - from.yaw, 2.0 * M_PI);
    double duration = options.min_move_time;
    duration = std::max(duration, std::sqrt(s2 * (to.c_W - from.c_W).norm() / options.max_acceleration));
    duration = std::max(duration, s1 * std::abs(to.yaw - from.yaw) / options.max_yaw_rate);
    for (int j = 0; j < model.dof(); ++j)
      duration = std::max(duration, s1 * std::abs(to.eta[j] - from.eta[j]) /
                                        (options.joint_rate_fraction * model.joints[j].limits.dq_max));
    // Whole kMaxSampleSpacing: files sampled that far apart end on a sample.
    duration = std::ceil(duration / kMaxSampleSpacing - 1e-9) * kMaxSampleSpacing;
    pieces.push_back({t, t + duration, from, to});
    t += duration;
    from = to;
    if (i + 1 < points.size()) {
      const double next_payload = points[i]->payload.value_or(payload);
      FlatHoverPoint after = hover_point(*points[i], next_payload);
      after.yaw = from.yaw;
      pieces.push_back({t, t + options.dwell, from, after});
      t += options.dwell;
      from = after;
      payload = next_payload;
    }
  }
  return RestToRestTrajectory(std::move(pieces));
}

}  // namespace amflat
