// The OMPL side of waypoint planning: the configuration space, the validity checker and the
// planner factory (private to planners/).
#pragma once

#include "amflat/collision/collision_checker.hpp"
#include "amflat/planning/waypoint_planner.hpp"

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/MotionValidator.h>
#include <ompl/base/Planner.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSpace.h>
#include <ompl/base/StateValidityChecker.h>

#include <memory>

namespace amflat::planning {

// [R^3 base position (world bounds), SO(2) yaw, R^k joints (their limits)], with the
// distance weighted per PlannerOptions.
std::shared_ptr<ompl::base::CompoundStateSpace> make_space(const Scene& scene, const PlannerOptions& options);

RobotConfiguration to_configuration(const ompl::base::State* state, int dof);
void from_configuration(const Eigen::Vector3d& p_WB, double yaw, const Eigen::VectorXd& q, ompl::base::State* state);

// Valid: the hover configuration keeps `clearance` from every obstacle, no self-collision,
// and, with torque bounds, is holdable: its static hover torques with `payload` (kg) within them.
class HoverValidity final : public ompl::base::StateValidityChecker {
 public:
  // Checks with a copy of `world` (its obstacles' geometry shared).
  HoverValidity(const ompl::base::SpaceInformationPtr& si, const CollisionChecker& world, double clearance,
                double payload = 0.0, std::function<bool(const ControlInput&, const Eigen::VectorXd&)> holdable = {});
  // The static hover torques at joint angles q within the bounds (true without bounds).
  bool holdable(const Eigen::VectorXd& q) const;
  bool isValid(const ompl::base::State* state) const override;
  double clearance(const ompl::base::State* state) const override;  // signed, m
  ClosestPair closest(const ompl::base::State* state) const;
  // How far the state is from becoming invalid: min(obstacle distance - clearance, self
  // distance), m; negative exactly when isValid is false (out of bounds: -1).
  double margin(const ompl::base::State* state) const;
  double required_clearance() const { return clearance_; }

 private:
  mutable CollisionChecker checker_;  // queries move its FCL objects; one checker per planner
  double clearance_;
  int dof_;
  Model model_;  // with the leg's payload
  std::function<bool(const ControlInput&, const Eigen::VectorXd&)> holdable_;
};

// Motion checks by conservative advancement: at each visited state the margin m (obstacle
// distance minus the required clearance, or the self distance) bounds how far any robot
// point can move before the state turns invalid, so the next check is m / L further along,
// L the largest displacement of a robot point per unit of weighted distance (from the
// robot's reach and the distance weights), and at least resolution / L: no robot point
// moves more than `resolution` (m) between checks, however the motion mixes base, yaw and
// joints. Fast in open space, as fine as required near obstacles.
class ClearanceMotionValidator final : public ompl::base::MotionValidator {
 public:
  ClearanceMotionValidator(const ompl::base::SpaceInformationPtr& si, std::shared_ptr<HoverValidity> validity,
                           double lipschitz, double resolution);
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& last_valid) const override;
  // The same walk, recording the smallest obstacle distance met and its pair; false at the
  // first invalid state.
  bool check_and_measure(const ompl::base::State* s1, const ompl::base::State* s2, ClosestPair& closest) const;

 private:
  // Walks s1 -> s2; `visit` sees each checked state and its margin. Returns the last valid
  // fraction, or 1 when the whole motion is valid.
  template <class Visit>
  double walk(const ompl::base::State* s1, const ompl::base::State* s2, Visit&& visit) const;

  std::shared_ptr<HoverValidity> validity_;
  double lipschitz_, resolution_;
};

// L for ClearanceMotionValidator: m of robot-point motion per unit of weighted distance.
double displacement_bound(const Scene& scene, const Model& model, const PlannerOptions& options);

// Throws std::invalid_argument for an unknown name.
ompl::base::PlannerPtr make_planner(const std::string& name, const ompl::base::SpaceInformationPtr& si);

ompl::base::OptimizationObjectivePtr make_objective(const std::string& name,
                                                    const ompl::base::SpaceInformationPtr& si);

}  // namespace amflat::planning
