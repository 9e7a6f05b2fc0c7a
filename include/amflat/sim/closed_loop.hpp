// Closed-loop tracking (`amflat track`): the CLF-QP controller at a fixed rate on the
// independent rigid-body plant, whose thrust chain T, T_dot is integrated exactly under the
// controller's T_ddot command.
//
// Hold of the command between updates:
//   ZeroOrder:             u(t) = u_k (the paper); the feedforward's change within a period
//                          is then missing, a tracking floor of about G_v u_ff' Delta / 2;
//   FirstOrderFeedforward: u(t) = u_k + u_ff'(t_k) (t - t_k), the feedback correction held and
//                          the feedforward ramped with its slope over the period (taken from
//                          the flatness map at t_k and t_k + Delta), as an actuator interface
//                          with setpoint ramps does; tracking is then exact to O(Delta^2).
#pragma once

#include "amflat/control/clf_qp.hpp"
#include "amflat/flatness/flat_trajectory.hpp"
#include "amflat/io/sample_spacing.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rotor_actuation.hpp"
#include "amflat/sim/tracking_summary.hpp"

#include <array>
#include <optional>
#include <utility>
#include <vector>

namespace amflat {

enum class InputHold { ZeroOrder, FirstOrderFeedforward };
const char* to_string(InputHold hold);

// Wind on the base: a mean wind plus a gust, each axis of the gust a first-order
// Gauss-Markov process (white noise through 1 / (gust_time s + 1), the low-frequency shape of
// Dryden's spectrum) of standard deviation gust_std, drawn once per control period; the drag
// F = 1/2 rho C_d A |w - v| (w - v) acts at the base origin, v its velocity.
struct Wind {
  Eigen::Vector3d mean_W = Eigen::Vector3d::Zero();  // m/s
  double gust_std = 0.0;      // m/s, per axis
  double gust_time = 1.0;     // s, the gust's correlation time
  double drag_area = 0.0;     // C_d A, m^2 (0: no force)
  double air_density = 1.225; // kg/m^3
  // The drag acts whenever there is an area: in still air it is the flight's own.
  bool any() const { return drag_area > 0.0; }
};

// Standard deviations of white noise on each measurement the controller reads.
struct SensorNoise {
  double position = 0.0;    // m
  double attitude = 0.0;    // rad, about each body axis
  double velocity = 0.0;    // m/s
  double rate = 0.0;        // rad/s, body rates
  double joint = 0.0;       // rad
  double joint_rate = 0.0;  // rad/s
  std::array<double, 6> values() const { return {position, attitude, velocity, rate, joint, joint_rate}; }
  static SensorNoise from_values(const std::array<double, 6>& v) { return {v[0], v[1], v[2], v[3], v[4], v[5]}; }
};

struct Disturbances {
  double mass_error = 0.0;        // the plant's masses, inertias and payload are (1 + mass_error) times the model's
  // Per body [base, link 1..k], overriding mass_error: the plant's mass and inertia about the
  // CoM are (1 + error) times the model's; empty: mass_error for each.
  std::vector<double> body_mass_errors, body_inertia_errors;
  std::optional<double> payload_mass_error;  // the payload's (default: mass_error)
  Eigen::Vector3d base_com_offset_B = Eigen::Vector3d::Zero();  // m: the plant base's CoM, moved in B
  bool unknown_payload = false;   // the controller keeps the initial payload mass throughout
  Eigen::VectorXd initial_offset;  // [dx, dy, dz (m), dyaw (rad), dq_1..dq_k (rad)] on the plant's start
  SensorNoise noise;
  Wind wind;
  // s: first-order lags behind the command of the rotors (their thrusts, hence the thrust
  // and the base torques) and of the joint drives' torques; 0: none.
  double motor_lag = 0.0;
  double joint_lag = 0.0;
  bool control_delay = false;      // each command is applied one control period late
  unsigned seed = 1;               // of the noise and the gust
};

struct ClosedLoopOptions {
  double control_rate = 1000.0;  // Hz
  // RK4 steps of the plant per control period: one 1 ms step agrees with four to 3e-13 m on
  // the planned scenes.
  int substeps = 1;
  InputHold hold = InputHold::FirstOrderFeedforward;
  double hold_time = 0.0;        // s of hover at the trajectory's end point after it ends
  // rad/s: bandwidth of the CoM acceleration-bias observer that removes the steady offset a
  // mass error leaves; 0 turns it off (the paper's controller has none).
  double observer_bandwidth = 20.0;
  // rad/s: the bias of v, the controller's input channel (VBiasObserver: a torque on the
  // base, the sag of a link's or the payload's mass error); 0 turns it off; at most rate / 5
  // (a lower control rate lowers it).
  double v_observer_bandwidth = 60.0;
  double output_dt = kMaxSampleSpacing;       // s between recorded samples (whole periods, rounded down); the run
                                 // lasts whole output intervals, hovering at the end if needed
  TrackingTolerances tolerances;
};

// One recorded instant.
struct ClosedLoopSample {
  TrajectorySample actual;  // the plant's state and accelerations, and the input applied at t
  FlatOutputs desired;
  TrackingErrors errors;
  double thrust_dot = 0.0;   // N/s, the thrust chain's state
  double thrust_ddot = 0.0;  // N/s^2, commanded
  double V = 0.0, V_dot = 0.0, slack = 0.0;
  bool clf_active = false, saturated = false;
};

struct ClosedLoopResult {
  std::vector<ClosedLoopSample> samples;  // every output_dt
  std::vector<UpdateRecord> updates;      // every control update
  TrackingSummary summary;
};

// The desired outputs at every update of a run and their flatness map under the controller's
// nominal model, as simulate_closed_loop computes them: they depend on the trajectory, the
// model and the run's timing alone, not on the disturbances, so the trials of one plan share
// them (a tenth of each run's time) instead of each computing them again.
struct DesiredSchedule {
  double control_rate = 0.0, hold_time = 0.0, output_dt = 0.0;  // the options it was built for
  // [i], i = 0 .. n_updates + 1: the outputs at update i's time and their map with the
  // payload in effect before update i's payload event (the one the controller maps ahead with).
  std::vector<FlatOutputs> outputs;
  std::vector<FlatnessMap> maps;
  std::vector<std::pair<long, FlatnessMap>> event_maps;  // (update i, its map after i's payload event)
};
DesiredSchedule desired_schedule(const Model& model, const FlatTrajectory& desired, const ClosedLoopOptions& options);

// Throws std::invalid_argument on bad options (e.g. a rate below 100 Hz, more than 2e6
// updates) or a trajectory whose joint count differs from the model's; a divergence or a
// singular state ends the run early and is reported in the summary (completed = false),
// never thrown. The thrust chain saturates at the thrust bounds (reported). Times are the
// trajectory's.
// With `schedule` (desired_schedule of the same model, trajectory and options; not with an
// unknown payload) the desired outputs and their maps are read from it: the same result.
ClosedLoopResult simulate_closed_loop(const Model& model, const FlatTrajectory& desired, const ClfQpOptions& controller,
                                      const ClosedLoopOptions& options, const Disturbances& disturbances = {},
                                      const DesiredSchedule* schedule = nullptr);

// The plant's model under the disturbances' mass, inertia and CoM errors (the payload as
// the model carries it).
Model disturbed_model(const Model& model, const Disturbances& disturbances);

// What the rotors give for a commanded wrench w = (T, tau_B): w itself where they can; beyond
// their reach, the wrench of the rotor thrusts within their ranges that come closest to w
// (least squares over the box: a mixer's saturation, continuous at the reachable set's
// boundary, where clipping an unconstrained allocation is not).
Eigen::Vector4d rotor_saturated_wrench(const RotorActuation& rotors, const Eigen::Vector4d& w);

}  // namespace amflat
