#include "amflat/flatness/flatness_map.hpp"

#include "amflat/math/jet.hpp"

#include <unsupported/Eigen/AutoDiff>
#include "amflat/model/kinematics.hpp"
#include "amflat/model/momentum.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace amflat {
namespace {

inline double value_of(double x) { return x; }
// Derivatives with respect to the flat outputs from d2c on (see seed()).
using FlatDerivatives = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 12 + 3 * kMaxArmJoints, 1>;
using FlatAD = Eigen::AutoDiffScalar<FlatDerivatives>;
inline double value_of(const FlatAD& x) { return x.value(); }

template <class S>
using J = Jet<S, 2>;  // value, first and second time derivative

template <class S>
Eigen::Matrix<J<S>, 3, 1> jet3(const Eigen::Matrix<S, 3, 1>& x0, const Eigen::Matrix<S, 3, 1>& x1,
                               const Eigen::Matrix<S, 3, 1>& x2) {
  Eigen::Matrix<J<S>, 3, 1> j;
  for (int i = 0; i < 3; ++i) j[i] = J<S>::from_derivatives(x0[i], x1[i], x2[i]);
  return j;
}

template <class S, int R, int C>
Eigen::Matrix<S, R, C> derivative_of(const Eigen::Matrix<J<S>, R, C>& m, int order) {
  Eigen::Matrix<S, R, C> out(m.rows(), m.cols());
  for (Eigen::Index i = 0; i < m.size(); ++i) out(i) = m(i).derivative(order);
  return out;
}

template <class S, int R, int C, int O, int MR, int MC>
Eigen::Matrix<J<S>, R, C, O, MR, MC> time_derivative_of(const Eigen::Matrix<J<S>, R, C, O, MR, MC>& m) {
  return m.unaryExpr([](const J<S>& x) { return time_derivative(x); });
}

// Body rates: S(omega) = R^T R_dot, of which only the three entries below the diagonal are
// formed (column dot products); exact to order 1.
template <class S>
Eigen::Matrix<J<S>, 3, 1> body_rates(const Eigen::Matrix<J<S>, 3, 3>& R) {
  const Eigen::Matrix<J<S>, 3, 3> R_dot = time_derivative_of<S>(R);
  return {R.col(2).dot(R_dot.col(1)), R.col(0).dot(R_dot.col(2)), R.col(1).dot(R_dot.col(0))};
}

template <class S>
void zero_fill(FlatnessMapT<S>& out, int k) {
  using V3 = Eigen::Matrix<S, 3, 1>;
  using VX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
  out.p_WB = out.v_W = out.a_W = out.rpy = out.w_B = out.dw_B = out.tau_B = out.p_B = out.l_B = V3::Zero();
  out.R_WB = Eigen::Matrix<S, 3, 3>::Identity();
  out.q = out.dq = out.ddq = out.tau_joints = VX::Zero(k);
  out.thrust = out.thrust_dot = out.thrust_ddot = S(0.0);
}

// Singularity check on values, before any division (eqs. T_insigma, phi/theta_insigma).
template <class S>
bool check_singularity(const Model& model, const FlatOutputsT<S>& f, FlatnessMapT<S>& out) {
  const double g = model.gravity, m = model.total_mass();
  Eigen::Vector3d a;
  bool finite = std::isfinite(value_of(f.yaw[0]));
  for (int i = 0; i < 3; ++i) a[i] = value_of(f.c[2][i]);
  a.z() += g;
  const double norm = a.stableNorm();
  finite = finite && std::isfinite(norm) && std::isfinite(m * norm);
  if (!finite) {
    out.singularity = Singularity::NonFinite;
    return true;
  }
  const SingularityCheck check =
      classify_singularity(norm > 0.0 ? Eigen::Vector3d(a / norm) : Eigen::Vector3d::UnitZ(), value_of(f.yaw[0]),
                           m * norm, m * g);
  out.singularity = check.kind;
  out.margins = check.margins;
  return out.singularity != Singularity::None;
}

// Flat outputs so large that an intermediate overflowed: declared singular, never NaN out.
template <class S>
bool outputs_finite(const FlatnessMapT<S>& m) {
  auto finite = [](const auto& x) {
    for (Eigen::Index i = 0; i < x.size(); ++i)
      if (!std::isfinite(value_of(x(i)))) return false;
    return true;
  };
  return finite(m.p_WB) && finite(m.v_W) && finite(m.a_W) && finite(m.R_WB) && finite(m.rpy) && finite(m.w_B) &&
         finite(m.dw_B) && finite(m.q) && finite(m.dq) && finite(m.ddq) && finite(m.tau_B) &&
         finite(m.tau_joints) && finite(m.p_B) && finite(m.l_B) && std::isfinite(value_of(m.thrust)) &&
         std::isfinite(value_of(m.thrust_dot)) && std::isfinite(value_of(m.thrust_ddot));
}

// Thrust and attitude (eqs. Rebp, T_insigma, phi/theta_insigma): T R e3 = m_t (c_ddot + g e3),
// with x_B orthogonal to y_C = Rz(yaw) e2 (roll-pitch-yaw order), as jets.
template <class S>
struct AttitudeJets {
  J<S> thrust, sin_yaw, cos_yaw;
  Eigen::Matrix<J<S>, 3, 3> R_WB;
  Eigen::Matrix<J<S>, 3, 1> w_B;  // exact to order 1
};

// The thrust and attitude from a = c_ddot + g e3 (any scalar: jets for the map, plain dual
// numbers for the pose alone).
template <class T>
void thrust_attitude(double m, const Eigen::Matrix<T, 3, 1>& a, const T& sin_yaw, const T& cos_yaw, T& thrust,
                     Eigen::Matrix<T, 3, 3>& R_WB) {
  using std::sqrt;
  using V3 = Eigen::Matrix<T, 3, 1>;
  thrust = sqrt(a.dot(a)) * m;
  const V3 z_B = a * (T(m) / thrust);
  const V3 y_C(-sin_yaw, cos_yaw, T(0.0));
  const V3 x_raw = y_C.cross(z_B);
  const V3 x_B = x_raw / sqrt(x_raw.dot(x_raw));
  R_WB << x_B, z_B.cross(x_B), z_B;
}

template <class S>
AttitudeJets<S> attitude_jets(const Model& model, const FlatOutputsT<S>& f) {
  using Jt = J<S>;
  const Eigen::Matrix<S, 3, 1> g_W(S(0.0), S(0.0), S(model.gravity));
  AttitudeJets<S> out;
  sin_cos(Jt::from_derivatives(f.yaw[0], f.yaw[1], f.yaw[2]), out.sin_yaw, out.cos_yaw);
  thrust_attitude<Jt>(model.total_mass(), jet3<S>(f.c[2] + g_W, f.c[3], f.c[4]), out.sin_yaw, out.cos_yaw,
                      out.thrust, out.R_WB);
  out.w_B = body_rates<S>(out.R_WB);
  return out;
}

// The arm and every body's pose in B as jets, and Delta = sum_i m_i r_i.
// Fixed capacity (entries beyond k unused): the map runs at every control update.
// T: jets for the map, plain dual numbers for the pose alone.
template <class T>
struct BodyPoses {
  Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1> eta;
  ArmFrames<T> frames;
  std::array<Eigen::Matrix<T, 3, 3>, kMaxArmJoints + 1> R_B_body;
  std::array<Eigen::Matrix<T, 3, 1>, kMaxArmJoints + 1> com_B;
  Eigen::Matrix<T, 3, 1> Delta_B;
};
template <class S>
using BodyJets = BodyPoses<J<S>>;

// out.eta set: the frames, the bodies' poses in B and Delta_B.
template <class T>
void body_poses(const Model& model, BodyPoses<T>& out) {
  const int k = model.dof();
  arm_frames<T>(model, out.eta, out.frames);
  out.Delta_B.setZero();
  for (int i = 0; i <= k; ++i) {
    body_pose_in_base<T>(model, out.frames, i, out.R_B_body[i], out.com_B[i]);
    out.Delta_B += out.com_B[i] * model.bodies[i].mass;
  }
}

template <class S>
BodyJets<S> body_jets(const Model& model, const FlatOutputsT<S>& f) {
  const int k = model.dof();
  BodyJets<S> out;
  out.eta.resize(k);
  for (int j = 0; j < k; ++j) out.eta[j] = J<S>::from_derivatives(f.eta[0][j], f.eta[1][j], f.eta[2][j]);
  body_poses(model, out);
  return out;
}

// The base origin from the CoM: s = c - R Delta / m_t.
template <class T>
Eigen::Matrix<T, 3, 1> base_origin(const Model& model, const Eigen::Matrix<T, 3, 1>& c, const Eigen::Matrix<T, 3, 3>& R_WB,
                                   const Eigen::Matrix<T, 3, 1>& Delta_B) {
  return c - R_WB * (Delta_B * (1.0 / model.total_mass()));
}

// Roll and pitch from the attitude's z axis at the given yaw, and the flat yaw itself.
template <class S>
Eigen::Matrix<S, 3, 1> roll_pitch_yaw(const Eigen::Matrix<S, 3, 3>& R_WB, const S& cos_yaw, const S& sin_yaw,
                                      const S& yaw) {
  using std::asin;
  using std::atan2;
  const Eigen::Matrix<S, 3, 1> z0 = R_WB.col(2);
  return {asin(sin_yaw * z0.x() - cos_yaw * z0.y()), atan2(cos_yaw * z0.x() + sin_yaw * z0.y(), z0.z()), yaw};
}

// Base moments and joint torques from the motion: one pass over the bodies gives the body
// momenta [p; l] = M_s [sdot; omega] + M_sl eta_dot (eq. connectioneq_inv) as jets, hence the
// base moments (eq. torquesrollpitchyaw_insigma, gravity moment -g Delta x gamma), and each
// body's momentum rate minus gravity for the joint torques (eq. manipulatortorques_insigma) in
// Kane's form: projected on the partial velocities of the joints inboard of it, which equals
// [0 I](M x_ddot + C x_dot + D) with the quasi-velocity terms.
template <class S>
void actuator_inputs(const Model& model, const AttitudeJets<S>& att, const BodyJets<S>& bodies,
                     const Eigen::Matrix<J<S>, 3, 1>& s, FlatnessMapT<S>& out) {
  using Jt = J<S>;
  using V3 = Eigen::Matrix<Jt, 3, 1>;
  using Vec3 = Eigen::Matrix<S, 3, 1>;
  const int k = model.dof();
  const Eigen::Matrix<Jt, 3, 3>& R = att.R_WB;
  const Eigen::Matrix<S, 3, 3> R0 = derivative_of<S>(R, 0);
  const Vec3 g_W(S(0.0), S(0.0), S(model.gravity));
  Eigen::Matrix<Jt, Eigen::Dynamic, 1, 0, 6 + kMaxArmJoints, 1> x_dot(6 + k);
  x_dot << R.transpose() * time_derivative_of<S>(s), att.w_B, time_derivative_of<S>(bodies.eta);

  V3 p = V3::Zero(), l = V3::Zero();
  std::array<Vec3, kMaxArmJoints + 1> com_W, force, moment;
  for (int i = 0; i <= k; ++i) {
    V3 v_body_B, w_body_B, linear, angular;
    body_velocity<Jt>(bodies.frames, i, bodies.com_B[i], x_dot, v_body_B, w_body_B);
    body_momentum<Jt>(model.bodies[i], bodies.R_B_body[i], v_body_B, w_body_B, linear, angular);
    p += linear;
    l += bodies.com_B[i].cross(linear) + angular;
    const V3 P = s + R * bodies.com_B[i];
    const V3 w_body = R * w_body_B;  // in W, exact to order 1
    // Euler's equation in the body's own axes, then back to W.
    const Eigen::Matrix<S, 3, 3> Rb = R0 * derivative_of<S>(bodies.R_B_body[i], 0);
    const Vec3 w_b = Rb.transpose() * derivative_of<S>(w_body, 0);
    const Vec3 a_b = Rb.transpose() * derivative_of<S>(w_body, 1);
    const Eigen::Matrix3d& I = model.bodies[i].inertia_com;
    com_W[i] = derivative_of<S>(P, 0);
    force[i] = (derivative_of<S>(P, 2) + g_W) * model.bodies[i].mass;
    moment[i] = Rb * Vec3(I * a_b + w_b.cross(I * w_b));
  }
  out.p_B = derivative_of<S>(p, 0);
  out.l_B = derivative_of<S>(l, 0);
  const Vec3 w = derivative_of<S>(att.w_B, 0);
  const Vec3 sdot_B = derivative_of<S>(V3(x_dot.template head<3>()), 0);
  const Vec3 gamma = R0.row(2).transpose();
  const Vec3 Delta0 = derivative_of<S>(bodies.Delta_B, 0);
  out.tau_B =
      derivative_of<S>(l, 1) - out.l_B.cross(w) + S(model.gravity) * Delta0.cross(gamma) - out.p_B.cross(sdot_B);

  const Vec3 s0 = derivative_of<S>(s, 0);
  for (int j = 1; j <= k; ++j) {
    const Vec3 z_W = R0 * derivative_of<S>(V3(bodies.frames.R_B_i[j - 1].col(2)), 0);
    const Vec3 o_W = s0 + R0 * derivative_of<S>(bodies.frames.p_B_i[j - 1], 0);
    S tau = S(0.0);
    for (int i = j; i <= k; ++i) tau += z_W.cross(com_W[i] - o_W).dot(force[i]) + z_W.dot(moment[i]);
    out.tau_joints[j - 1] = tau;
  }
}

template <class S>
FlatnessMapT<S> flatness_map_impl(const Model& model, const FlatOutputsT<S>& f, bool inputs = true) {
  const int k = model.dof();
  FlatnessMapT<S> out;
  zero_fill(out, k);
  if (check_singularity(model, f, out)) return out;

  const AttitudeJets<S> att = attitude_jets(model, f);
  const BodyJets<S> bodies = body_jets(model, f);
  const Eigen::Matrix<J<S>, 3, 1> s = base_origin<J<S>>(model, jet3<S>(f.c[0], f.c[1], f.c[2]), att.R_WB, bodies.Delta_B);
  if (inputs) actuator_inputs(model, att, bodies, s, out);

  out.p_WB = derivative_of<S>(s, 0);
  out.v_W = derivative_of<S>(s, 1);
  out.a_W = derivative_of<S>(s, 2);
  out.R_WB = derivative_of<S>(att.R_WB, 0);
  out.rpy = roll_pitch_yaw<S>(out.R_WB, att.cos_yaw.value(), att.sin_yaw.value(), f.yaw[0]);
  out.w_B = derivative_of<S>(att.w_B, 0);
  out.dw_B = derivative_of<S>(att.w_B, 1);
  out.q = f.eta[0];
  out.dq = f.eta[1];
  out.ddq = f.eta[2];
  out.thrust = att.thrust.derivative(0);
  out.thrust_dot = att.thrust.derivative(1);
  out.thrust_ddot = att.thrust.derivative(2);
  if (!outputs_finite(out)) {
    zero_fill(out, k);
    out.singularity = Singularity::NonFinite;
  }
  return out;
}

}  // namespace

