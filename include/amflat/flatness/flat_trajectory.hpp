// Desired flat outputs as functions of time: what the tracker follows and the planner emits.
#pragma once

#include "amflat/flatness/flat_output_file.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/flatness/piecewise_polynomial.hpp"
#include "amflat/model/model.hpp"
#include "amflat/scene/scene.hpp"

#include <memory>
#include <vector>

namespace amflat {

class FlatTrajectory {
 public:
  virtual ~FlatTrajectory() = default;
  virtual int dof() const = 0;
  virtual double start_time() const = 0;  // s
  virtual double end_time() const = 0;    // s
  // The flat outputs at t (CoM in W, yaw, joint angles, with derivatives); outside
  // [start, end] the nearer end point at rest (its derivatives zero).
  virtual FlatOutputs at(double t) const = 0;
  // kg carried at t; a payload change takes effect at its event time.
  virtual double payload_at(double t) const = 0;
  virtual std::vector<double> payload_events() const = 0;  // s, ascending
};

// True when every derivative of c, yaw and eta is below `tolerance` (SI units).
bool at_rest(const FlatOutputs& sigma, double tolerance = 1e-9);

// Flat-output samples (`amflat flatmap` files) interpolated piecewise by Hermite polynomials
// that match every sampled derivative at both ends of each interval: degree 9 in c (c to
// c^(4): thrust, body rates and torques stay continuous) and degree 5 in yaw and eta.
// A payload change (a sample whose payload differs from the previous one) must happen at
// rest: the interval before it holds its first sample and the CoM jumps at the event. The
// change may be an instant: two samples at one time, the state before it and after it.
class SampledFlatTrajectory final : public FlatTrajectory {
 public:
  // Throws std::invalid_argument: fewer than 2 samples, times not increasing, a joint count
  // that differs between samples, a payload change while moving.
  explicit SampledFlatTrajectory(std::vector<FlatOutputSample> samples);

  int dof() const override { return dof_; }
  double start_time() const override { return samples_.front().t; }
  double end_time() const override { return samples_.back().t; }
  FlatOutputs at(double t) const override;
  double payload_at(double t) const override;
  std::vector<double> payload_events() const override;

 private:
  std::vector<FlatOutputSample> samples_;
  int dof_ = 0;
};

// Hover configuration of the flat outputs: CoM in W (m), yaw (rad), joints (rad), payload (kg).
struct FlatHoverPoint {
  Eigen::Vector3d c_W = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::VectorXd eta;
  double payload = 0.0;
};

// Straight rest-to-rest moves between hover points, each along the degree-9 smoothstep
// s(u) = 126u^5 - 420u^6 + 540u^7 - 315u^8 + 70u^9 (derivatives 1..4 zero at both ends).
class RestToRestTrajectory final : public FlatTrajectory {
 public:
  struct Piece {
    double t0 = 0.0, t1 = 0.0;  // s; t1 == t0 is not allowed
    FlatHoverPoint from, to;    // from == to: a dwell; payload changes at a dwell's midpoint
  };
  // Throws std::invalid_argument on non-contiguous or empty pieces, or a payload change
  // within a move.
  explicit RestToRestTrajectory(std::vector<Piece> pieces);

  int dof() const override;
  double start_time() const override { return pieces_.front().t0; }
  double end_time() const override { return pieces_.back().t1; }
  FlatOutputs at(double t) const override;
  double payload_at(double t) const override;
  std::vector<double> payload_events() const override { return events_; }
  const std::vector<Piece>& pieces() const { return pieces_; }

 private:
  std::vector<Piece> pieces_;
  std::vector<double> events_;
};

// Flat outputs as piecewise polynomials: the CoM (3 channels, continuous to c^(4)) and
// [yaw, eta] (1 + k channels, continuous to the 2nd derivative) on the same knots; the
// payload changes at knots (which must be at rest), the CoM jumping there.
class PolynomialFlatTrajectory final : public FlatTrajectory {
 public:
  // knot_payloads[i]: kg from knot i on. Throws std::invalid_argument on mismatched knots.
  PolynomialFlatTrajectory(PiecewisePolynomial com, PiecewisePolynomial angles, std::vector<double> knot_payloads);

  int dof() const override { return angles_.channels() - 1; }
  double start_time() const override { return com_.start_time(); }
  double end_time() const override { return com_.end_time(); }
  FlatOutputs at(double t) const override;
  // Within segment s (t clamped to it): at a knot, either neighbour's side.
  FlatOutputs at(int segment, double t) const;
  double payload_at(double t) const override;
  std::vector<double> payload_events() const override;
  const PiecewisePolynomial& com() const { return com_; }
  const PiecewisePolynomial& angles() const { return angles_; }

 private:
  PiecewisePolynomial com_, angles_;
  std::vector<double> payloads_;
};

// A knot of a flat trajectory: the CoM just before and just after it (they differ at a
// payload change), yaw and joints, the payload from it on, and whether it is a hover.
struct FlatKnot {
  Eigen::Vector3d c_before = Eigen::Vector3d::Zero(), c_after = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::VectorXd eta;
  double payload = 0.0;
  bool rest = false;
};

// Minimum snap in the CoM and minimum jerk in yaw and joints through the knots (degree 9),
// with the given segment durations. Throws std::invalid_argument (see minimum_derivative_fit).
PolynomialFlatTrajectory minimum_snap_trajectory(const std::vector<FlatKnot>& knots, const std::vector<double>& durations,
                                                 double t0 = 0.0);

// The flat outputs as file samples (plan's flat.csv): each payload phase, from one payload
// change to the next, on a uniform grid of its own, dt' = T_phase / ceil(T_phase / dt), that
// ends at the phase's end; a payload change is an instant, its time written twice (the
// hover before it with the old payload, then after it with the new). Without payload changes
// the times are the trajectory file's (sample_trajectory). Throws std::invalid_argument for
// dt <= 0.
std::vector<FlatOutputSample> sample_flat_outputs(const PolynomialFlatTrajectory& trajectory, double dt);

struct TaskTrajectoryOptions {
  double max_acceleration = 0.2 * 9.81;  // m/s^2, peak CoM acceleration of a move
  double max_yaw_rate = 0.5;             // rad/s
  double joint_rate_fraction = 0.5;      // peak joint rate as a fraction of its limit
  double min_move_time = 2.0;            // s
  double dwell = 1.0;                    // s of hover at each via point (payload change mid-way)
};

// The scene's task flown as straight rest-to-rest moves of the CoM, yaw and joints between
// start, via points and goal (no collision avoidance: the planner's job), each yaw turn the
// short way. Move times are the shortest that keep the peaks within the options, rounded up
// to whole kMaxSampleSpacing (the trajectory file's largest spacing) so that files sampled
// that far apart end on a sample.
RestToRestTrajectory task_rest_to_rest(const Scene& scene, const TaskTrajectoryOptions& options = {});

}  // namespace amflat
