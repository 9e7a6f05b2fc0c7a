// The output files of a closed-loop run (`amflat track`): tracking.csv (the motion, inputs,
// desired flat outputs, errors, V and slack at every output sample), tracking.json (the
// figures of the run, schema in README.md) and tracking.svg (errors and inputs over time).
#pragma once

#include "amflat/report/svg_plot.hpp"
#include "amflat/sim/closed_loop.hpp"

#include <array>
#include <string>
#include <vector>

namespace amflat {

// What was run, for the JSON header.
struct TrackingRunInfo {
  std::string scene_name;
  std::string scene_file;
  std::string trajectory;  // the desired trajectory's file, or how it was made
  ClfQpOptions controller;
  ClosedLoopOptions loop;
  Disturbances disturbances;
};

// The trajectory-file columns of the actual motion, then thrust_dot, thrust_ddot,
// cx_d..cz_d, yaw_d, q1_d..qk_d, e_cx..e_cz (m), e_px..e_pz (kg m/s), e_yaw, e_q1..e_qk
// (rad), V, V_dot, slack, clf_active, saturated.
// The keys of a "noise" block (tracking.json's disturbances, report.json's trial ranges), in
// SensorNoise::values() order.
inline constexpr std::array<const char*, 6> kSensorNoiseKeys = {"position_m",     "attitude_rad", "velocity_m_per_s",
                                                                "rate_rad_per_s", "joint_rad",    "joint_rate_rad_per_s"};

std::vector<std::string> tracking_extra_columns(int dof);
// Those columns after the trajectory file's, one row per sample (tracking.csv's values; the
// Python module's arrays).
ExtraColumns tracking_extra_values(const ClosedLoopResult& result);
void write_tracking_csv(const std::string& path, const ClosedLoopResult& result);

// JSON text, doubles written round-trippable; absent values (no tube entry, no measured
// rate, unbounded limits) are null.
std::string tracking_json(const TrackingRunInfo& info, const Model& model, const TrackingSummary& summary);

Figure tracking_figure(const Model& model, const ClosedLoopResult& result, const std::string& title);

}  // namespace amflat
