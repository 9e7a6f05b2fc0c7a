// Figures of a closed-loop run: per-channel errors, the tube, peak inputs against limits,
// the CLF's slack and the measured decay, and the verdict with its reasons.
#pragma once

#include "amflat/control/clf_qp.hpp"
#include "amflat/model/model.hpp"

#include <optional>
#include <string>
#include <vector>

namespace amflat {

struct TrackingTolerances {
  double position = 0.01;  // m, CoM position per axis
  double angle = 0.01;     // rad, yaw and each joint
  double slack = 1e-9;     // CLF slack (V_dot units, relative to max(1, V)) that counts as relaxed
};

// One control update, for the summary and for tests of the decay.
struct UpdateRecord {
  double t = 0.0;
  double V = 0.0, V_dot = 0.0, slack = 0.0;
  bool clf_active = false, saturated = false, qp_ok = true;
  bool payload_event = false;   // the payload changed at this update
  bool thrust_clipped = false;  // the thrust chain hit a thrust bound since the last update
  TrackingErrors errors;
  Eigen::VectorXd u_de;     // [tau_L, T_ddot, tau_B] commanded at t
  double thrust = 0.0;      // N at t (the thrust chain's state)
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  // m/s, base origin
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();  // rad/s
  Eigen::VectorXd q, dq;
  bool rotors_saturated = false;  // the command's (T, tau_B) was beyond the rotors: applied clipped per rotor
};

struct ChannelError {
  std::string name, unit;
  double rms = 0.0, max = 0.0, final = 0.0;  // |error|
};

// An actuator limit of the LimitSet (thrust, rotors, torques) over the run, by its name.
struct InputPeak {
  std::string name, unit;
  double peak = 0.0;   // largest |value| (a lower bound, thrust_min or rotorI_min: the smallest value)
  double limit = 0.0;  // its bound
  double time = 0.0;   // s
  bool lower_bound = false;  // the limit bounds the value from below
  double usage = 0.0;  // of the limit, as the audit's ConstraintMargin::usage
};

struct TrackingSummary {
  bool completed = true;   // false: diverged, singular, or the QP failed to solve
  std::string failure;     // why not completed
  double duration = 0.0;   // s simulated
  std::vector<ChannelError> channels;
  std::optional<double> tube_entry_time;  // s (the trajectory's time): inside from then to the end
  std::vector<InputPeak> peaks;
  // The state limits (tilt, body rates, speed, joint angles and rates) the same way.
  std::vector<InputPeak> state_limits;
  double max_slack = 0.0, max_slack_time = 0.0;
  int relaxed_updates = 0;         // updates whose CLF constraint needed the slack
  int thrust_clipped_updates = 0;  // updates at which the thrust had hit a bound
  int saturated_updates = 0;
  int rotor_saturated_updates = 0;  // updates whose command the rotors could not produce
  int updates = 0;
  double guaranteed_rate = 0.0;    // 1/s, the CLF's
  // The transient: from the start to the first payload event, the end, or V below 1e-6 V0.
  std::optional<double> measured_rate;  // 1/s, least-squares fit of -d ln V / dt over it
  std::optional<double> decay_excess;   // max of ln(V / V0) + rate (t - t0) over it: > 0 is slower than guaranteed
  double decay_excess_time = 0.0;
  bool feasible = false;
  bool feasible_limits = true;  // tilt, body rates, speed and the joints' limits held over the run
  std::vector<std::string> findings;   // human-readable, one per problem or notable figure
};

TrackingSummary summarize_tracking(const Model& model, const Clf& clf, const ClfQpOptions& controller,
                                   const std::vector<UpdateRecord>& updates, const TrackingTolerances& tolerances);

}  // namespace amflat
