#include "amflat/sim/closed_loop.hpp"

#include "amflat/control/dense_qp.hpp"
#include "amflat/model/rotor_actuation.hpp"

#include "amflat/io/sample_spacing.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/sim/plant.hpp"
#include "number_text.hpp"

#include <algorithm>
#include <optional>
#include <cmath>
#include <random>
#include <stdexcept>
#include <utility>

namespace amflat {
namespace {

constexpr double kMaxUpdates = 2e6;  // every update is recorded: about 200 B each

void check(const Model& model, const FlatTrajectory& desired, const ClosedLoopOptions& o, const Disturbances& d) {
  const int k = model.dof();
  if (desired.dof() != k)
    throw std::invalid_argument("the trajectory has " + std::to_string(desired.dof()) + " joints, the robot " +
                                std::to_string(k));
  if (!(o.control_rate > 0.0) || !std::isfinite(o.control_rate)) throw std::invalid_argument("control rate must be > 0 Hz");
  if (o.substeps < 1 || o.substeps > 1000) throw std::invalid_argument("substeps must be in 1..1000");
  if (!(o.hold_time >= 0.0) || !std::isfinite(o.hold_time)) throw std::invalid_argument("hold time must be >= 0 s");
  if (!(o.output_dt > 0.0) || !std::isfinite(o.output_dt)) throw std::invalid_argument("output dt must be > 0 s");
  const double updates = (desired.end_time() - desired.start_time() + o.hold_time) * o.control_rate;
  if (!(updates <= kMaxUpdates)) throw std::invalid_argument("duration x control rate exceeds 2e6 updates");
  if (const double steps = updates * o.substeps; !(steps <= kMaxPlantSteps))
    throw std::invalid_argument("duration x control rate x substeps is " + detail::general(steps) +
                                " RK4 steps, more than the " + detail::general(kMaxPlantSteps) +
                                " one run may take: fewer substeps (1 already agrees with 4 to 3e-13 m) or a shorter run");
  if (!(1.0 / o.control_rate <= kMaxSampleSpacing + 1e-12))
    throw std::invalid_argument("the control rate must be >= " + std::to_string(std::lround(1.0 / kMaxSampleSpacing)) +
                                " Hz (recorded samples are at most " + max_sample_spacing_text() + " s apart)");
  if (!(o.observer_bandwidth >= 0.0) || !(o.observer_bandwidth <= 0.2 * o.control_rate))
    throw std::invalid_argument("the observer bandwidth must be in [0, rate / 5] rad/s");
  if (!(o.v_observer_bandwidth >= 0.0) || !std::isfinite(o.v_observer_bandwidth))
    throw std::invalid_argument("the disturbance observer's bandwidth must be >= 0 rad/s");
  if (!(d.mass_error > -1.0) || !std::isfinite(d.mass_error)) throw std::invalid_argument("mass error must be > -1");
  if (d.initial_offset.size() != 0 && d.initial_offset.size() != 4 + k)
    throw std::invalid_argument("initial offset needs 4 + k = " + std::to_string(4 + k) +
                                " values (dx, dy, dz, dyaw, dq1..dqk)");
  if (d.initial_offset.size() && (!d.initial_offset.allFinite() || !(d.initial_offset.cwiseAbs().maxCoeff() <= 100.0)))
    throw std::invalid_argument("initial offset: each value must be finite and at most 100 (m or rad)");
  for (double s : d.noise.values())
    if (!(s >= 0.0) || !std::isfinite(s)) throw std::invalid_argument("noise levels must be >= 0");
  const std::size_t bodies = model.bare_bodies.size();
  for (const std::vector<double>* errors : {&d.body_mass_errors, &d.body_inertia_errors}) {
    if (!errors->empty() && errors->size() != bodies)
      throw std::invalid_argument("per-body mass and inertia errors need " + std::to_string(bodies) +
                                  " values (base, links 1..k)");
    for (double e : *errors)
      if (!(e > -1.0) || !std::isfinite(e)) throw std::invalid_argument("mass and inertia errors must be > -1");
  }
  if (d.payload_mass_error && (!(*d.payload_mass_error > -1.0) || !std::isfinite(*d.payload_mass_error)))
    throw std::invalid_argument("the payload's mass error must be > -1");
  if (!d.base_com_offset_B.allFinite() || !(d.base_com_offset_B.cwiseAbs().maxCoeff() <= 1.0))
    throw std::invalid_argument("the base's CoM offset must be finite and at most 1 m per axis");
  const Wind& w = d.wind;
  if (!w.mean_W.allFinite() || !(w.mean_W.cwiseAbs().maxCoeff() <= 100.0)) throw std::invalid_argument("the mean wind must be finite, at most 100 m/s");
  if (!(w.gust_std >= 0.0 && w.gust_std <= 100.0)) throw std::invalid_argument("the gust's std must be in [0, 100] m/s");
  if (!(w.gust_time > 0.0 && w.gust_time <= 1e3)) throw std::invalid_argument("the gust's correlation time must be in (0, 1000] s");
  if (!(w.drag_area >= 0.0 && w.drag_area <= 100.0)) throw std::invalid_argument("the drag area must be in [0, 100] m^2");
  if (!(w.air_density > 0.0 && w.air_density <= 10.0)) throw std::invalid_argument("the air density must be in (0, 10] kg/m^3");
  if (!(d.motor_lag >= 0.0 && d.motor_lag <= 1.0)) throw std::invalid_argument("the motor lag must be in [0, 1] s");
  if (!(d.joint_lag >= 0.0 && d.joint_lag <= 1.0)) throw std::invalid_argument("the joint drives' lag must be in [0, 1] s");
}

// The gust's state, advanced once per period by the exact discretization of its process.
class Gust {
 public:
  Gust(const Wind& wind, unsigned seed, double period)
      : wind_(wind), rng_(static_cast<std::uint64_t>(seed) * 0x9E3779B97F4A7C15ULL + 0x67757374ULL),  // a stream apart from the noise's
        a_(std::exp(-period / wind.gust_time)), b_(wind.gust_std * std::sqrt(1.0 - a_ * a_)) {
    for (int i = 0; i < 3; ++i) g_[i] = wind.gust_std * normal_(rng_);  // stationary from the start
  }
  Eigen::Vector3d wind_W() const { return wind_.mean_W + g_; }
  void advance() {
    for (int i = 0; i < 3; ++i) g_[i] = a_ * g_[i] + b_ * normal_(rng_);
  }
  // The drag on the base of `state` in the wind w_W.
  Eigen::Vector3d drag(const RigidBodyState& state, const Eigen::Vector3d& w_W) const {
    const Eigen::Vector3d relative = w_W - state.R_WB * state.v_B;
    return 0.5 * wind_.air_density * wind_.drag_area * relative.norm() * relative;
  }

