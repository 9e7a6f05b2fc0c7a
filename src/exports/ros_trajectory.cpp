// trajectory_msgs/msg/MultiDOFJointTrajectory and JointTrajectory as YAML messages, the form
// `ros2 topic pub` and rosidl_runtime_py's set_message_fields take: ROS 2 field names
// (header.stamp {sec, nanosec}, time_from_start {sec, nanosec}). Poses, twists and
// accelerations are in W (REP 103: ENU), as mav_msgs fills MultiDOFJointTrajectory: the
// angular velocity R_WB w_B and its derivative R_WB dw_B (R_dot w = 0).
#include "amflat/exports/frames.hpp"
#include "amflat/exports/trajectory_export.hpp"
#include "amflat/io/csv.hpp"
#include "amflat/io/text_file.hpp"

#include "commit_pair.hpp"

#include <cmath>
#include <stdexcept>

namespace amflat::exports {
namespace {

// A float that YAML 1.1 readers (PyYAML, which ROS 2 tools use) also read as a float: they
// need a '.' in the mantissa ("1e-05" and "1" would be a string and an integer there).
std::string yaml_number(double v) {
  if (!std::isfinite(v)) throw std::runtime_error("a non-finite value in a ROS message: " + format_double(v));
  std::string s = format_double(v);
  if (s.find('.') != std::string::npos) return s;
  const std::size_t e = s.find('e');
  return e == std::string::npos ? s + ".0" : s.insert(e, ".0");
}

std::string xyz(const Eigen::Vector3d& v) {
  return "{x: " + yaml_number(v.x()) + ", y: " + yaml_number(v.y()) + ", z: " + yaml_number(v.z()) + "}";
}

std::string list(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + yaml_number(v[i]);
  return s + "]";
}

// builtin_interfaces/Duration of t - t0 >= 0, rounded to the nanosecond.
std::string duration(double seconds) {
  const long long ns = std::llround(seconds * 1e9);
  return "{sec: " + std::to_string(ns / 1'000'000'000) + ", nanosec: " + std::to_string(ns % 1'000'000'000) + "}";
}

std::string header(const char* type, const std::string& joint_names) {
  return std::string("# ") + type +
         " (amflat export; ROS 2 field names)\n"
         "header:\n  stamp: {sec: 0, nanosec: 0}\n  frame_id: " + kRosFrameId +
         "\njoint_names: " + joint_names + "\npoints:\n";
}

std::string arm_joint_names(int dof) {
  std::string s = "[";
  for (int j = 1; j <= dof; ++j) s += (j > 1 ? ", q" : "q") + std::to_string(j);
  return s + "]";
}

class RosWriter final : public ExportWriter {
 public:
  RosWriter(const ExportPaths& paths, int dof, double t0) : base_path_(paths.base), base_(paths.base), arm_(paths.joints), t0_(t0) {
    base_.write(header("trajectory_msgs/msg/MultiDOFJointTrajectory", std::string("[") + kRosBaseJoint + "]"));
    arm_.write(header("trajectory_msgs/msg/JointTrajectory", arm_joint_names(dof)));
  }

  void write(const ExactSample& s) override {
    rotation_ = continuous_quaternion(s.R_WB, rotation_);
    const Eigen::Quaterniond& r = rotation_;
    const std::string time = "    time_from_start: " + duration(s.t - t0_) + "\n";
    base_.write("  - transforms:\n      - translation: " + xyz(s.p_WB) + "\n        rotation: {x: " + yaml_number(r.x()) +
                ", y: " + yaml_number(r.y()) + ", z: " + yaml_number(r.z()) + ", w: " + yaml_number(r.w()) +
                "}\n    velocities:\n      - linear: " + xyz(s.v_W) + "\n        angular: " + xyz(s.R_WB * s.w_B) +
                "\n    accelerations:\n      - linear: " + xyz(s.a_W) + "\n        angular: " + xyz(s.R_WB * s.dw_B) +
                "\n" + time);
    arm_.write("  - positions: " + list(s.q) + "\n    velocities: " + list(s.dq) + "\n    accelerations: " +
               list(s.ddq) + "\n    effort: " + list(s.tau_joints) + "\n" + time);
  }

  void commit() override { commit_pair(base_, base_path_, arm_); }

 private:
  std::string base_path_;
  AtomicFile base_, arm_;
  double t0_;
  Eigen::Quaterniond rotation_ = Eigen::Quaterniond::Identity();
};

}  // namespace

std::unique_ptr<ExportWriter> ros_writer(const ExportPaths& paths, int dof, double t0) {
  return std::make_unique<RosWriter>(paths, dof, t0);
}

}  // namespace amflat::exports