const char* to_string(Singularity s) {
  switch (s) {
    case Singularity::None: return "none";
    case Singularity::FreeFall: return "free fall (thrust T = 0)";
    case Singularity::RollPitch: return "|roll| or |pitch| at pi/2";
    case Singularity::NonFinite: return "flat outputs too large to map (an intermediate value overflowed)";
  }
  return "?";
}

int flat_output_count(int dof) { return 18 + 3 * dof; }

SingularityCheck classify_singularity(const Eigen::Vector3d& z_B, double yaw, double thrust, double weight) {
  constexpr double kMinThrustFraction = 1e-6;  // of m_t g (of 1 N without gravity)
  constexpr double kMinTiltMargin = 1e-6;      // rad
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const Eigen::Vector3d b(cy * z_B.x() + sy * z_B.y(), -sy * z_B.x() + cy * z_B.y(), z_B.z());
  SingularityCheck check;
  check.margins.thrust = thrust;
  check.margins.roll = std::atan2(std::hypot(b.x(), b.z()), std::abs(b.y()));  // pi/2 - |roll|
  check.margins.pitch = std::atan2(b.z(), std::abs(b.x()));                     // pi/2 - |pitch|
  if (!(thrust > kMinThrustFraction * std::max(1.0, weight))) check.kind = Singularity::FreeFall;
  else if (!(check.margins.roll > kMinTiltMargin && check.margins.pitch > kMinTiltMargin))
    check.kind = Singularity::RollPitch;
  return check;
}