 private:
  Wind wind_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  double a_, b_;
  Eigen::Vector3d g_ = Eigen::Vector3d::Zero();
};

// The actuators' first-order lag y' = (u - y) / T behind the input u, solved exactly over a
// step where u is linear between its end values (the input's own change within a 1 ms
// control step is smooth: its linear interpolation errs by O(h^2)).
class ActuatorLag {
 public:
  // [T, tau_B, tau_joints]; fixed capacity: packed twice per step and evaluated at every
  // integrator stage.
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4 + kMaxArmJoints, 1>;
  // Time constants: the rotors' for the thrust and base torques, the joint drives' for the
  // joint torques; 0: no lag on those.
  ActuatorLag(double rotors, double joints, const ControlInput& initial) : y_(pack(initial)) {
    T_ = Vector::Constant(y_.size(), joints);
    T_.head<4>().setConstant(rotors);
  }
  // y at s in [0, h] of a step from u0 to u1.
  ControlInput at(double s, double h, const Vector& u0, const Vector& u1) const {
    Vector y(y_.size());
    values_at(s, h, u0, u1, y);
    return unpack(y);
  }
  void finish_step(double h, const Vector& u0, const Vector& u1) { values_at(h, h, u0, u1, y_); }
  ControlInput applied() const { return unpack(y_); }
  static Vector pack(const ControlInput& u) {
    Vector v(4 + u.tau_joints.size());
    v << u.thrust, u.tau_B, u.tau_joints;
    return v;
  }

