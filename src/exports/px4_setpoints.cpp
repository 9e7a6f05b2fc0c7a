// PX4's TrajectorySetpoint (msg/TrajectorySetpoint.msg: timestamp [us], position, velocity,
// acceleration, jerk [3] in the local NED frame, yaw in (-pi, pi], yawspeed about NED z),
// one CSV row per setpoint with the columns named as PX4's ulog2csv names them
// (position[0]); then `t`, the trajectory's own time in s, at full precision.
#include "amflat/exports/frames.hpp"
#include "amflat/exports/trajectory_export.hpp"
#include "amflat/io/csv.hpp"

#include "commit_pair.hpp"

#include <cmath>

namespace amflat::exports {
namespace {

std::vector<std::string> setpoint_columns() {
  std::vector<std::string> columns = {"timestamp"};
  for (const char* field : {"position", "velocity", "acceleration", "jerk"})
    for (int i = 0; i < 3; ++i) columns.push_back(std::string(field) + "[" + std::to_string(i) + "]");
  columns.insert(columns.end(), {"yaw", "yawspeed", "t"});
  return columns;
}

std::vector<std::string> joint_columns(int dof) {
  std::vector<std::string> columns = {"timestamp"};
  for (const char* prefix : {"q", "dq", "ddq"})
    for (int j = 1; j <= dof; ++j) columns.push_back(prefix + std::to_string(j));
  columns.push_back("t");
  return columns;
}

void append(std::vector<double>& row, const Eigen::VectorXd& x) { row.insert(row.end(), x.data(), x.data() + x.size()); }

class Px4Writer final : public ExportWriter {
 public:
  Px4Writer(const ExportPaths& paths, int dof, double t0)
      : base_path_(paths.base), setpoints_(paths.base, setpoint_columns()), joints_(paths.joints, joint_columns(dof)),
        t0_(t0) {}

  void write(const ExactSample& s) override {
    const double timestamp = static_cast<double>(std::llround((s.t - t0_) * 1e6));
    std::vector<double> row = {timestamp};
    for (const Eigen::Vector3d& x_W : {s.p_WB, s.v_W, s.a_W, s.j_W}) append(row, ned_from_enu(x_W));
    row.insert(row.end(), {yaw_ned_from_enu(s.rpy.z()), yawspeed_ned(s.R_WB, s.w_B), s.t});
    setpoints_.write_row(row);
    row = {timestamp};
    for (const Eigen::VectorXd* x : {&s.q, &s.dq, &s.ddq}) append(row, *x);
    row.push_back(s.t);
    joints_.write_row(row);
  }

  void commit() override { commit_pair(setpoints_, base_path_, joints_); }

 private:
  std::string base_path_;
  CsvWriter setpoints_, joints_;
  double t0_;
};

}  // namespace

std::unique_ptr<ExportWriter> px4_writer(const ExportPaths& paths, int dof, double t0) {
  return std::make_unique<Px4Writer>(paths, dof, t0);
}

}  // namespace amflat::exports
