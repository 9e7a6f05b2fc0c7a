// The differential-flatness map of the paper's main theorem: from the flat outputs
// sigma = [p_e = m_t c_dot, yaw, eta] and their derivatives to the full state and inputs.
//
// Planning works in the system CoM position c (world), whose integration constant fixes the
// base position; c is needed up to its 4th derivative, yaw and eta up to their 2nd. Time
// derivatives are propagated exactly with Taylor jets (math/jet.hpp); the map is templated
// on the scalar so that the same code yields exact derivatives with respect to the flat
// outputs (Eigen AutoDiff). The payload mass in effect is the model's (set_payload_mass).
#pragma once

#include "amflat/io/trajectory_file.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"

#include <Eigen/Core>

#include <array>
#include <string>

namespace amflat {

template <class S>
struct FlatOutputsT {
  std::array<Eigen::Matrix<S, 3, 1>, 5> c;          // CoM in W, m, and its derivatives 1..4
  std::array<S, 3> yaw;                             // rad, rad/s, rad/s^2
  std::array<Eigen::Matrix<S, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1>, 3> eta;  // joint angles and derivatives 1..2
};
using FlatOutputs = FlatOutputsT<double>;

// The singular set of the map (the paper's "kappa pi / 2" includes 0 by a slip): free fall
// (T = 0) and |roll| or |pitch| = pi/2; and flat outputs too large to map in doubles.
enum class Singularity { None, FreeFall, RollPitch, NonFinite };
const char* to_string(Singularity s);

// Distances from the singular set, always finite.
struct SingularityMargins {
  double thrust = 0.0;  // N: the thrust T itself, the distance from T = 0
  double roll = 0.0;    // rad, pi/2 - |roll| (negative beyond)
  double pitch = 0.0;   // rad, pi/2 - |pitch| (negative beyond)
};

struct SingularityCheck {
  Singularity kind = Singularity::None;
  SingularityMargins margins;
};

// Classifies a thrust T along z_B (unit, in W) with the given yaw: singular when
// T <= 1e-6 m_t g or a tilt margin <= 1e-6 rad. Margins are computed from b = Rz(yaw)^T z_B =
// [sin(pitch) cos(roll), -sin(roll), cos(pitch) cos(roll)] without asin, so they keep full
// precision next to the singular set.
SingularityCheck classify_singularity(const Eigen::Vector3d& z_B, double yaw, double thrust, double weight);

template <class S>
struct FlatnessMapT {
  using Vector3 = Eigen::Matrix<S, 3, 1>;
  using VectorX = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, kMaxArmJoints, 1>;  // joint space, off the heap
  Singularity singularity = Singularity::None;  // when not None, the fields below are zero
  SingularityMargins margins;

  Vector3 p_WB, v_W, a_W;                      // base origin in W and its derivatives
  Eigen::Matrix<S, 3, 3> R_WB;
  Vector3 rpy;                                 // roll, pitch and the flat (unwrapped) yaw
  Vector3 w_B, dw_B;                           // body rates in B and their derivative
  VectorX q, dq, ddq;
  S thrust, thrust_dot, thrust_ddot;           // N, N/s, N/s^2
  Vector3 tau_B;                               // N m, base moments about the base axes
  VectorX tau_joints;                          // N m
  Vector3 p_B, l_B;                            // body momenta (eq. connectioneq_inv)
};
using FlatnessMap = FlatnessMapT<double>;

FlatnessMap flatness_map(const Model& model, const FlatOutputs& sigma);
// The motion only: pose, velocities, attitude and body rates, thrust; the torques and body
// momenta left zero (for collision checks, which need only the pose).
FlatnessMap flatness_motion(const Model& model, const FlatOutputs& sigma);

// The map's motion as rigid-body state and accelerations (for the plant, inverse dynamics).
RigidBodyState rigid_body_state(const FlatnessMap& map);
RigidBodyAcceleration rigid_body_acceleration(const FlatnessMap& map);

// One row of the trajectory file from the map (its yaw is the flat, unwrapped yaw).
TrajectorySample to_trajectory_sample(const FlatnessMap& map, double t, double payload_kg);

// The map with its exact Jacobian with respect to the flat outputs (forward-mode dual
// numbers through the same code). Columns follow the flat outputs:
//   [c (3), dc (3), d2c (3), d3c (3), d4c (3), yaw, dyaw, d2yaw, eta (k), deta (k), d2eta (k)];
// rows follow the outputs, at the offsets of FlatnessJacobian::Row.
struct FlatnessJacobian {
  enum Row : int {
    kPosition = 0,      // p_WB (3)
    kRollPitchYaw = 3,  // rpy (3)
    kVelocity = 6,      // v_W (3)
    kAcceleration = 9,  // a_W (3)
    kBodyRate = 12,     // w_B (3)
    kBodyRateDot = 15,  // dw_B (3)
    kThrust = 18,
    kThrustDot = 19,
    kThrustDdot = 20,
    kBaseTorque = 21,   // tau_B (3)
    kJointTorque = 24,  // tau_joints (k)
  };
  FlatnessMap value;
  Eigen::MatrixXd jacobian;  // (24 + k) x (18 + 3k); zero when value.singularity != None
};
int flat_output_count(int dof);  // 18 + 3k
FlatnessJacobian flatness_map_with_jacobian(const Model& model, const FlatOutputs& sigma);
// The same for the motion only (pose, velocities, attitude and body rates, thrust): the base
// and joint torques and the body momenta are left zero (a quarter of the cost; for
// clearance, which needs only the pose).
FlatnessJacobian flatness_motion_with_jacobian(const Model& model, const FlatOutputs& sigma);
// The pose alone (p_WB, R_WB, rpy, q; every other field zero), from c, d2c, yaw and eta by the
// map's own formulas, and with its Jacobian: the rows kPosition and kRollPitchYaw (the others
// zero), at a twentieth of the motion's cost. For clearance, which needs only the pose.
FlatnessMap flatness_pose(const Model& model, const FlatOutputs& sigma);
FlatnessJacobian flatness_pose_with_jacobian(const Model& model, const FlatOutputs& sigma);

}  // namespace amflat