 private:
  void values_at(double s, double h, const Vector& u0, const Vector& u1, Vector& y) const {
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      const double b = (u1[i] - u0[i]) / h, T = T_[i];
      y[i] = T > 0.0 ? u0[i] + b * (s - T) + (y_[i] - u0[i] + b * T) * std::exp(-s / T) : u0[i] + b * s;
    }
  }
  static ControlInput unpack(const Vector& v) {
    ControlInput u;
    u.thrust = v[0];
    u.tau_B = v.segment<3>(1);
    u.tau_joints = v.tail(v.size() - 4);
    return u;
  }
  Vector T_, y_;
};

RigidBodyState offset_state(RigidBodyState s, const Eigen::VectorXd& offset) {
  if (offset.size() == 0) return s;
  s.p_WB += offset.head<3>();
  s.R_WB = rotation_from_rpy(Eigen::Vector3d(0.0, 0.0, offset[3])) * s.R_WB;
  s.q += offset.tail(s.q.size());
  return s;
}

class MeasurementNoise {
 public:
  explicit MeasurementNoise(const Disturbances& d) : d_(d), rng_(d.seed) {}
  RigidBodyState apply(RigidBodyState s) {
    s.p_WB += vector3(d_.noise.position);
    const Eigen::Vector3d tilt = vector3(d_.noise.attitude);
    if (tilt.norm() > 0.0) s.R_WB = s.R_WB * Eigen::AngleAxisd(tilt.norm(), tilt.normalized()).toRotationMatrix();
    s.v_B += vector3(d_.noise.velocity);
    s.w_B += vector3(d_.noise.rate);
    for (int i = 0; i < s.q.size(); ++i) s.q[i] += draw(d_.noise.joint), s.dq[i] += draw(d_.noise.joint_rate);
    return s;
  }

 private:
  double draw(double sigma) { return sigma > 0.0 ? sigma * normal_(rng_) : 0.0; }
  Eigen::Vector3d vector3(double sigma) { return {draw(sigma), draw(sigma), draw(sigma)}; }
  Disturbances d_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
};

// The input applied tau after an update: the command's hold plus the exact thrust chain
// T(tau) = T + T_dot tau + T_ddot tau^2 / 2 + T_dddot tau^3 / 6, clipped to the actuators.
struct HeldCommand {
  ExtendedInputVector u, slope;  // u_de at the update and its ramp (zero for a zero-order hold)
  double thrust = 0.0, thrust_dot = 0.0;
  int k = 0;
  const RotorActuation* rotors = nullptr;  // the plant's rotors, if modelled

  double thrust_at(double tau) const {
    return thrust + tau * (thrust_dot + tau * (0.5 * u[k] + tau * slope[k] / 6.0));
  }
  double thrust_dot_at(double tau) const { return thrust_dot + tau * (u[k] + 0.5 * tau * slope[k]); }
  // The command at tau within the model's boxes, before the rotors.
  ControlInput commanded_at(double tau, const Model& model) const {
    ControlInput in;
    in.thrust = std::clamp(thrust_at(tau), model.limits.thrust_min, model.limits.thrust_max);
    in.tau_joints.resize(k);
    for (int i = 0; i < k; ++i) {
      const double limit = model.joints[i].limits.tau_max;
      in.tau_joints[i] = std::clamp(u[i] + slope[i] * tau, -limit, limit);
    }
    for (int i = 0; i < 3; ++i) {
      const double limit = model.limits.base_torque_max[i];
      in.tau_B[i] = std::clamp(u[k + 1 + i] + slope[k + 1 + i] * tau, -limit, limit);
    }
    return in;
  }
  // What the rotors give for a command.
  ControlInput through_rotors(ControlInput in) const {
    if (rotors) {
      const Eigen::Vector4d w = rotor_saturated_wrench(*rotors, base_wrench(in.thrust, in.tau_B));
      in.thrust = w[0];
      in.tau_B = w.tail<3>();
    }
    return in;
  }
  ControlInput input_at(double tau, const Model& model) const { return through_rotors(commanded_at(tau, model)); }
  // Whether the rotors could not produce the command at tau (its thrust within the model's
  // box, its base torques before the box) and gave `applied` instead.
  bool beyond_rotors(double tau, const ControlInput& commanded, const ControlInput& applied) const {
    if (!rotors) return false;
    const Eigen::Vector4d w = base_wrench(commanded.thrust, u.segment<3>(k + 1) + slope.segment<3>(k + 1) * tau);
    return (w - base_wrench(applied.thrust, applied.tau_B)).norm() > 1e-9 * std::max(1.0, w.norm());
  }
};

// The run's update times: every period from the trajectory's start, snapped onto payload
// events (the payload and the desired outputs then switch at the same update, whatever the
// rounding of t0 + i / rate), for whole output intervals (the recorded samples are uniformly
// spaced to the end; the run ends up to one interval later, hovering at the end point).
struct UpdateTimes {
  double period = 0.0, t0 = 0.0;
  long output_every = 1, n_updates = 0;
  std::vector<double> events;
  UpdateTimes(const FlatTrajectory& desired, const ClosedLoopOptions& options)
      : period(1.0 / options.control_rate), t0(desired.start_time()), events(desired.payload_events()) {
    output_every = std::max(1L, static_cast<long>(std::floor(options.output_dt / period + 1e-9)));
    const double span = (desired.end_time() - t0 + options.hold_time) / period;
    n_updates = output_every * std::max(1L, static_cast<long>(std::ceil(span / static_cast<double>(output_every) - 1e-9)));
  }
  double at(long i) const {
    const double t = t0 + static_cast<double>(i) * period;
    for (double e : events)
      if (std::abs(t - e) <= 1e-9 * std::max(1.0, std::abs(e))) return e;
    return t;
  }
};

}  // namespace

