// A plan's trajectory in the formats flight stacks take (README, `amflat export`): each export
// is two files, the base's and the arm's, written sample by sample and put in place together.
//   px4: CSV rows of PX4's TrajectorySetpoint (NED) and a CSV of the joint trajectory;
//   ros: YAML of trajectory_msgs/msg/MultiDOFJointTrajectory (the base, in W read as ENU) and
//        of trajectory_msgs/msg/JointTrajectory (the arm), ROS 2 field names.
#pragma once

#include "amflat/exports/exact_samples.hpp"

#include <memory>
#include <string>

namespace amflat::exports {

struct ExportPaths {
  std::string base;    // the base's setpoints
  std::string joints;  // the arm's joint trajectory
};

// The arm's file beside FILE: "_joints" before FILE's extension ("sp.csv" -> "sp_joints.csv",
// "sp" -> "sp_joints").
std::string joints_path_for(const std::string& base_path);

class ExportWriter {
 public:
  virtual ~ExportWriter() = default;
  // Samples in time order; times relative to the first sample's are the files' timestamps.
  virtual void write(const ExactSample& sample) = 0;
  // Puts both files in place; when the second fails, the first is removed again. Without it
  // (an exception) neither is written. Throws FileWriteError.
  virtual void commit() = 0;
};

// The constructors open both temporary files (throwing FileWriteError naming the path), so an
// unwritable output fails before any sampling. t0: the time of timestamp 0 (s).
std::unique_ptr<ExportWriter> px4_writer(const ExportPaths& paths, int dof, double t0);
std::unique_ptr<ExportWriter> ros_writer(const ExportPaths& paths, int dof, double t0);

// The header frame of the ROS messages (the poses, twists and accelerations are in W).
inline constexpr const char* kRosFrameId = "world";
// The name of the base's multi-DOF joint in the MultiDOFJointTrajectory.
inline constexpr const char* kRosBaseJoint = "base";

}  // namespace amflat::exports
