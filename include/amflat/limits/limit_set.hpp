// The robot's limits as one set of named constraints, built once from the scene: the names,
// bounds, reserves, units and the one evaluation of each from an instant of a motion, used by
// every stage (hover check, planner, optimizer, dense check, audit, tracking, reports).
//
// Each limit bounds one scalar of the motion at an instant, in the quantity's own unit:
//   thrust_min / thrust_max   total thrust T (N), when the scene gives the box
//   rotorI_min / rotorI_max   rotor I's thrust (N), from the allocation of (T, tau_B), with rotors
//   tilt                      the angle between z_B and the vertical (rad)
//   body_rate_roll_pitch      |(w_x, w_y)| (rad/s), body_rate_yaw |w_z| (rad/s), when given
//   speed                     |v_W| of the base origin (m/s), when given
//   tau_x, tau_y, tau_z       base torques (N m), when the scene gives the box
//   tauJ, qJ_min, qJ_max, dqJ joint torques, angles and rates; ddqJ joint accelerations, when given
//   x_min .. z_max            the base origin within the world bounds (m)
// A limit's `bound` is what plans keep within: its `limit` less a reserve kept for the
// tracking feedback (actuators: thrust and rotor ranges shrink at both ends, torques scale
// down; the tilt and the joint rates have their own reserves).
#pragma once

#include "amflat/flatness/flatness_map.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/model/control_input.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rotor_actuation.hpp"
#include "amflat/scene/scene.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace amflat {

enum class LimitKind : std::uint8_t {
  ThrustMin,
  ThrustMax,
  RotorMin,  // index: rotor
  RotorMax,
  Tilt,
  BodyRateRollPitch,
  BodyRateYaw,
  Speed,
  BaseTorque,  // index: axis (0 = x)
  JointTorque,  // index: joint
  JointMin,
  JointMax,
  JointRate,
  JointAcceleration,
  PositionMin,  // index: axis
  PositionMax,
};

struct LimitId {
  LimitKind kind = LimitKind::ThrustMin;
  int index = 0;
  bool operator==(const LimitId& o) const { return kind == o.kind && index == o.index; }
};

// An actuator's limit (thrust, rotors, base and joint torques): what a static input can break.
bool is_input_limit(LimitKind kind);
// The world bounds (x_min .. z_max): the planner's box, not a limit of the robot.
bool is_world_limit(LimitKind kind);

// The one spelling of each name ("rotor3_max", "tilt", "q1_min"); indices count from 1 in names.
std::string to_string(LimitId id);

// value >= bound, value <= bound, or |value| <= bound.
enum class BoundSide : std::uint8_t { Lower, Upper, Magnitude };

// Which reserve shrinks a limit, and the option that sets it.
enum class ReserveKind : std::uint8_t { None, Actuator, Tilt, JointRate };
const char* reserve_option(ReserveKind kind);  // "--actuator-reserve", ...
const char* reserve_name(ReserveKind kind);    // "actuator", "tilt", "joint rate"
double reserve_fraction(const struct LimitReserves& reserves, ReserveKind kind);

struct Limit {
  LimitId id;
  std::string name;   // to_string(id)
  BoundSide side = BoundSide::Upper;
  double limit = 0.0;  // the scene's bound (> 0 for a magnitude)
  double bound = 0.0;  // with the reserve
  // The distance from the limit to where the quantity is unloaded: usage = 1 - margin / scale.
  double scale = 1.0;
  const char* unit = "";
  std::string label;  // in findings: "joint 2 torque", "rotor 3 thrust"
  ReserveKind reserve = ReserveKind::None;
};

struct LimitReserves {
  double actuator = 0.1;    // fraction of the thrust and rotor ranges (each end) and torque limits
  double tilt = 0.05;       // fraction of tilt_max
  double joint_rate = 0.1;  // fraction of each joint's rate limit
};
constexpr double kMaxReserve = 0.5;  // every reserve in [0, kMaxReserve)
// Throws std::invalid_argument naming the reserve out of range.
void validate_reserves(const LimitReserves& reserves);

// What the limits bound at one instant of a motion.
struct LimitSample {
  double thrust = 0.0;                              // N
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();  // N m
  double cos_tilt = 1.0;                            // z_B . e_z
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();    // rad/s
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();    // m/s, base origin
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();   // m
  Eigen::VectorXd q, dq, ddq, tau_joints;
  // N, the rotor thrusts when the motion gives them (a trajectory file's columns); empty: the
  // allocation of (thrust, tau_B) is used.
  Eigen::VectorXd rotors;
};
LimitSample limit_sample(const FlatnessMap& map);
LimitSample limit_sample(const TrajectorySample& sample);
// A hover: level, at rest, held by the static input u.
LimitSample hover_sample(const ControlInput& u, const Eigen::Vector3d& p_WB, const Eigen::VectorXd& q);

