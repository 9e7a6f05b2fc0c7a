// The scene: robot description, world and task, exactly as read from a scene file.
//
// Plain data, SI units throughout (m, kg, s, rad, N, N m). Frames:
//   W  world, z up, gravity along -z;
//   B  base frame, origin at the base CoM, thrust along +z_B;
//   0  arm frame 0 (the mount), given in B;
//   i  frame of link i, i = 1..k: the DH frame (standard/distal DH), or for a URDF arm the
//      frame of joint i+1 at q = 0 with z along its axis (the end link's frame for i = k).
// Rotations from rpy follow R = Rz(yaw) Ry(pitch) Rx(roll) everywhere.
#pragma once

#include "amflat/scene/occupancy_map.hpp"

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace amflat {

// The largest arm the dynamics support (fixed-capacity buffers keep them off the heap).
constexpr int kMaxArmJoints = 8;
// The most rotors a base may have: their reachable-wrench set has up to n (n-1) (n-2) / 3
// facets, each a constraint at every collocation point.
constexpr int kMaxRotors = 12;

struct Shape {
  enum class Type { Box, Sphere, Cylinder, Capsule, Mesh };
  Type type = Type::Sphere;
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();  // Box: full edge lengths
  double radius = 0.0;                                 // Sphere, Cylinder, Capsule
  double length = 0.0;  // Cylinder, Capsule: along the local z axis (capsule: without the caps)
  std::string mesh_file;  // Mesh: a triangle mesh file (STL, OBJ, ...), absolute path
  Eigen::Vector3d mesh_scale = Eigen::Vector3d::Ones();  // Mesh: per-axis scale of its coordinates
};

// The scene file's name of a shape type ("box", "sphere", ...).
inline const char* to_string(Shape::Type type) {
  switch (type) {
    case Shape::Type::Box: return "box";
    case Shape::Type::Sphere: return "sphere";
    case Shape::Type::Cylinder: return "cylinder";
    case Shape::Type::Capsule: return "capsule";
    case Shape::Type::Mesh: return "mesh";
  }
  return "?";
}

// A collision shape fixed to a robot part (a URDF <collision>): its own frame in the part's
// frame (B for the base, frame i for link i). `name` says where it came from, for messages.
struct PartShape {
  Shape shape;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m
  std::string name;  // "link 'forearm' <collision>[1]" (the index when the link has several)
};

// A rigid placement: position and roll-pitch-yaw of a child frame in a parent frame.
struct Placement {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
};

// Standard (distal) DH: T_{i-1,i} = Rz(q_i + theta) Tz(d) Tx(a) Rx(alpha).
struct DhParameters {
  double a = 0.0;
  double alpha = 0.0;
  double d = 0.0;
  double theta = 0.0;
};

// A joint in the model's general form (what a URDF arm is read into): frame i = frame (i-1)
// Rz(q_i) X_JF, joint i turning about z_{i-1}.
struct JointPlacement {
  Eigen::Matrix3d R_JF = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_JF = Eigen::Vector3d::Zero();  // m
};

struct JointLimits {
  double q_min = 0.0;    // rad
  double q_max = 0.0;    // rad
  double dq_max = 0.0;   // rad/s, bound on |dq|
  double tau_max = 0.0;  // N m, bound on |tau|
  double ddq_max = std::numeric_limits<double>::infinity();  // rad/s^2, bound on |ddq| (optional)
};

struct LinkDescription {
  DhParameters dh;
  std::optional<JointPlacement> placement;  // set (URDF arms): used instead of dh
  double mass = 0.0;
  Eigen::Vector3d com_i = Eigen::Vector3d::Zero();      // link CoM in frame i
  Eigen::Matrix3d inertia_i = Eigen::Matrix3d::Zero();  // about the link CoM, frame-i axes
  double radius = 0.0;  // collision capsule from origin of frame i-1 to origin of frame i
  // URDF arms: the link's real collision shapes, in frame i; the capsule above then only
  // bounds them (reach, reports). Empty: the capsule is the link's shape (DH).
  std::vector<PartShape> shapes;
  JointLimits limits;
};

struct BaseDescription {
  double mass = 0.0;
  Eigen::Matrix3d inertia_B = Eigen::Matrix3d::Zero();  // about the base CoM, base axes
  Shape collision;                                      // centred at the base origin
  // URDF robots: the base's real collision shapes, in B; `collision` then only bounds them
  // (reach, reports). Empty: `collision` is the base's shape.
  std::vector<PartShape> shapes;
};

// One rotor of the base: it pushes along +z_B, and its drag twists the base about z_B by
// +c f (spin cw) or -c f (spin ccw), c the torque coefficient.
struct RotorDescription {
  enum class Spin { Cw, Ccw };
  Eigen::Vector3d xyz_B = Eigen::Vector3d::Zero();  // m, rotor centre in B
  Spin spin = Spin::Ccw;
  double thrust_min = 0.0, thrust_max = 0.0;  // N
  double torque_coefficient = 0.0;            // m
};

struct ActuatorLimits {
  // Total thrust and base torque boxes. With rotors they may be left out of the scene (the
  // rotors bound the wrench): then `*_given` is false and the numbers are the rotors' extents
  // (the sum of their ranges, the largest |tau| per axis they reach), outer bounds that
  // consumers needing a number (clamps, plots) can use.
  double thrust_min = 0.0;  // N
  double thrust_max = 0.0;  // N
  // rad: the total tilt, the angle between z_B and the vertical (PX4's tilt limit).
  double tilt_max = 0.0;
  Eigen::Vector3d base_torque_max = Eigen::Vector3d::Zero();  // N m, bounds on |tau_x,y,z|
  double speed_max = std::numeric_limits<double>::infinity();  // m/s, |v_W| of the base origin
  // rad/s: |(w_x, w_y)| (the rate of the tilt direction) and |w_z|, body rates in B.
  double body_rate_roll_pitch_max = std::numeric_limits<double>::infinity();
  double body_rate_yaw_max = std::numeric_limits<double>::infinity();
  bool thrust_given = true, base_torque_given = true;
};

struct ArmDescription {
  Placement mount;  // X_B0: arm frame 0 in the base frame
  std::optional<Eigen::Matrix3d> R_B0;  // URDF arms: the mount's rotation as read (mount.rpy unused)
  std::vector<LinkDescription> links;
};

// Where a robot read from URDF came from: the names its errors and reports use.
struct UrdfSource {
  std::string file;  // the URDF file as found
  std::string base_link, end_link;
  std::vector<std::string> links;   // [i]: the URDF link body i starts at (0 = base_link)
  std::vector<std::string> joints;  // [i]: joint i+1
  std::vector<bool> scene_limits;   // [i]: joint i+1's limits come from robot.urdf.joints
};

struct RobotDescription {
  std::optional<UrdfSource> urdf;  // set: base and arm were read from this URDF
  BaseDescription base;
  ActuatorLimits limits;
  ArmDescription arm;  // no links = plain multirotor (k = 0)
  std::vector<RotorDescription> rotors;  // empty: the thrust and torque boxes alone
  // Point-mass payload at this offset in frame k (in the base frame when k = 0).
  Eigen::Vector3d payload_offset_k = Eigen::Vector3d::Zero();

  int dof() const { return static_cast<int>(arm.links.size()); }
};

struct Obstacle {
  Shape shape;
  Placement placement;  // X_WO
  int line = 0;         // where the scene file writes it (1-based; 0: not from a file)
};

struct WorldDescription {
  Eigen::Vector3d bounds_min = Eigen::Vector3d::Zero();  // of the base origin
  Eigen::Vector3d bounds_max = Eigen::Vector3d::Zero();
  std::vector<Obstacle> obstacles;
  // Occupancy maps (world.octomap, world.point_cloud), read with the scene; in collision
  // queries they follow the obstacles (obstacle index obstacles.size() + i).
  std::vector<std::shared_ptr<const OccupancyMap>> maps;
  double clearance = 0.05;  // m, the distance the robot keeps from every obstacle
};

// A hover configuration of the task: base origin in W, yaw, joint angles.
struct TaskPoint {
  Eigen::Vector3d xyz_W = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  Eigen::VectorXd q;
  std::optional<double> payload;  // kg in effect from this point on (via points only)
  // Via points only: a hover (at rest, level) when true; passed moving when false. Absent:
  // a hover where the payload changes, passed moving otherwise (see stops()).
  std::optional<bool> stop;
  bool stops(double payload_before) const { return stop.value_or(payload && *payload != payload_before); }
};

struct TaskDescription {
  double payload = 0.0;  // kg at the start
  TaskPoint start;
  std::vector<TaskPoint> via;
  TaskPoint goal;
};

// What a scene's author expects `amflat plan` to conclude (scene field `expect`); used by
// `amflat batch --check-expect` to keep a folder of scenes as a regression suite.
struct SceneExpectation {
  bool feasible = true;
  // Optional (empty: any). Feasible: the audit's binding constraint, by name ("tau_y").
  // Infeasible: a substring of the plan's stage or failure text ("thrust_max", "waypoints").
  std::string constraint;
};

struct Scene {
  std::string name;
  std::string source;  // file the scene was read from ("<string>" when parsed from text)
  double gravity = 9.81;  // m/s^2
  RobotDescription robot;
  WorldDescription world;
  TaskDescription task;
  std::optional<SceneExpectation> expect;  // absent: the scene declares no expectation
};

}  // namespace amflat