DesiredSchedule desired_schedule(const Model& model, const FlatTrajectory& desired, const ClosedLoopOptions& options) {
  const UpdateTimes times(desired, options);
  DesiredSchedule out;
  out.control_rate = options.control_rate;
  out.hold_time = options.hold_time;
  out.output_dt = options.output_dt;
  const auto n = static_cast<std::size_t>(times.n_updates) + 2;
  out.outputs.reserve(n);
  out.maps.reserve(n);
  // As simulate_closed_loop's controller sees it: its payload is the one at update i - 1's
  // time when it maps update i's outputs ahead, and the new one after update i's event.
  Model m = model;
  double payload = desired.payload_at(times.t0);
  set_payload_mass(m, payload);
  out.outputs.push_back(desired.at(times.t0));
  out.maps.push_back(flatness_map(m, out.outputs.back()));
  for (long i = 1; i < static_cast<long>(n); ++i) {
    out.outputs.push_back(desired.at(times.at(i)));
    out.maps.push_back(flatness_map(m, out.outputs.back()));
    if (const double now = desired.payload_at(times.at(i)); now != payload) {
      payload = now;
      set_payload_mass(m, payload);
      out.event_maps.emplace_back(i, flatness_map(m, out.outputs.back()));
    }
  }
  return out;
}

Eigen::Vector4d rotor_saturated_wrench(const RotorActuation& rotors, const Eigen::Vector4d& w) {
  // Reachable to rounding (within 1e-9 of the set, relative): as commanded.
  if (rotors.contains(w, 1e-9 * std::max(1.0, w.norm())) || rotors.allocate(w).within_ranges) return w;
  // min |A f - w|^2 over the box; a tiny pull to mid-range keeps H positive definite where
  // the rotors are redundant (n > 4).
  const Eigen::MatrixXd A = rotors.A();
  const Eigen::Index n = A.cols();
  const Eigen::VectorXd mid = 0.5 * (rotors.rotor_min() + rotors.rotor_max());
  const double epsilon = 1e-10 * A.squaredNorm();
  const Eigen::MatrixXd H = A.transpose() * A + epsilon * Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXd g = -A.transpose() * w - epsilon * mid;
  Eigen::MatrixXd C(2 * n, n);
  C << Eigen::MatrixXd::Identity(n, n), -Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd d(2 * n);
  d << rotors.rotor_max(), -rotors.rotor_min();
  const QpResult qp = solve_dense_qp(H, g, C, d);
  const Eigen::VectorXd f = qp.status == QpResult::Status::Optimal
                                ? Eigen::VectorXd(qp.x.cwiseMax(rotors.rotor_min()).cwiseMin(rotors.rotor_max()))
                                : Eigen::VectorXd(mid);
  return A * f;
}

const char* to_string(InputHold hold) { return hold == InputHold::ZeroOrder ? "zoh" : "foh"; }

