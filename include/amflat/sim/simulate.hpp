// Open-loop simulation under a schedule of held inputs (`amflat simulate`).
#pragma once

#include "amflat/io/sample_spacing.hpp"
#include "amflat/io/trajectory_file.hpp"
#include "amflat/model/model.hpp"
#include "amflat/sim/input_schedule.hpp"
#include "amflat/sim/plant.hpp"

#include <vector>

namespace amflat {

struct SimulationOptions {
  double duration = 1.0;    // s
  double dt = 1e-3;         // s, largest integration step (steps also end at input changes)
  double output_dt = kMaxSampleSpacing;  // s, sample spacing of the output; a whole multiple of dt
  PlantModel plant = PlantModel::RigidBody;
};

// Throws std::invalid_argument on bad options and SimulationError when the motion diverges.
// Payload events in the schedule change the mass at the row time with velocities continuous.
std::vector<TrajectorySample> simulate_open_loop(const Model& model, const RigidBodyState& initial,
                                                 const InputSchedule& inputs, const SimulationOptions& options);

}  // namespace amflat