class LimitSet;
// Each sample's rotor thrusts (TrajectorySample::rotors, the file's rotor1 .. rotorN), for a
// robot with rotors: LimitSet::rotor_thrusts of its (thrust, tau_B). No change without rotors.
void fill_rotor_thrusts(const LimitSet& limits, std::vector<TrajectorySample>& samples);

class LimitSet {
 public:
  // Throws std::invalid_argument on reserves out of range.
  explicit LimitSet(const Scene& scene, const LimitReserves& reserves = {});
  // The robot's limits alone (no world bounds): what a closed loop on a model is held to.
  explicit LimitSet(const Model& model, const LimitReserves& reserves = {});

  const std::vector<Limit>& limits() const { return limits_; }
  const LimitReserves& reserves() const { return reserves_; }
  int dof() const { return dof_; }
  // The rotors with their true ranges and with the reserved ones (absent without rotors).
  const std::optional<RotorActuation>& rotors() const { return rotors_; }
  const std::optional<RotorActuation>& reserved_rotors() const { return reserved_rotors_; }
  // Index of a limit in limits(), or -1.
  int find(LimitId id) const;

  // The rotor thrusts for w = (T, tau_B): the allocation within the reserved ranges, what a
  // plan is made to fly (for the true limits too, where it exists: the file, the fine check
  // and the audit then speak of the same thrusts); else, for the true limits, within the true
  // ranges; beyond those, the allocation that shows which rotors fall short
  // (RotorActuation::allocate). Empty without rotors.
  Eigen::VectorXd rotor_thrusts(const Eigen::Vector4d& w, bool reserved) const;
  // Each limit's value at the sample, in the order of limits(); rotor thrusts from the sample
  // where it has them, else rotor_thrusts.
  void evaluate(const LimitSample& sample, bool reserved, Eigen::VectorXd& values) const;
  // Signed distance inside the bound (reserved) or the limit; < 0 violates it.
  double margin(int limit, double value, bool reserved) const;
  // The bound's value carrying the sign of `value` for magnitudes (for messages).
  double signed_bound(int limit, double value, bool reserved) const;
  // What counts as beyond a bound: more than 1e-9 of its size (1e-3 at least), the audit's rule.
  double tolerance(int limit, bool reserved) const;
  // The limits the sample violates (beyond the tolerance), by index.
  std::vector<int> violated(const LimitSample& sample, bool reserved) const;
  std::vector<int> violated(const Eigen::VectorXd& values, bool reserved) const;  // values from evaluate

  // ---- The limits as smooth NLP rows: lower <= g(sigma) <= upper at the reserved bounds,
  // with exact Jacobians through the flatness map. Tilt as cos(tilt) >= cos(bound), speed and
  // roll-pitch rate as squares, the rotor set as the reserved wrench polytope's facets.
  int rows() const { return static_cast<int>(row_lower_.size()); }
  const Eigen::VectorXd& row_lower() const { return row_lower_; }
  const Eigen::VectorXd& row_upper() const { return row_upper_; }
  // Scale of a row's value (Ipopt's constraint scaling).
  const Eigen::VectorXd& row_scale() const { return row_scale_; }
  // Returns false at a singularity of the map (values then unusable).
  bool row_values(const FlatnessJacobian& map, Eigen::VectorXd& g, Eigen::MatrixXd* jacobian) const;

 private:
  enum class Row : std::uint8_t {
    Thrust, Facet, Tilt, BodyRateRollPitch, BodyRateYaw, Speed, BaseTorque, JointTorque, Joint, JointRate,
    JointAcceleration, Position
  };
  struct RowDef {
    Row row;
    int index;
  };
  void add_limit(LimitId id, BoundSide side, double limit, double bound, double scale, const char* unit,
                 std::string label, ReserveKind reserve);
  void add_row(Row row, int index, double lower, double upper, double scale);
  void build(const Model& model, const WorldDescription* world);

  int dof_ = 0;
  LimitReserves reserves_;
  std::vector<Limit> limits_;
  std::optional<RotorActuation> rotors_, reserved_rotors_;
  std::vector<RowDef> row_defs_;
  Eigen::VectorXd row_lower_, row_upper_, row_scale_;
};

}  // namespace amflat
