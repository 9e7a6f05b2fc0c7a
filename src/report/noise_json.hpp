// Internal to the reports: a "noise" block (tracking.json's disturbances, report.json's trial
// ranges), one writer for both.
#pragma once

#include "amflat/sim/closed_loop.hpp"

#include <nlohmann/json.hpp>

namespace amflat::detail {

// {position_m, attitude_rad, ...}: kSensorNoiseKeys with SensorNoise::values().
nlohmann::ordered_json noise_json(const SensorNoise& noise);

}  // namespace amflat::detail
