#include "amflat/sim/plant.hpp"

#include "amflat/model/reduced_dynamics.hpp"
#include "amflat/model/rotation.hpp"
#include "amflat/model/state_conversion.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <sstream>

namespace amflat {
namespace {

// Classical Runge-Kutta for x' = f(t, x).
template <class Vector, class Derivative>
Vector rk4_step(double t, const Vector& x, double dt, Derivative&& f) {
  const Vector k1 = f(t, x);
  const Vector k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1);
  const Vector k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2);
  const Vector k4 = f(t + dt, x + dt * k3);
  return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// Bounds past which a simulation is declared diverged (far beyond any real vehicle).
constexpr double kMaxSpeed = 1e3;      // m/s
constexpr double kMaxRate = 1e4;       // rad/s
constexpr double kMaxDistance = 1e6;   // m

void check_diverged(const RigidBodyState& s, double t) {
  const bool finite = s.p_WB.allFinite() && s.R_WB.allFinite() && s.q.allFinite() && s.v_B.allFinite() &&
                      s.w_B.allFinite() && s.dq.allFinite();
  std::string what;
  if (!finite) what = "a state became non-finite";
  else if (s.v_B.norm() > kMaxSpeed) what = "base speed exceeds 1000 m/s";
  else if (s.w_B.norm() > kMaxRate || (s.dq.size() && s.dq.cwiseAbs().maxCoeff() > kMaxRate))
    what = "an angular rate exceeds 1e4 rad/s";
  else if (s.p_WB.norm() > kMaxDistance) what = "the base is more than 1000 km away";
  if (what.empty()) return;
  std::ostringstream msg;
  msg << "simulation diverged at t = " << t << " s: " << what << " (check the inputs and the time step)";
  throw SimulationError(msg.str());
}

// State x = [p_WB, quaternion (x, y, z, w) of R_WB, q, v_B, w_B, dq]. It and the stage
// derivatives live on the stack (13 + 2k entries at most), and each stage unpacks into the
// same scratch state: the dynamics run four times a step, allocation-free where they can.
class RigidBodyPlant final : public Plant {
 public:
  using Vector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 13 + 2 * kMaxArmJoints, 1>;

  RigidBodyPlant(const Model& model, const RigidBodyState& initial) : Plant(model), k_(model.dof()) {
    x_ = pack(initial);
  }

  using Plant::step;
  void step(double dt, const std::function<ControlInput(double)>& input_at) override {
    x_ = rk4_step(time_, x_, dt, [&](double t, const Vector& x) { return derivative(x, input_at(t)); });
    x_.segment<4>(3).normalize();
    time_ += dt;
    unpack(x_, stage_);
    check_diverged(stage_, time_);
  }

  RigidBodyState state() const override {
    RigidBodyState s;
    unpack(x_, s);
    return s;
  }

  RigidBodyAcceleration acceleration(const ControlInput& u) const override {
    const RigidBodyState s = state();
    return base_force_ ? rigid_body_forward_dynamics(model_, s, u, base_force_(s)) : rigid_body_forward_dynamics(model_, s, u);
  }

  void set_payload_mass(double payload_kg) override { amflat::set_payload_mass(model_, payload_kg); }
  void set_base_force(BaseForce force) override { base_force_ = std::move(force); }

 private:
  Vector pack(const RigidBodyState& s) const {
    Vector x(13 + 2 * k_);
    x << s.p_WB, Eigen::Quaterniond(s.R_WB).normalized().coeffs(), s.q, s.v_B, s.w_B, s.dq;
    return x;
  }

  void unpack(const Vector& x, RigidBodyState& s) const {
    s.p_WB = x.segment<3>(0);
    s.R_WB = Eigen::Quaterniond(Eigen::Vector4d(x.segment<4>(3))).normalized().toRotationMatrix();
    s.q = x.segment(7, k_);
    s.v_B = x.segment<3>(7 + k_);
    s.w_B = x.segment<3>(10 + k_);
    s.dq = x.segment(13 + k_, k_);
  }

  Vector derivative(const Vector& x, const ControlInput& u) {
    RigidBodyState& s = stage_;
    unpack(x, s);
    RigidBodyAcceleration& a = stage_acceleration_;
    rigid_body_forward_dynamics(model_, s, u, base_force_ ? base_force_(s) : Eigen::Vector3d::Zero().eval(), a);
    // Quaternion kinematics d/dt q = 1/2 q (x) (0, w_B), on the unnormalized stage value.
    const Eigen::Quaterniond quat(Eigen::Vector4d(x.segment<4>(3)));
    const Eigen::Quaterniond rate = quat * Eigen::Quaterniond(0.0, s.w_B.x(), s.w_B.y(), s.w_B.z());
    Vector dx(x.size());
    dx << s.R_WB * s.v_B, 0.5 * rate.coeffs(), s.dq, a.dv_B, a.dw_B, a.ddq;
    return dx;
  }

