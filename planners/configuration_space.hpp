// The OMPL side of waypoint planning: the configuration space, the validity checker and the
// planner factory (private to planners/).
#pragma once

#include "amflat/collision/collision_checker.hpp"
#include "amflat/planning/waypoint_planner.hpp"

#include <ompl/base/OptimizationObjective.h>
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

// Valid: the hover configuration keeps `clearance` from every obstacle, no self-collision.
class HoverValidity final : public ompl::base::StateValidityChecker {
 public:
  HoverValidity(const ompl::base::SpaceInformationPtr& si, const Scene& scene, double clearance);
  bool isValid(const ompl::base::State* state) const override;
  double clearance(const ompl::base::State* state) const override;  // signed, m
  ClosestPair closest(const ompl::base::State* state) const;

 private:
  mutable CollisionChecker checker_;  // queries move its FCL objects; one checker per planner
  double clearance_;
  int dof_;
};

// Throws std::invalid_argument for an unknown name.
ompl::base::PlannerPtr make_planner(const std::string& name, const ompl::base::SpaceInformationPtr& si);

ompl::base::OptimizationObjectivePtr make_objective(const std::string& name,
                                                    const ompl::base::SpaceInformationPtr& si);

}  // namespace amflat::planning
