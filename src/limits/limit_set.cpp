#include "amflat/limits/limit_set.hpp"

#include "amflat/model/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <locale>
#include <sstream>
#include <stdexcept>

namespace amflat {

bool is_input_limit(LimitKind kind) {
  switch (kind) {
    case LimitKind::ThrustMin:
    case LimitKind::ThrustMax:
    case LimitKind::RotorMin:
    case LimitKind::RotorMax:
    case LimitKind::BaseTorque:
    case LimitKind::JointTorque: return true;
    default: return false;
  }
}

bool is_world_limit(LimitKind kind) { return kind == LimitKind::PositionMin || kind == LimitKind::PositionMax; }

std::string to_string(LimitId id) {
  const std::string i = std::to_string(id.index + 1);
  static const char* const kAxis[3] = {"x", "y", "z"};
  const char* axis = kAxis[std::clamp(id.index, 0, 2)];
  switch (id.kind) {
    case LimitKind::ThrustMin: return "thrust_min";
    case LimitKind::ThrustMax: return "thrust_max";
    case LimitKind::RotorMin: return "rotor" + i + "_min";
    case LimitKind::RotorMax: return "rotor" + i + "_max";
    case LimitKind::Tilt: return "tilt";
    case LimitKind::BodyRateRollPitch: return "body_rate_roll_pitch";
    case LimitKind::BodyRateYaw: return "body_rate_yaw";
    case LimitKind::Speed: return "speed";
    case LimitKind::BaseTorque: return std::string("tau_") + axis;
    case LimitKind::JointTorque: return "tau" + i;
    case LimitKind::JointMin: return "q" + i + "_min";
    case LimitKind::JointMax: return "q" + i + "_max";
    case LimitKind::JointRate: return "dq" + i;
    case LimitKind::JointAcceleration: return "ddq" + i;
    case LimitKind::PositionMin: return std::string(axis) + "_min";
    case LimitKind::PositionMax: return std::string(axis) + "_max";
  }
  return "?";
}

namespace {
struct ReserveWords {
  const char* option;
  const char* name;
};
// Indexed by ReserveKind: None, Actuator, Tilt, JointRate.
constexpr ReserveWords kReserveWords[] = {
    {"", "no"}, {"--actuator-reserve", "actuator"}, {"--tilt-reserve", "tilt"}, {"--joint-rate-reserve", "joint rate"}};
}  // namespace

const char* reserve_option(ReserveKind kind) { return kReserveWords[static_cast<int>(kind)].option; }
const char* reserve_name(ReserveKind kind) { return kReserveWords[static_cast<int>(kind)].name; }

double reserve_fraction(const LimitReserves& r, ReserveKind kind) {
  switch (kind) {
    case ReserveKind::Actuator: return r.actuator;
    case ReserveKind::Tilt: return r.tilt;
    case ReserveKind::JointRate: return r.joint_rate;
    case ReserveKind::None: break;
  }
  return 0.0;
}

void validate_reserves(const LimitReserves& r) {
  auto check = [](double v, const char* name) {
    if (v >= 0.0 && v < kMaxReserve) return;
    std::ostringstream s;
    s.imbue(std::locale::classic());
    s << name << " must be in [0, " << kMaxReserve << "), got " << v;
    throw std::invalid_argument(s.str());
  };
  check(r.actuator, "actuator_reserve");
  check(r.tilt, "tilt_reserve");
  check(r.joint_rate, "joint_rate_reserve");
}

LimitSample limit_sample(const FlatnessMap& m) {
  LimitSample s;
  s.thrust = m.thrust;
  s.tau_B = m.tau_B;
  s.cos_tilt = m.R_WB(2, 2);
  s.w_B = m.w_B;
  s.v_W = m.v_W;
  s.p_WB = m.p_WB;
  s.q = m.q;
  s.dq = m.dq;
  s.ddq = m.ddq;
  s.tau_joints = m.tau_joints;
  return s;
}

LimitSample limit_sample(const TrajectorySample& t) {
  LimitSample s;
  s.thrust = t.thrust;
  s.tau_B = t.tau_B;
  s.cos_tilt = cos_tilt_from_rpy(t.rpy);
  s.w_B = t.w_B;
  s.v_W = t.v_W;
  s.p_WB = t.p_WB;
  s.q = t.q;
  s.dq = t.dq;
  s.ddq = t.ddq;
  s.tau_joints = t.tau_joints;
  s.rotors = t.rotors;
  return s;
}

LimitSample hover_sample(const ControlInput& u, const Eigen::Vector3d& p_WB, const Eigen::VectorXd& q) {
  LimitSample s;
  s.thrust = u.thrust;
  s.tau_B = u.tau_B;
  s.tau_joints = u.tau_joints;
  s.p_WB = p_WB;
  s.q = q;
  s.dq = s.ddq = Eigen::VectorXd::Zero(q.size());
  return s;
}

void fill_rotor_thrusts(const LimitSet& limits, std::vector<TrajectorySample>& samples) {
  if (!limits.rotors()) return;
  for (TrajectorySample& s : samples)
    s.rotors = limits.rotor_thrusts(base_wrench(s.thrust, s.tau_B), false);
}

void LimitSet::add_limit(LimitId id, BoundSide side, double limit, double bound, double scale, const char* unit,
                         std::string label, ReserveKind reserve) {
  Limit l;
  l.id = id;
  l.name = to_string(id);
  l.side = side;
  l.limit = limit;
  l.bound = bound;
  l.scale = std::max(scale, 1e-12);
  l.unit = unit;
  l.label = std::move(label);
  l.reserve = reserve;
  limits_.push_back(std::move(l));
}

void LimitSet::add_row(Row row, int index, double lower, double upper, double scale) {
  row_defs_.push_back({row, index});
  const Eigen::Index n = row_lower_.size();
  row_lower_.conservativeResize(n + 1);
  row_upper_.conservativeResize(n + 1);
  row_scale_.conservativeResize(n + 1);
  row_lower_[n] = lower;
  row_upper_[n] = upper;
  row_scale_[n] = std::max(scale, 1e-12);
}

LimitSet::LimitSet(const Scene& scene, const LimitReserves& reserves) : dof_(scene.robot.dof()), reserves_(reserves) {
  validate_reserves(reserves);
  build(make_model(scene), &scene.world);
}

LimitSet::LimitSet(const Model& model, const LimitReserves& reserves) : dof_(model.dof()), reserves_(reserves) {
  validate_reserves(reserves);
  build(model, nullptr);
}

void LimitSet::build(const Model& model, const WorldDescription* world) {
  const ActuatorLimits& a = model.limits;
  const LimitReserves& reserves = reserves_;
  const double ra = reserves.actuator;
  constexpr double inf = std::numeric_limits<double>::infinity();
  using K = LimitKind;
  using S = BoundSide;
  using R = ReserveKind;

  // The limits, in the order reports list them.
  if (a.thrust_given) {
    const double range = a.thrust_max - a.thrust_min, half = 0.5 * range;
    add_limit({K::ThrustMin, 0}, S::Lower, a.thrust_min, a.thrust_min + ra * range, half, "N", "thrust", R::Actuator);
    add_limit({K::ThrustMax, 0}, S::Upper, a.thrust_max, a.thrust_max - ra * range, half, "N", "thrust", R::Actuator);
  }
  if (!model.rotors.empty()) {
    rotors_.emplace(model.rotors, 0.0);
    reserved_rotors_.emplace(model.rotors, ra);
    for (std::size_t i = 0; i < model.rotors.size(); ++i) {
      const RotorDescription& r = model.rotors[i];
      const double range = r.thrust_max - r.thrust_min, half = 0.5 * range;
      const int n = static_cast<int>(i);
      const std::string label = "rotor " + std::to_string(i + 1) + " thrust";
      add_limit({K::RotorMin, n}, S::Lower, r.thrust_min, r.thrust_min + ra * range, half, "N", label, R::Actuator);
      add_limit({K::RotorMax, n}, S::Upper, r.thrust_max, r.thrust_max - ra * range, half, "N", label, R::Actuator);
    }
  }
  const double tilt = (1.0 - reserves.tilt) * a.tilt_max;
  add_limit({K::Tilt, 0}, S::Upper, a.tilt_max, tilt, a.tilt_max, "rad", "tilt", R::Tilt);
  if (std::isfinite(a.body_rate_roll_pitch_max))
    add_limit({K::BodyRateRollPitch, 0}, S::Upper, a.body_rate_roll_pitch_max, a.body_rate_roll_pitch_max,
              a.body_rate_roll_pitch_max, "rad/s", "roll-pitch body rate", R::None);
  if (std::isfinite(a.body_rate_yaw_max))
    add_limit({K::BodyRateYaw, 0}, S::Magnitude, a.body_rate_yaw_max, a.body_rate_yaw_max, a.body_rate_yaw_max,
              "rad/s", "yaw body rate", R::None);
  if (std::isfinite(a.speed_max))
    add_limit({K::Speed, 0}, S::Upper, a.speed_max, a.speed_max, a.speed_max, "m/s", "speed", R::None);
  if (a.base_torque_given)
    for (int i = 0; i < 3; ++i) {
      const double m = a.base_torque_max[i];
      add_limit({K::BaseTorque, i}, S::Magnitude, m, (1.0 - ra) * m, m, "N m",
                "base torque " + to_string(LimitId{K::BaseTorque, i}), R::Actuator);
    }
  const int k = dof_;
  auto joint = [](int j) { return "joint " + std::to_string(j + 1); };
  for (int j = 0; j < k; ++j) {
    const double m = model.joints[j].limits.tau_max;
    add_limit({K::JointTorque, j}, S::Magnitude, m, (1.0 - ra) * m, m, "N m", joint(j) + " torque", R::Actuator);
  }
  for (int j = 0; j < k; ++j) {
    const JointLimits& l = model.joints[j].limits;
    const double half = 0.5 * (l.q_max - l.q_min);
    add_limit({K::JointMin, j}, S::Lower, l.q_min, l.q_min, half, "rad", joint(j) + " angle", R::None);
    add_limit({K::JointMax, j}, S::Upper, l.q_max, l.q_max, half, "rad", joint(j) + " angle", R::None);
  }
  for (int j = 0; j < k; ++j) {
    const double m = model.joints[j].limits.dq_max;
    add_limit({K::JointRate, j}, S::Magnitude, m, (1.0 - reserves.joint_rate) * m, m, "rad/s", joint(j) + " rate",
              R::JointRate);
  }
  for (int j = 0; j < k; ++j) {
    const double m = model.joints[j].limits.ddq_max;
    if (std::isfinite(m))
      add_limit({K::JointAcceleration, j}, S::Magnitude, m, m, m, "rad/s^2", joint(j) + " acceleration", R::None);
  }
  for (int i = 0; world && i < 3; ++i) {
    const WorldDescription& w = *world;
    const double half = 0.5 * (w.bounds_max[i] - w.bounds_min[i]);
    const std::string label = "base " + to_string(LimitId{K::PositionMin, i}).substr(0, 1) + " position";
    add_limit({K::PositionMin, i}, S::Lower, w.bounds_min[i], w.bounds_min[i], half, "m", label, R::None);
    add_limit({K::PositionMax, i}, S::Upper, w.bounds_max[i], w.bounds_max[i], half, "m", label, R::None);
  }

  // The rows, at the reserved bounds.
  auto bound_of = [&](LimitId id) { return limits_[static_cast<std::size_t>(find(id))].bound; };
  if (a.thrust_given)
    add_row(Row::Thrust, 0, bound_of({K::ThrustMin, 0}), bound_of({K::ThrustMax, 0}), a.thrust_max);
  if (reserved_rotors_) {
    const WrenchPolytope& p = reserved_rotors_->polytope();
    for (Eigen::Index r = 0; r < p.h.size(); ++r)
      add_row(Row::Facet, static_cast<int>(r), -inf, p.h[r], std::max(1.0, std::abs(p.h[r])));
  }
  add_row(Row::Tilt, 0, std::cos(tilt), inf, 1.0);
  if (std::isfinite(a.body_rate_roll_pitch_max)) {
    const double b = a.body_rate_roll_pitch_max;
    add_row(Row::BodyRateRollPitch, 0, -inf, b * b, b * b);
  }
  if (std::isfinite(a.body_rate_yaw_max)) add_row(Row::BodyRateYaw, 0, -a.body_rate_yaw_max, a.body_rate_yaw_max, a.body_rate_yaw_max);
  if (std::isfinite(a.speed_max)) add_row(Row::Speed, 0, -inf, a.speed_max * a.speed_max, a.speed_max * a.speed_max);
  if (a.base_torque_given)
    for (int i = 0; i < 3; ++i) {
      const double b = bound_of({K::BaseTorque, i});
      add_row(Row::BaseTorque, i, -b, b, b);
    }
  for (int j = 0; j < k; ++j) {
    const double b = bound_of({K::JointTorque, j});
    add_row(Row::JointTorque, j, -b, b, b);
  }
  for (int j = 0; j < k; ++j) {
    const double lo = bound_of({K::JointMin, j}), hi = bound_of({K::JointMax, j});
    add_row(Row::Joint, j, lo, hi, std::max(std::abs(lo), std::abs(hi)));
  }
  for (int j = 0; j < k; ++j) {
    const double b = bound_of({K::JointRate, j});
    add_row(Row::JointRate, j, -b, b, b);
  }
  for (int j = 0; j < k; ++j) {
    const int at = find({K::JointAcceleration, j});
    if (at < 0) continue;
    const double b = limits_[static_cast<std::size_t>(at)].bound;
    add_row(Row::JointAcceleration, j, -b, b, b);
  }
  for (int i = 0; world && i < 3; ++i) {
    const double lo = world->bounds_min[i], hi = world->bounds_max[i];
    add_row(Row::Position, i, lo, hi, std::max({std::abs(lo), std::abs(hi), 1.0}));
  }
}

int LimitSet::find(LimitId id) const {
  for (std::size_t i = 0; i < limits_.size(); ++i)
    if (limits_[i].id == id) return static_cast<int>(i);
  return -1;
}

Eigen::VectorXd LimitSet::rotor_thrusts(const Eigen::Vector4d& w, bool reserved) const {
  if (!rotors_) return {};
  const RotorActuation::Allocation planned = reserved_rotors_->allocate(w);
  if (planned.within_ranges || reserved) return planned.f;
  return rotors_->allocate(w).f;
}

void LimitSet::evaluate(const LimitSample& s, bool reserved, Eigen::VectorXd& values) const {
  values.resize(static_cast<Eigen::Index>(limits_.size()));
  const Eigen::VectorXd f =
      s.rotors.size() > 0 ? s.rotors : rotor_thrusts(base_wrench(s.thrust, s.tau_B), reserved);
  for (std::size_t i = 0; i < limits_.size(); ++i) {
    const LimitId id = limits_[i].id;
    double v = 0.0;
    switch (id.kind) {
      case LimitKind::ThrustMin:
      case LimitKind::ThrustMax: v = s.thrust; break;
      case LimitKind::RotorMin:
      case LimitKind::RotorMax: v = f[id.index]; break;
      // acos loses precision near 0 tilt, where no bound is near.
      case LimitKind::Tilt: v = tilt_from_cos(s.cos_tilt); break;
      case LimitKind::BodyRateRollPitch: v = std::hypot(s.w_B[0], s.w_B[1]); break;
      case LimitKind::BodyRateYaw: v = s.w_B[2]; break;
      case LimitKind::Speed: v = s.v_W.norm(); break;
      case LimitKind::BaseTorque: v = s.tau_B[id.index]; break;
      case LimitKind::JointTorque: v = s.tau_joints[id.index]; break;
      case LimitKind::JointMin:
      case LimitKind::JointMax: v = s.q[id.index]; break;
      case LimitKind::JointRate: v = s.dq[id.index]; break;
      case LimitKind::JointAcceleration: v = s.ddq[id.index]; break;
      case LimitKind::PositionMin:
      case LimitKind::PositionMax: v = s.p_WB[id.index]; break;
    }
    values[static_cast<Eigen::Index>(i)] = v;
  }
}

double LimitSet::margin(int index, double value, bool reserved) const {
  const Limit& l = limits_[static_cast<std::size_t>(index)];
  const double b = reserved ? l.bound : l.limit;
  switch (l.side) {
    case BoundSide::Lower: return value - b;
    case BoundSide::Upper: return b - value;
    case BoundSide::Magnitude: return b - std::abs(value);
  }
  return 0.0;
}

double LimitSet::signed_bound(int index, double value, bool reserved) const {
  const Limit& l = limits_[static_cast<std::size_t>(index)];
  const double b = reserved ? l.bound : l.limit;
  return l.side == BoundSide::Magnitude && value < 0.0 ? -b : b;
}

double LimitSet::tolerance(int index, bool reserved) const {
  const Limit& l = limits_[static_cast<std::size_t>(index)];
  return 1e-9 * std::max(std::abs(reserved ? l.bound : l.limit), 1e-3);
}

std::vector<int> LimitSet::violated(const LimitSample& sample, bool reserved) const {
  Eigen::VectorXd values;
  evaluate(sample, reserved, values);
  return violated(values, reserved);
}

std::vector<int> LimitSet::violated(const Eigen::VectorXd& values, bool reserved) const {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(limits_.size()); ++i)
    if (margin(i, values[i], reserved) < -tolerance(i, reserved)) out.push_back(i);
  return out;
}

