// The CLF-QP tracking controller of the paper's Section VI on the dynamically extended
// system (T, T_dot states; u_de = [tau_L (k), T_ddot, tau_x, tau_y, tau_z] the input):
//
//   minimize    objective(u) + w delta + 1/2 rho delta^2
//   subject to  LfV + LgV (f_v + G_v u - sigma_d^(r)) <= -rate V + nu delta,   delta >= 0,
//               |tau_L,i| <= tau_max_i,  |tau_B,j| <= base_torque_max_j,
//               T_ddot within the thrust barrier (T stays in [thrust_min, thrust_max]),
//               |T_ddot| <= thrust_ddot_max (optional),
//               q_ddot within the joint-limit barrier (q stays in [q_min, q_max]),
//               with rotors: (T, tau_B) within their reachable set at the measured T,
//
// with one of three objectives:
//   paper:       ||f_v + G_v u||^2, the minimum-norm v of the paper;
//   feedforward: ||u - u_ff||^2, u_ff the flatness map's input along the desired trajectory;
//   feedback:    ||u - u_fl||^2, u_fl = G_v^{-1} (sigma_d^(r) + mu - f_v) the feedback-
//                linearizing input with the CARE's gain mu = -(1/eps) G^T P S h, which meets
//                the CLF decay by itself, so the QP only departs from it at the limits.
// The first two are "lazy": they act only when V would decay slower than the rate, so
// disturbances that the rate tolerates (sampling, model error) accumulate up to it; the
// third corrects every error at the CLF's full bandwidth (the default). The slack delta keeps the QP feasible
// when the limits do not allow the decay; its linear weight makes the penalty exact (delta = 0
// whenever the decay is achievable within the limits). The CLF row is normalized by
// nu = ||LgV G_v|| so that delta is in input units.
//
// The thrust barrier is the exponential control barrier function of the second-order
// thrust chain: T_ddot <= lambda^2 (T_max - T) - 2 lambda T_dot, and the mirror image at
// T_min; it keeps T within its bounds in continuous time and is always feasible.
#pragma once

#include "amflat/control/clf.hpp"
#include "amflat/control/dense_qp.hpp"
#include "amflat/flatness/dynamic_extension.hpp"
#include "amflat/flatness/flatness_map.hpp"
#include "amflat/flatness/inverse_map.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rotor_actuation.hpp"

#include <Eigen/LU>

#include <limits>
#include <optional>

namespace amflat {

enum class QpObjective { MinimumNormV, Feedforward, FeedbackLinearizing };
const char* to_string(QpObjective objective);

// Defaults: the default tuning below.
struct ClfQpOptions {
  ClfOptions clf{TrackedOutput::Position, {}, 0.1};
  QpObjective objective = QpObjective::FeedbackLinearizing;
  double slack_weight = 1e8;           // w, per unit of delta (input units)
  double slack_regularization = 1.0;   // rho, keeps the QP strictly convex
  double thrust_barrier_rate = 40.0;   // lambda, 1/s
  double thrust_ddot_max = std::numeric_limits<double>::infinity();  // N/s^2
  // Joint-limit barrier (the same exponential CBF as the thrust's, on each joint angle).
  double joint_barrier_rate = 20.0;  // 1/s
  // m: the tracked p channel's lowest error (the CoM position, or the momentum over m_t) is
  // closed as if at most this far (the reference translated towards the robot); 0: off.
  double error_saturation = 0.2;
};

// The paper's defaults: momentum output, Q = I, eps = 1, the minimum-norm-v objective.
ClfQpOptions paper_clf_qp_options();
// The default tuning: CoM position output, Q = I, eps = 0.1, the feedback objective.
// See README ("Tracking").
ClfQpOptions default_clf_qp_options();

// What the controller measures: the rigid-body state and its own thrust states.
struct ExtendedMeasurement {
  RigidBodyState state;
  double thrust = 0.0;      // N
  double thrust_dot = 0.0;  // N/s
  // m/s^2, in W: the CoM acceleration the thrust does not explain (a mass error, an unknown
  // payload, a steady force), as estimated by an AccelerationBiasObserver; added to the
  // thrust-inferred c'' in h.
  Eigen::Vector3d com_acceleration_bias = Eigen::Vector3d::Zero();
  // The bias of v = [p^(r), yaw'', q_ddot] (p = m_t c, or m_t c_dot with the momentum
  // output) that the model does not explain: a body torque from a CoM offset, a link's or the
  // payload's mass error, joint friction; as estimated by a VBiasObserver, added to the
  // model's drift f_v. Empty: none.
  Eigen::VectorXd v_bias;
};

// Estimates the CoM acceleration bias from the CoM velocity the kinematics measure and the
// acceleration the model infers from the thrust, T R e3 / m_t - g e3: a second-order
// observer, v_hat' = a_model + a_hat + 2 w (v - v_hat), a_hat' = w^2 (v - v_hat), with
// both poles at -w; discretized with the trapezoidal rule on a_model between updates.
class AccelerationBiasObserver {
 public:
  explicit AccelerationBiasObserver(double bandwidth) : w_(bandwidth) {}
  // First call: initializes on v. Then: advances by dt to the new measurement v (m/s) with
  // the model acceleration at the new update (m/s^2). Returns the bias estimate.
  const Eigen::Vector3d& update(double dt, const Eigen::Vector3d& v, const Eigen::Vector3d& a_model);
  const Eigen::Vector3d& bias() const { return bias_; }

