// Dynamics models integrated in time (fixed-step classical Runge-Kutta, input held over a step).
#pragma once

#include "amflat/io/trajectory_file.hpp"
#include "amflat/io/trajectory_state.hpp"
#include "amflat/model/control_input.hpp"
#include "amflat/model/model.hpp"
#include "amflat/model/rigid_body_dynamics.hpp"

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

namespace amflat {

// The most RK4 steps one run may take (open or closed loop; about 4 us each for k = 2 on a
// laptop core, so 20 s or so): longer runs are refused before they start, not left to run
// for minutes.
inline constexpr double kMaxPlantSteps = 4e6;

class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class PlantModel {
  RigidBody,  // the independent floating-base model, attitude as a unit quaternion
  Reduced,    // the paper's reduced equations, attitude as roll-pitch-yaw
};

class Plant {
 public:
  virtual ~Plant() = default;

  // Advances by dt under u; throws SimulationError if the motion diverges or (reduced model)
  // reaches the Euler-angle singularity |pitch| = pi/2.
  void step(double dt, const ControlInput& u);
  // Advances by dt with the input evaluated at the integrator's stage times (absolute time).
  virtual void step(double dt, const std::function<ControlInput(double t)>& input_at) = 0;
  virtual RigidBodyState state() const = 0;
  // Accelerations of this plant's own dynamics at the current state under u.
  virtual RigidBodyAcceleration acceleration(const ControlInput& u) const = 0;
  // A payload grasp or release: the mass changes, the generalized velocities stay (exact for a
  // release, or a grasp at zero relative velocity, e.g. at hover); the momenta jump.
  virtual void set_payload_mass(double payload_kg) = 0;
  // An external force on the base at its origin, in W, as a function of the state (wind
  // drag); an empty function removes it. Only the rigid-body plant models it (the reduced
  // plant throws std::logic_error).
  using BaseForce = std::function<Eigen::Vector3d(const RigidBodyState& state)>;
  virtual void set_base_force(BaseForce force);

  const Model& model() const { return model_; }
  double time() const { return time_; }

 protected:
  explicit Plant(const Model& model) : model_(model) {}
  Model model_;
  double time_ = 0.0;
};

std::unique_ptr<Plant> make_plant(PlantModel kind, const Model& model, const RigidBodyState& initial);

// One row of the trajectory file.
// Keeps roll and yaw continuous from sample to sample (a file's angles never jump by 2 pi).
void unwrap_against(const TrajectorySample& previous, TrajectorySample& s);

TrajectorySample make_trajectory_sample(double t, const RigidBodyState& state, const RigidBodyAcceleration& accel,
                                        const ControlInput& u, double payload_kg);

}  // namespace amflat