bool LimitSet::row_values(const FlatnessJacobian& with, Eigen::VectorXd& g, Eigen::MatrixXd* jacobian) const {
  const FlatnessMap& m = with.value;
  if (m.singularity != Singularity::None) return false;
  const int k = dof_;
  g.resize(rows());
  if (jacobian) jacobian->setZero(rows(), flat_output_count(k));
  using J = FlatnessJacobian;
  const Eigen::MatrixXd& D = with.jacobian;
  const Eigen::Vector4d w = base_wrench(m.thrust, m.tau_B);
  // Rows are written in place: no temporaries per row (this runs per collocation point).
  for (int r = 0; r < rows(); ++r) {
    const RowDef def = row_defs_[static_cast<std::size_t>(r)];
    const int i = def.index;
    auto row = [&]() { return jacobian->row(r); };
    switch (def.row) {
      case Row::Thrust:
        g[r] = m.thrust;
        if (jacobian) row() = D.row(J::kThrust);
        break;
      case Row::Facet: {
        // The whole facet block at its first row: H (T, tau) and H d(T, tau)/dsigma.
        if (i != 0) break;
        const WrenchPolytope& p = reserved_rotors_->polytope();
        const Eigen::Index n = p.h.size();
        g.segment(r, n).noalias() = p.H * w;
        if (jacobian) {
          Eigen::Matrix<double, 4, Eigen::Dynamic> dw(4, D.cols());
          dw.row(0) = D.row(J::kThrust);
          dw.bottomRows<3>() = D.middleRows<3>(J::kBaseTorque);
          jacobian->middleRows(r, n).noalias() = p.H * dw;
        }
        break;
      }
      case Row::Tilt: {
        // (R_WB)_zz = cos(roll) cos(pitch).
        const double cr = std::cos(m.rpy[0]), sr = std::sin(m.rpy[0]), cp = std::cos(m.rpy[1]), sp = std::sin(m.rpy[1]);
        g[r] = cr * cp;
        if (jacobian) row() = -sr * cp * D.row(J::kRollPitchYaw) - cr * sp * D.row(J::kRollPitchYaw + 1);
        break;
      }
      case Row::BodyRateRollPitch:
        g[r] = m.w_B[0] * m.w_B[0] + m.w_B[1] * m.w_B[1];
        if (jacobian) row() = 2.0 * m.w_B[0] * D.row(J::kBodyRate) + 2.0 * m.w_B[1] * D.row(J::kBodyRate + 1);
        break;
      case Row::BodyRateYaw:
        g[r] = m.w_B[2];
        if (jacobian) row() = D.row(J::kBodyRate + 2);
        break;
      case Row::Speed:
        g[r] = m.v_W.squaredNorm();
        if (jacobian) row().noalias() = 2.0 * m.v_W.transpose() * D.middleRows(J::kVelocity, 3);
        break;
      case Row::BaseTorque:
        g[r] = m.tau_B[i];
        if (jacobian) row() = D.row(J::kBaseTorque + i);
        break;
      case Row::JointTorque:
        g[r] = m.tau_joints[i];
        if (jacobian) row() = D.row(J::kJointTorque + i);
        break;
      case Row::Joint:
      case Row::JointRate:
      case Row::JointAcceleration: {
        // The joints are flat outputs themselves: eta, deta, d2eta (the row is a unit vector;
        // the Jacobian was zeroed above).
        const int order = def.row == Row::Joint ? 0 : def.row == Row::JointRate ? 1 : 2;
        g[r] = order == 0 ? m.q[i] : order == 1 ? m.dq[i] : m.ddq[i];
        if (jacobian) (*jacobian)(r, 18 + order * k + i) = 1.0;
        break;
      }
      case Row::Position:
        g[r] = m.p_WB[i];
        if (jacobian) row() = D.row(J::kPosition + i);
        break;
    }
  }
  return g.allFinite();
}

}  // namespace amflat