RigidBodyState rigid_body_state(const FlatnessMap& m) {
  return {m.p_WB, m.R_WB, m.q, m.R_WB.transpose() * m.v_W, m.w_B, m.dq};
}

RigidBodyAcceleration rigid_body_acceleration(const FlatnessMap& m) {
  return {base_velocity_rate_B(rigid_body_state(m), m.a_W), m.dw_B, m.ddq};
}

TrajectorySample to_trajectory_sample(const FlatnessMap& m, double t, double payload_kg) {
  TrajectorySample s;
  s.t = t;
  s.p_WB = m.p_WB;
  s.rpy = m.rpy;
  s.q = m.q;
  s.v_W = m.v_W;
  s.w_B = m.w_B;
  s.dq = m.dq;
  s.a_W = m.a_W;
  s.dw_B = m.dw_B;
  s.ddq = m.ddq;
  s.thrust = m.thrust;
  s.tau_B = m.tau_B;
  s.tau_joints = m.tau_joints;
  s.payload = payload_kg;
  return s;
}

namespace {

// Only d2c and higher, yaw and eta are seeded: by translation invariance the CoM position c
// moves the base position alone (d p_WB / dc = I), and by Galilean invariance the CoM
// velocity dc changes only the base velocity (d v_W / d dc = I); the test checks both against
// finite differences. That saves a quarter of the derivative work.
constexpr int kInvariantInputs = 6;

FlatOutputsT<FlatAD> seed(const FlatOutputs& sigma) {
  const int k = static_cast<int>(sigma.eta[0].size());
  const int n = flat_output_count(k) - kInvariantInputs;
  FlatOutputsT<FlatAD> out;
  int index = 0;
  for (int d = 0; d < 5; ++d)
    for (int i = 0; i < 3; ++i) out.c[d][i] = d < 2 ? FlatAD(sigma.c[d][i]) : FlatAD(sigma.c[d][i], n, index++);
  for (int d = 0; d < 3; ++d) out.yaw[d] = FlatAD(sigma.yaw[d], n, index++);
  for (int d = 0; d < 3; ++d) {
    out.eta[d].resize(k);
    for (int j = 0; j < k; ++j) out.eta[d][j] = FlatAD(sigma.eta[d][j], n, index++);
  }
  return out;
}

FlatnessJacobian with_jacobian(const Model& model, const FlatOutputs& sigma, bool inputs) {
  const int k = model.dof(), n = flat_output_count(k) - kInvariantInputs;
  const FlatnessMapT<FlatAD> m = flatness_map_impl<FlatAD>(model, seed(sigma), inputs);
  FlatnessJacobian out;
  out.jacobian.setZero(24 + k, flat_output_count(k));
  out.value.singularity = m.singularity;
  out.value.margins = m.margins;
  auto put_scalar = [&](int row, const FlatAD& x, double& value) {
    value = x.value();
    if (x.derivatives().size() == n) out.jacobian.row(row).tail(n) = x.derivatives().transpose();
  };
  auto put = [&](int row, const auto& x, auto& value) {
    for (int i = 0; i < x.size(); ++i) put_scalar(row + i, x[i], value[i]);
  };
  FlatnessMap& v = out.value;
  if (m.singularity != Singularity::None) {  // as flatness_map: zeros, flagged
    v = flatness_map(model, sigma);
    return out;
  }
  v.q = sigma.eta[0];
  v.dq = sigma.eta[1];
  v.ddq = sigma.eta[2];
  v.tau_joints.resize(k);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v.R_WB(r, c) = m.R_WB(r, c).value();
  put(FlatnessJacobian::kPosition, m.p_WB, v.p_WB);
  put(FlatnessJacobian::kRollPitchYaw, m.rpy, v.rpy);
  put(FlatnessJacobian::kVelocity, m.v_W, v.v_W);
  put(FlatnessJacobian::kAcceleration, m.a_W, v.a_W);
  put(FlatnessJacobian::kBodyRate, m.w_B, v.w_B);
  put(FlatnessJacobian::kBodyRateDot, m.dw_B, v.dw_B);
  put_scalar(FlatnessJacobian::kThrust, m.thrust, v.thrust);
  put_scalar(FlatnessJacobian::kThrustDot, m.thrust_dot, v.thrust_dot);
  put_scalar(FlatnessJacobian::kThrustDdot, m.thrust_ddot, v.thrust_ddot);
  put(FlatnessJacobian::kBaseTorque, m.tau_B, v.tau_B);
  put(FlatnessJacobian::kJointTorque, m.tau_joints, v.tau_joints);
  for (int i = 0; i < 3; ++i) {
    v.p_B[i] = m.p_B[i].value();
    v.l_B[i] = m.l_B[i].value();
  }
  out.jacobian.block<3, 3>(FlatnessJacobian::kPosition, 0).setIdentity();
  out.jacobian.block<3, 3>(FlatnessJacobian::kVelocity, 3).setIdentity();
  return out;
}

// The pose alone: it depends on c, d2c, yaw and eta only, so its dual numbers seed those
// 4 + k (the map's seed 12 + 3k, through jets of three coefficients each).
using PoseDerivatives = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4 + kMaxArmJoints, 1>;
using PoseAD = Eigen::AutoDiffScalar<PoseDerivatives>;
inline double value_of(const PoseAD& x) { return x.value(); }

template <class T>
struct PoseT {
  Eigen::Matrix<T, 3, 1> p_WB, rpy;
  Eigen::Matrix<T, 3, 3> R_WB;
};

// The same formulas as the map's order-0 terms (thrust_attitude, body_poses, base_origin).
template <class T>
PoseT<T> pose_impl(const Model& model, const Eigen::Matrix<T, 3, 1>& c, const Eigen::Matrix<T, 3, 1>& c_ddot,
                   const T& yaw, const Eigen::Matrix<T, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1>& q) {
  using std::cos;
  using std::sin;
  BodyPoses<T> bodies;
  bodies.eta = q;
  body_poses(model, bodies);
  const Eigen::Matrix<T, 3, 1> a(c_ddot.x(), c_ddot.y(), c_ddot.z() + model.gravity);
  const T sin_yaw = sin(yaw), cos_yaw = cos(yaw);
  T thrust;
  PoseT<T> out;
  thrust_attitude<T>(model.total_mass(), a, sin_yaw, cos_yaw, thrust, out.R_WB);
  out.p_WB = base_origin<T>(model, c, out.R_WB, bodies.Delta_B);
  out.rpy = roll_pitch_yaw<T>(out.R_WB, cos_yaw, sin_yaw, yaw);
  return out;
}

// The map's fields other than the pose are zero; singular as the map is.
FlatnessMap pose_map(const Model& model, const FlatOutputs& sigma) {
  FlatnessMap out;
  zero_fill(out, model.dof());
  if (check_singularity(model, sigma, out)) return out;
  const PoseT<double> pose = pose_impl<double>(model, sigma.c[0], sigma.c[2], sigma.yaw[0], sigma.eta[0]);
  out.p_WB = pose.p_WB;
  out.R_WB = pose.R_WB;
  out.rpy = pose.rpy;
  out.q = sigma.eta[0];
  if (!outputs_finite(out)) {
    zero_fill(out, model.dof());
    out.singularity = Singularity::NonFinite;
  }
  return out;
}

}  // namespace

