#include "amflat/model/rigid_body_dynamics.hpp"

#include "amflat/math/small_cholesky.hpp"
#include "amflat/model/kinematics.hpp"
#include "spatial.hpp"

#include <array>
#include <stdexcept>
#include <cmath>

namespace amflat {
namespace {

using spatial::Mat6;
using spatial::Pose;
using spatial::Vec6;

constexpr int kMaxDof = kMaxArmJoints;
using MatN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6 + kMaxDof, 6 + kMaxDof>;
using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6 + kMaxDof, 1>;

// The kinematic tree as Featherstone sees it: the bodies in their joint frames, constant in q
// (Model::joint_frame_bodies: body i >= 1 in J_i, frame i-1 turned by q_i about z_{i-1}, so
// that joint i's motion subspace is the constant angular z), and the joint frames' poses at q.
struct Tree {
  int dof = 0;
  std::array<Pose, kMaxDof + 1> X_parent;  // [i]: J_i in J_{i-1} (J_0 = B); [0] unused
  const JointFrameBody* bodies = nullptr;  // [i]: body i in J_i and its spatial inertia
};

Tree build_tree(const Model& model, Eigen::Ref<const Eigen::VectorXd> q) {
  Tree tree;
  tree.dof = model.dof();
  // Filled by make_model and set_payload_mass; a Model built by hand without them has none.
  if (model.joint_frame_bodies.size() != static_cast<std::size_t>(tree.dof) + 1)
    throw std::logic_error("the model's joint-frame bodies are not set: call set_payload_mass after building it by hand");
  tree.bodies = model.joint_frame_bodies.data();
  Pose parent_to_previous_frame{model.R_B0, model.p_B0};  // frame i-1 in J_{i-1} (J_0 = B)
  for (int i = 1; i <= tree.dof; ++i) {
    const double c = std::cos(q[i - 1]), s = std::sin(q[i - 1]);
    Eigen::Matrix3d Rz;
    Rz << c, -s, 0, s, c, 0, 0, 0, 1;
    tree.X_parent[i] = {parent_to_previous_frame.R * Rz, parent_to_previous_frame.p};
    parent_to_previous_frame = {tree.bodies[i].R_JF, tree.bodies[i].p_JF};  // frame i in J_i
  }
  return tree;
}

Vec6 base_twist(const RigidBodyState& s) {
  Vec6 v;
  v << s.w_B, s.v_B;
  return v;
}

Vec6 joint_axis_motion(double rate) {
  Vec6 m = Vec6::Zero();
  m[2] = rate;
  return m;
}

// Recursive Newton-Euler: generalized forces (nu ordering) for nu_dot, gravity included as a
// fictitious upward acceleration of the base.
VecN rnea(const Model& model, const Tree& tree, const RigidBodyState& s, const Vec6& base_accel, const VecN& ddq) {
  const int k = tree.dof;
  std::array<Vec6, kMaxDof + 1> v, a, f;
  Vec6 gravity_B;
  gravity_B << Eigen::Vector3d::Zero(), s.R_WB.transpose() * Eigen::Vector3d(0.0, 0.0, -model.gravity);
  v[0] = base_twist(s);
  a[0] = base_accel - gravity_B;
  f[0] = tree.bodies[0].spatial_inertia * a[0] + spatial::cross_force(v[0], tree.bodies[0].spatial_inertia * v[0]);
  for (int i = 1; i <= k; ++i) {
    const Vec6 vJ = joint_axis_motion(s.dq[i - 1]);
    v[i] = spatial::motion_to_child(tree.X_parent[i], v[i - 1]) + vJ;
    a[i] = spatial::motion_to_child(tree.X_parent[i], a[i - 1]) + joint_axis_motion(ddq[i - 1]) +
           spatial::cross_motion(v[i], vJ);
    f[i] = tree.bodies[i].spatial_inertia * a[i] + spatial::cross_force(v[i], tree.bodies[i].spatial_inertia * v[i]);
  }
  VecN tau(6 + k);
  for (int i = k; i >= 1; --i) {
    tau[5 + i] = f[i][2];
    f[i - 1] += spatial::force_to_parent(tree.X_parent[i], f[i]);
  }
  tau.head<3>() = f[0].tail<3>();
  tau.segment<3>(3) = f[0].head<3>();
  return tau;
}

// Composite rigid body algorithm, in nu ordering. Composites of rigid bodies are rigid bodies,
// so they are accumulated as (mass, CoM, inertia) rather than as 6x6 matrices.
MatN crba(const Tree& tree) {
  const int k = tree.dof;
  std::array<RigidBodyInertia, kMaxDof + 1> composite;
  for (int i = 0; i <= k; ++i) composite[i] = tree.bodies[i].body;
  for (int i = k; i >= 1; --i) composite[i - 1] = combine(composite[i - 1], spatial::to_parent(tree.X_parent[i], composite[i]));
  MatN H = MatN::Zero(6 + k, 6 + k);
  const Mat6 I0 = spatial::spatial_inertia(composite[0]);
  // Base block, reordered from [angular; linear] to [linear; angular].
  H.topLeftCorner<3, 3>() = I0.bottomRightCorner<3, 3>();
  H.block<3, 3>(0, 3) = I0.bottomLeftCorner<3, 3>();
  H.block<3, 3>(3, 0) = I0.topRightCorner<3, 3>();
  H.block<3, 3>(3, 3) = I0.topLeftCorner<3, 3>();
  for (int i = 1; i <= k; ++i) {
    Vec6 F = spatial::spatial_inertia_z_column(composite[i]);  // composite inertia times joint i's axis
    H(5 + i, 5 + i) = F[2];
    for (int j = i; j > 1; --j) {
      F = spatial::force_to_parent(tree.X_parent[j], F);
      H(5 + i, 4 + j) = H(4 + j, 5 + i) = F[2];
    }
    F = spatial::force_to_parent(tree.X_parent[1], F);
    H.block<3, 1>(0, 5 + i) = F.tail<3>();
    H.block<3, 1>(3, 5 + i) = F.head<3>();
    H.block<1, 3>(5 + i, 0) = F.tail<3>().transpose();
    H.block<1, 3>(5 + i, 3) = F.head<3>().transpose();
  }
  return H;
}

// generalized_force into a vector of any storage (VecN in the forward dynamics: no allocation).
template <class Vector>
Vector generalized_force_as(const ControlInput& u) {
  Vector Q(6 + u.tau_joints.size());
  Q << 0.0, 0.0, u.thrust, u.tau_B, u.tau_joints;
  return Q;
}

VecN nu_of(const RigidBodyState& s) {
  VecN nu(6 + s.dq.size());
  nu << s.v_B, s.w_B, s.dq;
  return nu;
}

// World pose of every body frame (B, then J_1..J_k).
std::array<Pose, kMaxDof + 1> world_poses(const RigidBodyState& s, const Tree& tree) {
  std::array<Pose, kMaxDof + 1> X_W;
  X_W[0] = {s.R_WB, s.p_WB};
  for (int i = 1; i <= tree.dof; ++i) {
    X_W[i].R = X_W[i - 1].R * tree.X_parent[i].R;
    X_W[i].p = X_W[i - 1].p + X_W[i - 1].R * tree.X_parent[i].p;
  }
  return X_W;
}

}  // namespace

Eigen::Vector3d base_acceleration_W(const RigidBodyState& s, const RigidBodyAcceleration& a) {
  return s.R_WB * (a.dv_B + s.w_B.cross(s.v_B));
}

Eigen::Vector3d base_velocity_rate_B(const RigidBodyState& s, const Eigen::Vector3d& a_W) {
  return s.R_WB.transpose() * a_W - s.w_B.cross(s.v_B);
}

Eigen::VectorXd generalized_force(const ControlInput& u) { return generalized_force_as<Eigen::VectorXd>(u); }

Eigen::MatrixXd rigid_body_mass_matrix(const Model& model, Eigen::Ref<const Eigen::VectorXd> q) {
  return crba(build_tree(model, q));
}

Eigen::VectorXd rigid_body_inverse_dynamics(const Model& model, const RigidBodyState& state,
                                            const RigidBodyAcceleration& accel) {
  const Tree tree = build_tree(model, state.q);
  Vec6 base_accel;
  base_accel << accel.dw_B, accel.dv_B;
  return rnea(model, tree, state, base_accel, accel.ddq);
}

RigidBodyAcceleration rigid_body_forward_dynamics(const Model& model, const RigidBodyState& state,
                                                  const ControlInput& u) {
  return rigid_body_forward_dynamics(model, state, u, Eigen::Vector3d::Zero());
}

RigidBodyAcceleration rigid_body_forward_dynamics(const Model& model, const RigidBodyState& state,
                                                  const ControlInput& u, const Eigen::Vector3d& f_W) {
  RigidBodyAcceleration out;
  rigid_body_forward_dynamics(model, state, u, f_W, out);
  return out;
}

void rigid_body_forward_dynamics(const Model& model, const RigidBodyState& state, const ControlInput& u,
                                 const Eigen::Vector3d& f_W, RigidBodyAcceleration& out) {
  const int k = model.dof();
  const Tree tree = build_tree(model, state.q);
  const VecN bias = rnea(model, tree, state, Vec6::Zero(), VecN::Zero(k));
  VecN rhs = generalized_force_as<VecN>(u) - bias;
  rhs.head<3>() += state.R_WB.transpose() * f_W;  // at the origin: no moment about it
  const VecN nu_dot = SmallCholesky<MatN>(crba(tree)).solve(rhs);  // H is positive definite
  out.dv_B = nu_dot.head<3>();
  out.dw_B = nu_dot.segment<3>(3);
  out.ddq = nu_dot.tail(k);
}

double kinetic_energy(const Model& model, const RigidBodyState& state) {
  const VecN nu = nu_of(state);
  return 0.5 * nu.dot(crba(build_tree(model, state.q)) * nu);
}

double potential_energy(const Model& model, const RigidBodyState& state) {
  return model.total_mass() * model.gravity * system_com_W(model, state).z();
}

namespace {

Eigen::Vector3d com_of(const Tree& tree, const RigidBodyState& state) {
  const auto X_W = world_poses(state, tree);
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (int i = 0; i <= tree.dof; ++i) {
    first_moment += tree.bodies[i].body.mass * (X_W[i].p + X_W[i].R * tree.bodies[i].body.com);
    mass += tree.bodies[i].body.mass;
  }
  return first_moment / mass;
}

SystemMomentum momentum_of(const Tree& tree, const RigidBodyState& state) {
  std::array<Vec6, kMaxDof + 1> v, h;
  v[0] = base_twist(state);
  for (int i = 1; i <= tree.dof; ++i)
    v[i] = spatial::motion_to_child(tree.X_parent[i], v[i - 1]) + joint_axis_motion(state.dq[i - 1]);
  for (int i = 0; i <= tree.dof; ++i) h[i] = tree.bodies[i].spatial_inertia * v[i];
  for (int i = tree.dof; i >= 1; --i) h[i - 1] += spatial::force_to_parent(tree.X_parent[i], h[i]);
  SystemMomentum out;
  out.linear_W = state.R_WB * h[0].tail<3>();
  out.angular_W = state.R_WB * h[0].head<3>() + state.p_WB.cross(out.linear_W);
  return out;
}

}  // namespace

Eigen::Vector3d system_com_W(const Model& model, const RigidBodyState& state) {
  return com_of(build_tree(model, state.q), state);
}

SystemMomentum system_momentum(const Model& model, const RigidBodyState& state) {
  return momentum_of(build_tree(model, state.q), state);
}

void system_com_and_momentum(const Model& model, const RigidBodyState& state, Eigen::Vector3d& com_W,
                             SystemMomentum& momentum) {
  const Tree tree = build_tree(model, state.q);
  com_W = com_of(tree, state);
  momentum = momentum_of(tree, state);
}

}  // namespace amflat
