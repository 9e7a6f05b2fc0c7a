#include "commands.hpp"

#include "amflat/limits/limit_set.hpp"
#include "limit_warnings.hpp"

#include "amflat/io/csv.hpp"
#include "amflat/model/hover.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "amflat/sim/simulate.hpp"

#include <cstdio>
#include <iostream>
#include <stdexcept>

namespace amflat::cli {

int run_simulate(const SimulateOptions& options) {
  Scene scene;
  InputSchedule inputs;
  Model model;
  try {
    scene = load_scene_file(options.scene_path);
    model = make_model(scene);
    inputs = options.inputs_path.empty() ? constant_schedule(static_hover_input(model, scene.task.start.q))
                                         : read_input_schedule(options.inputs_path, model.dof());
  } catch (const SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const CsvError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }

  LimitWarnings warnings(model);
  for (const InputRow& row : inputs.rows) warnings.check_inputs(row.t, row.u);
  SimulationOptions sim;
  sim.duration = options.duration;
  sim.dt = options.dt;
  sim.output_dt = options.output_dt;
  sim.plant = options.model == "reduced" ? PlantModel::Reduced : PlantModel::RigidBody;
  std::vector<TrajectorySample> samples;
  try {
    samples = simulate_open_loop(model, hover_state(scene.task.start), inputs, sim);
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const SimulationError& e) {
    std::cerr << "error: " << e.what() << "; no trajectory written\n";
    return kExitInfeasible;
  }
  try {
    fill_rotor_thrusts(LimitSet(model), samples);  // rotor1 .. rotorN for a robot with rotors
    write_trajectory_csv(options.out_path, samples);
  } catch (const std::runtime_error& e) {  // CsvError, FileWriteError: both name the file
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const TrajectorySample& last = samples.back();
  const Eigen::Vector3d drift = last.p_WB - samples.front().p_WB;
  std::printf("simulated %.3f s with the %s model (dt %.4g s), %zu samples -> %s\n", last.t,
              options.model.c_str(), sim.dt, samples.size(), options.out_path.c_str());
  std::printf("final base position [%.6f, %.6f, %.6f] m (moved %.6f m), roll %.5f pitch %.5f yaw %.5f rad\n",
              last.p_WB.x(), last.p_WB.y(), last.p_WB.z(), drift.norm(), last.rpy.x(), last.rpy.y(), last.rpy.z());
  return kExitOk;
}

}  // namespace amflat::cli