  int k_;
  Vector x_;
  RigidBodyState stage_;  // scratch: the state at the stage being evaluated
  RigidBodyAcceleration stage_acceleration_;  // scratch: its accelerations
  BaseForce base_force_;
};

// State x = [p_WB, p_B, l_B, rpy, eta, eta_dot]: the paper's q plus the cyclic base position.
class ReducedPlant final : public Plant {
 public:
  ReducedPlant(const Model& model, const RigidBodyState& initial) : Plant(model), k_(model.dof()) {
    set_state(initial);
  }

  using Plant::step;
  void step(double dt, const std::function<ControlInput(double)>& input_at) override {
    x_ = rk4_step(time_, x_, dt, [&](double t, const Eigen::VectorXd& x) { return derivative(x, input_at(t)); });
    time_ += dt;
    check_singularity();
    check_diverged(state(), time_);
  }

  RigidBodyState state() const override {
    const ReducedState r = unpack_reduced_state(x_.tail(x_.size() - 3), k_);
    ReducedTerms terms;
    compute_reduced_terms(model_, r.eta, terms);
    return rigid_from_reduced(terms, r, x_.head<3>());
  }

  RigidBodyAcceleration acceleration(const ControlInput& u) const override {
    ReducedTerms terms;
    const ReducedState r = unpack_reduced_state(x_.tail(x_.size() - 3), k_);
    compute_reduced_terms(model_, r.eta, terms);
    const ReducedDerivative d = reduced_dynamics(model_, terms, r, u);
    return {d.x_ddot.head<3>(), d.x_ddot.segment<3>(3), d.x_ddot.tail(k_)};
  }

  void set_payload_mass(double payload_kg) override {
    const RigidBodyState velocities_kept = state();
    amflat::set_payload_mass(model_, payload_kg);
    set_state(velocities_kept);
  }

 private:
  void set_state(const RigidBodyState& s) {
    ReducedTerms terms;
    compute_reduced_terms(model_, s.q, terms);
    x_.resize(12 + 2 * k_);
    x_ << s.p_WB, pack_reduced_state(reduced_from_rigid(terms, s));
  }

  Eigen::VectorXd derivative(const Eigen::VectorXd& x, const ControlInput& u) const {
    const ReducedState r = unpack_reduced_state(x.tail(x.size() - 3), k_);
    ReducedTerms terms;
    compute_reduced_terms(model_, r.eta, terms);
    const ReducedDerivative d = reduced_dynamics(model_, terms, r, u);
    Eigen::VectorXd dx(x.size());
    dx << rotation_from_rpy(r.rpy) * d.twist.sdot_B, d.q_dot;
    return dx;
  }

  void check_singularity() const {
    if (std::cos(x_[10]) < 1e-6) {
      std::ostringstream msg;
      msg << "the reduced model reached the roll-pitch-yaw singularity |pitch| = pi/2 at t = " << time_
          << " s; simulate this motion with --model rigid";
      throw SimulationError(msg.str());
    }
  }

  int k_;
  Eigen::VectorXd x_;
};

}  // namespace

void Plant::set_base_force(BaseForce) {
  throw std::logic_error("this plant model has no external forces (use the rigid-body plant)");
}

void Plant::step(double dt, const ControlInput& u) {
  step(dt, [&u](double) -> ControlInput { return u; });
}

std::unique_ptr<Plant> make_plant(PlantModel kind, const Model& model, const RigidBodyState& initial) {
  if (kind == PlantModel::Reduced) return std::make_unique<ReducedPlant>(model, initial);
  return std::make_unique<RigidBodyPlant>(model, initial);
}

TrajectorySample make_trajectory_sample(double t, const RigidBodyState& s, const RigidBodyAcceleration& a,
                                        const ControlInput& u, double payload_kg) {
  TrajectorySample out;
  out.t = t;
  out.p_WB = s.p_WB;
  out.rpy = rpy_from_rotation(s.R_WB);
  out.q = s.q;
  out.v_W = s.R_WB * s.v_B;
  out.w_B = s.w_B;
  out.dq = s.dq;
  out.a_W = base_acceleration_W(s, a);
  out.dw_B = a.dw_B;
  out.ddq = a.ddq;
  out.thrust = u.thrust;
  out.tau_B = u.tau_B;
  out.tau_joints = u.tau_joints;
  out.payload = payload_kg;
  return out;
}

void unwrap_against(const TrajectorySample& previous, TrajectorySample& s) {
  for (int axis : {0, 2}) s.rpy[axis] += 2.0 * M_PI * std::round((previous.rpy[axis] - s.rpy[axis]) / (2.0 * M_PI));
}

}  // namespace amflat
