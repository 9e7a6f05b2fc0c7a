// The trajectory file shared by every stage (documented in README.md):
// t, x, y, z, roll, pitch, yaw, q1..qk, vx, vy, vz, wx, wy, wz, dq1..dqk, ax, ay, az,
// dwx, dwy, dwz, ddq1..ddqk, thrust, tau_x, tau_y, tau_z, tau1..tauk, payload
// [, rotor1..rotorN for a robot with rotors]
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace amflat {

struct TrajectorySample {
  double t = 0.0;                                    // s
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();    // m, base origin in W
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();     // rad, R_WB = Rz(yaw) Ry(pitch) Rx(roll)
  Eigen::VectorXd q;                                 // rad
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();     // m/s, base origin velocity in W
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();     // rad/s, base angular velocity in B
  Eigen::VectorXd dq;                                // rad/s
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();     // m/s^2, base origin acceleration in W
  Eigen::Vector3d dw_B = Eigen::Vector3d::Zero();    // rad/s^2, d/dt of w_B
  Eigen::VectorXd ddq;                               // rad/s^2
  double thrust = 0.0;                               // N
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();   // N m
  Eigen::VectorXd tau_joints;                        // N m
  double payload = 0.0;                              // kg
  // N, per-rotor thrusts: the optional columns rotor1 .. rotorN after the standard ones
  // (written for robots with rotors); empty when the file has none.
  Eigen::VectorXd rotors;
};

std::vector<std::string> trajectory_columns(int dof);

// Where two samples' motion differs (a payload change at an instant changes only the loads):
// "position", "attitude" (modulo 2 pi), "joint angles", "velocity", "body rates" or "joint
// rates", each to 1e-9 of its size; nullptr when it is the same.
const char* changed_state(const TrajectorySample& before, const TrajectorySample& after);
std::vector<double> trajectory_row(const TrajectorySample& sample);

// Extra columns after the standard ones: names, and one row of values per sample.
struct ExtraColumns {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
};

// Writes the samples atomically; throws CsvError (e.g. on a non-finite value).
void write_trajectory_csv(const std::string& path, const std::vector<TrajectorySample>& samples,
                          const ExtraColumns& extra = {});

// The grid of a trajectory file of a trajectory of `duration` s sampled every dt at most:
// steps = ceil(duration / dt) uniform intervals of duration / steps, ending at the end (at
// least 1; a duration within 1e-9 dt of a multiple of dt is that multiple).
long uniform_steps(double duration, double dt);

// Reads a trajectory file for an arm with `dof` joints; throws CsvError naming a missing
// column, a bad cell, no rows, or times that are not uniformly spaced by at most
// kMaxSampleSpacing, the last interval included.
std::vector<TrajectorySample> read_trajectory_csv(const std::string& path, int dof);

// The same checks and samples from a table already in memory (the Python module's dict of
// columns); messages name table.source and table.row_line as they name the file and its lines.
struct CsvTable;
std::vector<TrajectorySample> trajectory_from_table(const CsvTable& table, int dof);

}  // namespace amflat