 private:
  double w_;
  bool started_ = false;
  Eigen::Vector3d v_hat_ = Eigen::Vector3d::Zero(), bias_ = Eigen::Vector3d::Zero(), a_model_ = Eigen::Vector3d::Zero();
};

// The same observer on v: its measured integral [p^(r-1), yaw', dq] (ClfQpCommand::
// v_integral) against the model's v for the command applied over the last period
// (ClfQpCommand::v_model): x_hat' = v_model + b + 2 w (x - x_hat), b' = w^2 (x - x_hat).
// It removes steady errors the CoM observer cannot see (a torque on the base tilts it, and
// the thrust's explanation tilts with it), integral action on the joints in effect.
class VBiasObserver {
 public:
  explicit VBiasObserver(double bandwidth) : w_(bandwidth) {}
  // First call: initializes on x. Then: advances by dt under v_model to the new measured x.
  // Returns the bias estimate.
  const Eigen::VectorXd& update(double dt, const Eigen::VectorXd& x, const Eigen::VectorXd& v_model);
  // A period whose input the model does not know (clipped by the actuators): the estimate
  // restarts from x, the bias held.
  void hold(const Eigen::VectorXd& x) { x_hat_ = x; }
  const Eigen::VectorXd& bias() const { return bias_; }

 private:
  double w_;
  Eigen::VectorXd x_hat_, bias_;
};

// The model's thrust-inferred CoM acceleration T R_WB e3 / m_t - g e3 (m/s^2, W).
Eigen::Vector3d thrust_com_acceleration(const Model& model, const Eigen::Matrix3d& R_WB, double thrust);

struct ClfQpCommand {
  bool ok = false;              // false: singular measurement or QP failure (u_de = u_ff within the limits)
  Singularity singularity = Singularity::None;
  QpResult::Status qp_status = QpResult::Status::Optimal;
  ExtendedInputVector u_de;     // [tau_L, T_ddot, tau_B]
  ExtendedInputVector u_ff;     // the feedforward at this instant
  ErrorVector h;                // the output error, h's layout (clf.hpp)
  double V = 0.0;
  double V_dot = 0.0;           // LfV + LgV mu at the command, 1/s V units (predicted)
  double slack = 0.0;           // the CLF violation nu delta allowed, in V_dot units
  bool clf_active = false;      // the CLF row binds
  bool saturated = false;       // a torque, thrust barrier or T_ddot bound binds
  // v = [p^(r), yaw'', q_ddot] the model predicts under u_de (f_v + G_v u_de, without
  // v_bias), and the measured [p^(r-1), yaw', dq] at this update: the VBiasObserver's inputs.
  // Empty when the command failed.
  ExtendedInputVector v_model, v_integral;
};

// The error channels of the tracker, for reports: CoM position (m), momentum (kg m/s),
// yaw and joints (rad).
struct TrackingErrors {
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       // c - c_d
  Eigen::Vector3d momentum = Eigen::Vector3d::Zero();  // p_e - p_e,d
  double yaw = 0.0;
  Eigen::VectorXd joints;
};

// The errors of a rigid-body state from its kinematics (never singular): the system CoM
// and linear momentum of `model` against the desired c, m_t c_dot; yaw within pi of the
// desired; joints.
TrackingErrors tracking_errors(const Model& model, const RigidBodyState& state, const FlatOutputs& desired);

class ClfQpController {
 public:
  // `model` is the controller's belief (it may differ from the plant's). Throws
  // std::invalid_argument on bad options.
  ClfQpController(const Model& model, const ClfQpOptions& options);

  // One update at time t. `desired` and `desired_map` are the flat outputs at t and their
  // image under the flatness map of this controller's model.
  ClfQpCommand update(const ExtendedMeasurement& x, const FlatOutputs& desired, const FlatnessMap& desired_map);
  // The model's v = f_v + G_v u (without the measured bias) at the last successful update for
  // an input u_de: what an input held after that update makes of v. Empty before any.
  ExtendedInputVector model_v(const ExtendedInputVector& u_de) const;

  void set_payload_mass(double payload_kg);
  const Model& model() const { return model_; }
  const Clf& clf() const { return clf_; }
  const ClfQpOptions& options() const { return options_; }

 private:
  Model model_;
  ClfQpOptions options_;
  Clf clf_;
  std::optional<RotorActuation> rotors_;  // the model's rotors: their reachable set bounds tau_B
  // Scratch (sized once).
  ExtendedState xs_;    // the measurement as the inverse map takes it
  ReducedTerms terms_;  // at the measured q, for the inverse map and the extension
  Eigen::MatrixXd H_, C_;
  Eigen::VectorXd g_, d_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;  // of G_v (the feedback objective)
  DenseQpWorkspace qp_work_;
  QpResult qp_;
  // The last successful update's extension (model_v).
  ExtendedInputVector f_v_model_;
  decltype(DynamicExtension::G_v) G_v_;
};

// u_de of the flatness map: [tau_joints, thrust_ddot, tau_B].
ExtendedInputVector feedforward_input(const FlatnessMap& map);

}  // namespace amflat