FlatnessMap flatness_pose(const Model& model, const FlatOutputs& sigma) { return pose_map(model, sigma); }

FlatnessJacobian flatness_pose_with_jacobian(const Model& model, const FlatOutputs& sigma) {
  const int k = model.dof(), n = 4 + k;
  FlatnessJacobian out;
  out.value = pose_map(model, sigma);
  out.jacobian.setZero(24 + k, flat_output_count(k));
  if (out.value.singularity != Singularity::None) return out;
  Eigen::Matrix<PoseAD, 3, 1> c, c_ddot;
  for (int i = 0; i < 3; ++i) {
    c[i] = PoseAD(sigma.c[0][i]);
    c_ddot[i] = PoseAD(sigma.c[2][i], n, i);
  }
  const PoseAD yaw(sigma.yaw[0], n, 3);
  Eigen::Matrix<PoseAD, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1> q(k);
  for (int j = 0; j < k; ++j) q[j] = PoseAD(sigma.eta[0][j], n, 4 + j);
  const PoseT<PoseAD> pose = pose_impl<PoseAD>(model, c, c_ddot, yaw, q);
  // Columns as FlatnessJacobian's: d2c at 6, yaw at 15, eta at 18; d p_WB / dc = I.
  auto put = [&](int row, const PoseAD& x) {
    if (x.derivatives().size() != n) return;
    out.jacobian.block<1, 3>(row, 6) = x.derivatives().head<3>().transpose();
    out.jacobian(row, 15) = x.derivatives()[3];
    out.jacobian.row(row).segment(18, k) = x.derivatives().tail(k).transpose();
  };
  for (int i = 0; i < 3; ++i) {
    put(FlatnessJacobian::kPosition + i, pose.p_WB[i]);
    put(FlatnessJacobian::kRollPitchYaw + i, pose.rpy[i]);
  }
  out.jacobian.block<3, 3>(FlatnessJacobian::kPosition, 0).setIdentity();
  return out;
}

FlatnessMap flatness_map(const Model& model, const FlatOutputs& sigma) { return flatness_map_impl<double>(model, sigma); }
FlatnessMap flatness_motion(const Model& model, const FlatOutputs& sigma) {
  return flatness_map_impl<double>(model, sigma, false);
}

FlatnessJacobian flatness_map_with_jacobian(const Model& model, const FlatOutputs& sigma) {
  return with_jacobian(model, sigma, true);
}

FlatnessJacobian flatness_motion_with_jacobian(const Model& model, const FlatOutputs& sigma) {
  return with_jacobian(model, sigma, false);
}

}  // namespace amflat