Model disturbed_model(const Model& model, const Disturbances& d) {
  Model plant = model;
  for (std::size_t i = 0; i < plant.bare_bodies.size(); ++i) {
    RigidBodyInertia& body = plant.bare_bodies[i];
    body.mass *= 1.0 + (d.body_mass_errors.empty() ? d.mass_error : d.body_mass_errors[i]);
    body.inertia_com *= 1.0 + (d.body_inertia_errors.empty() ? d.mass_error : d.body_inertia_errors[i]);
  }
  plant.bare_bodies.front().com += d.base_com_offset_B;
  set_payload_mass(plant, model.payload_mass * (1.0 + d.payload_mass_error.value_or(d.mass_error)));
  return plant;
}

ClosedLoopResult simulate_closed_loop(const Model& model, const FlatTrajectory& desired, const ClfQpOptions& controller_options,
                                      const ClosedLoopOptions& options, const Disturbances& disturbances,
                                      const DesiredSchedule* schedule) {
  check(model, desired, options, disturbances);
  const int k = model.dof();
  const UpdateTimes times(desired, options);
  const double period = times.period, t0 = times.t0;
  const long output_every = times.output_every, n_updates = times.n_updates;
  auto update_time = [&](long i) { return times.at(i); };
  if (schedule && (schedule->control_rate != options.control_rate || schedule->hold_time != options.hold_time ||
                   schedule->output_dt != options.output_dt ||
                   schedule->outputs.size() != static_cast<std::size_t>(n_updates) + 2 || disturbances.unknown_payload))
    throw std::invalid_argument("the desired schedule was built for other closed-loop options (or an unknown payload is flown)");
  auto event_map = [&](long i) -> const FlatnessMap* {
    for (const auto& [index, map] : schedule->event_maps)
      if (index == i) return &map;
    return nullptr;
  };
  // The thrust chain is the actuator's state: it saturates at the bounds, as the rotors do.
  auto saturate = [&](HeldCommand& c) {
    const ActuatorLimits& lim = model.limits;
    if (c.thrust >= lim.thrust_min && c.thrust <= lim.thrust_max) return false;
    c.thrust = std::clamp(c.thrust, lim.thrust_min, lim.thrust_max);
    c.thrust_dot = c.thrust == lim.thrust_max ? std::min(c.thrust_dot, 0.0) : std::max(c.thrust_dot, 0.0);
    return true;
  };

  Model nominal = model;
  set_payload_mass(nominal, desired.payload_at(t0));
  ClfQpController controller(nominal, controller_options);
  Model plant_model = disturbed_model(nominal, disturbances);
  const double payload_factor = 1.0 + disturbances.payload_mass_error.value_or(disturbances.mass_error);

  // Start on the desired trajectory (as the nominal model maps it), then offset.
  const FlatnessMap start = schedule ? schedule->maps.front() : flatness_map(nominal, desired.at(t0));
  if (start.singularity != Singularity::None)
    throw std::invalid_argument(std::string("the desired trajectory starts singular (") + to_string(start.singularity) + ")");
  auto plant = make_plant(PlantModel::RigidBody, plant_model, offset_state(rigid_body_state(start), disturbances.initial_offset));
  std::optional<RotorActuation> rotors;
  if (!plant_model.rotors.empty()) rotors.emplace(plant_model.rotors);
  HeldCommand held;
  held.k = k;
  held.rotors = rotors ? &*rotors : nullptr;
  held.thrust = start.thrust;
  held.thrust_dot = start.thrust_dot;
  MeasurementNoise noise(disturbances);
  AccelerationBiasObserver observer(options.observer_bandwidth);
  // Updated after each command with its measurement (the bias then serves the next update):
  // the model's v of the period just flown against the measured integral now.
  const double v_bandwidth = std::min(options.v_observer_bandwidth, 0.2 * options.control_rate);
  VBiasObserver v_observer(v_bandwidth);
  Eigen::VectorXd v_bias;
  bool rotors_clipped = false;  // the last period's command was beyond the rotors
  std::optional<Gust> gust;
  Eigen::Vector3d wind_now = Eigen::Vector3d::Zero();  // held over each period
  if (disturbances.wind.any()) {
    gust.emplace(disturbances.wind, disturbances.seed, period);
    plant->set_base_force([&](const RigidBodyState& state) { return gust->drag(state, wind_now); });
  }
  std::optional<ActuatorLag> lag;
  if (disturbances.motor_lag > 0.0 || disturbances.joint_lag > 0.0) {
    held.u = feedforward_input(start);
    held.slope = Eigen::VectorXd::Zero(4 + k);
    lag.emplace(disturbances.motor_lag, disturbances.joint_lag, held.input_at(0.0, plant_model));
  }
  // The command computed at the last update, applied from this one (control_delay).
  ExtendedInputVector delayed_u, delayed_slope;

  ClosedLoopResult result;
  result.updates.reserve(n_updates + 1);
  result.samples.reserve(n_updates / output_every + 2);
  double payload = plant_model.payload_mass;
  std::string failure;
  FlatOutputs desired_now = schedule ? schedule->outputs.front() : desired.at(t0);
  FlatnessMap map_now = start;
  bool clipped_in_period = false;
  for (long i = 0; i <= n_updates; ++i) {
    const double t = update_time(i);
    bool event = false, clipped = clipped_in_period;
    if (desired.payload_at(t) != payload) {
      event = true;
      payload = desired.payload_at(t);
      plant->set_payload_mass(payload * payload_factor);
      if (!disturbances.unknown_payload) {
        // T is the extension's integrator, not a physical state: a planned grasp steps it
        // by the feedforward's jump (new hover thrust), as the rotors can.
        controller.set_payload_mass(payload);
        const FlatnessMap before = map_now;
        // The schedule has no map for an event that leaves the controller's payload as it was
        // (at the start, when the plant's payload carries an error): the one it has, then.
        const FlatnessMap* scheduled = schedule ? event_map(i) : nullptr;
        map_now = scheduled ? *scheduled : schedule ? schedule->maps[static_cast<std::size_t>(i)]
                                                    : flatness_map(controller.model(), desired_now);
        if (before.singularity == Singularity::None && map_now.singularity == Singularity::None) {
          held.thrust += map_now.thrust - before.thrust;
          held.thrust_dot += map_now.thrust_dot - before.thrust_dot;
          clipped = saturate(held) || clipped;
        }
      }
    }
    const RigidBodyState s = plant->state();
    ExtendedMeasurement x{noise.apply(s), held.thrust, held.thrust_dot, Eigen::Vector3d::Zero(), {}};
    if (options.observer_bandwidth > 0.0) {
      // Kinematic CoM velocity (the model's masses) against the thrust's explanation.
      const Model& m = controller.model();
      x.com_acceleration_bias = observer.update(period, system_momentum(m, x.state).linear_W / m.total_mass(),
                                                thrust_com_acceleration(m, x.state.R_WB, x.thrust));
    }
    // The model's v over the period just flown, from the input held over it (held.u, ramped
    // by held.slope; a delayed command is the one applied): at its start with the last
    // update's model, at its end with this one's.
    const ExtendedInputVector v_start = v_bandwidth > 0.0 && held.u.size() ? controller.model_v(held.u) : ExtendedInputVector();
    x.v_bias = v_bias;
    const ClfQpCommand cmd = controller.update(x, desired_now, map_now);
    if (v_bandwidth > 0.0 && cmd.v_integral.size()) {
      const ExtendedInputVector v_end =
          v_start.size() ? controller.model_v(held.u + held.slope * period) : ExtendedInputVector();
      if (!v_start.size() || !v_end.size()) v_bias = v_observer.update(period, cmd.v_integral, cmd.v_model);  // starts
      else if (clipped || rotors_clipped || event) v_observer.hold(cmd.v_integral);  // the actuators or a payload change, not the model, set v
      else v_bias = v_observer.update(period, cmd.v_integral, 0.5 * (v_start + v_end));
    }

    // The feedforward at the next update, for the ramp and for the next update itself.
    // (From the schedule when given: the same for every trial of a plan.)
    const auto next = static_cast<std::size_t>(i + 1);
    const FlatOutputs desired_next = schedule ? schedule->outputs[next] : desired.at(update_time(i + 1));
    const FlatnessMap map_next = schedule ? schedule->maps[next] : flatness_map(controller.model(), desired_next);
    ExtendedInputVector slope = ExtendedInputVector::Zero(4 + k);
    if (options.hold == InputHold::FirstOrderFeedforward && map_next.singularity == Singularity::None &&
        map_now.singularity == Singularity::None)
      slope = (feedforward_input(map_next) - cmd.u_ff) / period;
    if (disturbances.control_delay) {
      held.u = delayed_u.size() ? delayed_u : cmd.u_de;
      held.slope = delayed_slope.size() ? delayed_slope : slope;
      delayed_u = cmd.u_de;
      delayed_slope = slope;
    } else {
      held.u = cmd.u_de;
      held.slope = slope;
    }

    const ControlInput commanded = held.commanded_at(0.0, plant_model), produced = held.through_rotors(commanded);
    const ControlInput applied = lag ? lag->applied() : produced;  // what acts on the plant now
    UpdateRecord record;
    record.t = t;
    record.payload_event = event;
    record.thrust_clipped = clipped;
    record.V = cmd.V;
    record.V_dot = cmd.V_dot;
    record.slack = cmd.slack;
    record.clf_active = cmd.clf_active;
    record.saturated = cmd.saturated;
    record.qp_ok = cmd.ok || cmd.singularity != Singularity::None;  // singular: reported as the failure
    // The flown configuration (the true state, not the measured one) against the plan, its
    // CoM by the model's masses: a mass error moves the true CoM where no controller knows
    // it, while the clearance and the task depend on the configuration.
    record.errors = tracking_errors(controller.model(), s, desired_now);
    record.u_de = cmd.u_de;
    record.thrust = held.thrust;
    record.rpy = rpy_from_rotation(s.R_WB);
    record.v_W = s.R_WB * s.v_B;
    record.w_B = s.w_B;
    record.rotors_saturated = held.beyond_rotors(0.0, commanded, produced);
    rotors_clipped = record.rotors_saturated;
    record.q = s.q;
    record.dq = s.dq;
    result.updates.push_back(std::move(record));

    if (i % output_every == 0) {
      ClosedLoopSample sample;
      sample.actual = make_trajectory_sample(t, s, plant->acceleration(applied), applied, payload);
      sample.desired = desired_now;
      sample.errors = result.updates.back().errors;
      sample.thrust_dot = held.thrust_dot;
      sample.thrust_ddot = cmd.u_de[k];
      sample.V = cmd.V;
      sample.V_dot = cmd.V_dot;
      sample.slack = cmd.slack;
      sample.clf_active = cmd.clf_active;
      sample.saturated = cmd.saturated;
      result.samples.push_back(std::move(sample));
    }
    if (cmd.singularity != Singularity::None) {
      failure = std::string("singular state (") + to_string(cmd.singularity) + ") at t = " + std::to_string(t) + " s";
      break;
    }
    if (i == n_updates) break;

    const double t_plant = plant->time();
    const double h = period / options.substeps;
    if (gust) wind_now = gust->wind_W();
    try {
      for (int j = 0; j < options.substeps; ++j) {
        if (!lag) {
          plant->step(h, [&](double t_abs) { return held.input_at(t_abs - t_plant, plant_model); });
          continue;
        }
        const double tau0 = j * h, t_step = plant->time();
        const ActuatorLag::Vector u0 = ActuatorLag::pack(held.input_at(tau0, plant_model));
        const ActuatorLag::Vector u1 = ActuatorLag::pack(held.input_at(tau0 + h, plant_model));
        plant->step(h, [&](double t_abs) { return lag->at(t_abs - t_step, h, u0, u1); });
        lag->finish_step(h, u0, u1);
      }
      if (gust) gust->advance();
    } catch (const SimulationError& e) {
      failure = std::string("the plant diverged after t = ") + std::to_string(t) + " s: " + e.what();
      break;
    }
    const double thrust_next = held.thrust_at(period);
    held.thrust_dot = held.thrust_dot_at(period);
    held.thrust = thrust_next;
    clipped_in_period = saturate(held);  // the chain reached a bound: the plant's thrust was clamped
    desired_now = desired_next;
    map_now = map_next;
  }

  result.summary =
      summarize_tracking(controller.model(), controller.clf(), controller_options, result.updates, options.tolerances);
  if (!failure.empty()) {
    result.summary.completed = false;
    result.summary.feasible = false;
    result.summary.failure = failure;
    result.summary.findings.insert(result.summary.findings.begin(), failure);
  }
  // Roll and yaw of the recorded motion stay continuous.
  for (std::size_t i = 1; i < result.samples.size(); ++i) unwrap_against(result.samples[i - 1].actual, result.samples[i].actual);
  return result;
}

}  // namespace amflat
