#include "configuration_space.hpp"

#include "amflat/model/hover.hpp"
#include "amflat/model/rotation.hpp"

#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/objectives/MaximizeMinClearanceObjective.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/samplers/informed/RejectionInfSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SO2StateSpace.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/kpiece/LBKPIECE1.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include <limits>
#include <stdexcept>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace amflat::planning {
namespace {

// KPIECE-type planners need a projection on a compound space: the base position.
class BasePositionProjection final : public ob::ProjectionEvaluator {
 public:
  explicit BasePositionProjection(const ob::StateSpace* space) : ob::ProjectionEvaluator(space) {}
  unsigned int getDimension() const override { return 3; }
  void defaultCellSizes() override {
    const auto* position = space_->as<ob::CompoundStateSpace>()->getSubspace(0)->as<ob::RealVectorStateSpace>();
    const ob::RealVectorBounds& b = position->getBounds();
    cellSizes_.resize(3);
    for (int i = 0; i < 3; ++i) cellSizes_[i] = (b.high[i] - b.low[i]) / 20.0;
  }
  void project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> projection) const override {
    const auto* p = state->as<ob::CompoundState>()->as<ob::RealVectorStateSpace::StateType>(0);
    for (int i = 0; i < 3; ++i) projection[i] = p->values[i];
  }
};

// Path length whose informed sampler rejects (OMPL 1.5's direct informed sampler supports
// only RealVector/SE2/SE3 spaces and throws on this compound space).
class WeightedPathLength final : public ob::PathLengthOptimizationObjective {
 public:
  using ob::PathLengthOptimizationObjective::PathLengthOptimizationObjective;
  ob::InformedSamplerPtr allocInformedStateSampler(const ob::ProblemDefinitionPtr& problem,
                                                   unsigned int max_calls) const override {
    return std::make_shared<ob::RejectionInfSampler>(problem, max_calls);
  }
};

}  // namespace

std::shared_ptr<ob::CompoundStateSpace> make_space(const Scene& scene, const PlannerOptions& options) {
  auto space = std::make_shared<ob::CompoundStateSpace>();
  auto position = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int i = 0; i < 3; ++i) bounds.setLow(i, scene.world.bounds_min[i]), bounds.setHigh(i, scene.world.bounds_max[i]);
  position->setBounds(bounds);
  space->addSubspace(position, 1.0);
  space->addSubspace(std::make_shared<ob::SO2StateSpace>(), options.yaw_weight);
  const int k = scene.robot.dof();
  if (k > 0) {
    auto joints = std::make_shared<ob::RealVectorStateSpace>(k);
    ob::RealVectorBounds limits(k);
    for (int j = 0; j < k; ++j) {
      limits.setLow(j, scene.robot.arm.links[j].limits.q_min);
      limits.setHigh(j, scene.robot.arm.links[j].limits.q_max);
    }
    joints->setBounds(limits);
    space->addSubspace(joints, options.joint_weight);
  }
  space->registerDefaultProjection(std::make_shared<BasePositionProjection>(space.get()));
  space->lock();
  return space;
}

RobotConfiguration to_configuration(const ob::State* state, int k) {
  const auto* s = state->as<ob::CompoundState>();
  const auto* p = s->as<ob::RealVectorStateSpace::StateType>(0);
  const double yaw = s->as<ob::SO2StateSpace::StateType>(1)->value;
  Eigen::VectorXd q(k);
  if (k > 0) {
    const auto* joints = s->as<ob::RealVectorStateSpace::StateType>(2);
    for (int j = 0; j < k; ++j) q[j] = joints->values[j];
  }
  return hover_configuration({p->values[0], p->values[1], p->values[2]}, yaw, q);
}

void from_configuration(const Eigen::Vector3d& p_WB, double yaw, const Eigen::VectorXd& q, ob::State* state) {
  auto* s = state->as<ob::CompoundState>();
  auto* p = s->as<ob::RealVectorStateSpace::StateType>(0);
  for (int i = 0; i < 3; ++i) p->values[i] = p_WB[i];
  s->as<ob::SO2StateSpace::StateType>(1)->value = std::remainder(yaw, 2.0 * M_PI);
  if (q.size() > 0) {
    auto* joints = s->as<ob::RealVectorStateSpace::StateType>(2);
    for (int j = 0; j < q.size(); ++j) joints->values[j] = q[j];
  }
}

HoverValidity::HoverValidity(const ob::SpaceInformationPtr& si, const CollisionChecker& world, double clearance,
                             double payload, std::function<bool(const ControlInput&, const Eigen::VectorXd&)> holdable)
    : ob::StateValidityChecker(si),
      checker_(world),
      clearance_(clearance),
      dof_(world.model().dof()),
      model_(world.model()),
      holdable_(std::move(holdable)) {
  specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::EXACT;
  set_payload_mass(model_, payload);
}

bool HoverValidity::holdable(const Eigen::VectorXd& q) const {
  if (!holdable_) return true;
  return holdable_(static_hover_input(model_, q), q);
}

bool HoverValidity::isValid(const ob::State* state) const {
  if (!si_->satisfiesBounds(state)) return false;
  const RobotConfiguration x = to_configuration(state, dof_);
  return holdable(x.q) && checker_.clear_by(x, clearance_);
}

ClosestPair HoverValidity::closest(const ob::State* state) const {
  return checker_.closest_obstacle(to_configuration(state, dof_));
}

double HoverValidity::clearance(const ob::State* state) const {
  return checker_.obstacle_separation(to_configuration(state, dof_));  // -1 when overlapping (no EPA)
}

double HoverValidity::margin(const ob::State* state) const {
  if (!si_->satisfiesBounds(state)) return -1.0;
  const RobotConfiguration x = to_configuration(state, dof_);
  if (!holdable(x.q)) return -1.0;  // visited states only: the stride is the clearance's
  const double obstacle = checker_.obstacle_separation(x);
  const double m = obstacle < 0.0 ? -1.0 : obstacle - clearance_;
  return std::min(m, checker_.self_separation(x));
}

double displacement_bound(const Scene& scene, const Model& model, const PlannerOptions& options) {
  // Reach of each joint: the distance from its axis to the farthest point beyond it is at
  // most the lengths of the links after it plus their largest radius.
  double arm = 0.0, radius = 0.0, joints = 0.0;
  for (int j = model.dof() - 1; j >= 0; --j) {
    arm += link_length(model.joints[j]);
    radius = std::max(radius, model.joints[j].capsule_radius);
    joints += arm + radius;  // joint j's lever
  }
  const double reach = robot_reach(scene, model);
  double L = 1.0;  // base translation: 1 m per m
  L = std::max(L, reach / options.yaw_weight);
  if (model.dof() > 0) L = std::max(L, joints / options.joint_weight);
  return L;
}

ClearanceMotionValidator::ClearanceMotionValidator(const ob::SpaceInformationPtr& si,
                                                   std::shared_ptr<HoverValidity> validity, double lipschitz,
                                                   double resolution)
    : ob::MotionValidator(si), validity_(std::move(validity)), lipschitz_(lipschitz), resolution_(resolution) {}

template <class Visit>
double ClearanceMotionValidator::walk(const ob::State* s1, const ob::State* s2, Visit&& visit) const {
  const double length = si_->distance(s1, s2);
  ob::State* x = si_->allocState();
  double t = 0.0, t_valid = -1.0;
  while (true) {
    si_->getStateSpace()->interpolate(s1, s2, t, x);
    const double m = validity_->margin(x);  // >= 0 exactly when the state is valid
    if (!(m >= 0.0) || !visit(x, m)) break;
    t_valid = t;
    if (t >= 1.0) break;
    const double step = std::max(resolution_, m) / lipschitz_;
    t = length > 0.0 ? std::min(1.0, t + step / length) : 1.0;
  }
  si_->freeState(x);
  return t_valid;
}

bool ClearanceMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2) const {
  // The midpoint first: most of the simplifiers' shortcut candidates cross an obstacle there,
  // and the walk from s1 would reach it only after many steps. (The walk checks the same
  // motion; the verdict is its.)
  ob::State* middle = si_->allocState();
  si_->getStateSpace()->interpolate(s1, s2, 0.5, middle);
  const bool blocked = !(validity_->margin(middle) >= 0.0);
  si_->freeState(middle);
  if (blocked) {
    invalid_++;
    return false;
  }
  std::pair<ob::State*, double> unused(nullptr, 0.0);
  return checkMotion(s1, s2, unused);
}

bool ClearanceMotionValidator::checkMotion(const ob::State* s1, const ob::State* s2,
                                           std::pair<ob::State*, double>& last_valid) const {
  const double t_valid = walk(s1, s2, [](const ob::State*, double) { return true; });
  if (t_valid >= 1.0) {
    valid_++;
    return true;
  }
  last_valid.second = std::max(0.0, t_valid);
  if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
  invalid_++;
  return false;
}

bool ClearanceMotionValidator::check_and_measure(const ob::State* s1, const ob::State* s2,
                                                 ClosestPair& closest) const {
  const double t_valid = walk(s1, s2, [&](const ob::State* x, double) {
    const ClosestPair p = validity_->closest(x);
    if (p.found && (!closest.found || p.distance < closest.distance)) closest = p;
    return true;
  });
  return t_valid >= 1.0;
}

ob::PlannerPtr make_planner(const std::string& name, const ob::SpaceInformationPtr& si) {
  if (name == "rrtconnect") return std::make_shared<og::RRTConnect>(si);
  if (name == "rrtstar") return std::make_shared<og::RRTstar>(si);
  if (name == "informedrrtstar") return std::make_shared<og::InformedRRTstar>(si);
  if (name == "bitstar") return std::make_shared<og::BITstar>(si, "kBITstar");  // the k-nearest variant's name
  if (name == "prmstar") return std::make_shared<og::PRMstar>(si);
  if (name == "lbkpiece") return std::make_shared<og::LBKPIECE1>(si);
  throw std::invalid_argument("unknown planner '" + name + "'");
}

ob::OptimizationObjectivePtr make_objective(const std::string& name, const ob::SpaceInformationPtr& si) {
  if (name == "length") return std::make_shared<WeightedPathLength>(si);
  if (name == "clearance") return std::make_shared<ob::MaximizeMinClearanceObjective>(si);
  throw std::invalid_argument("unknown objective '" + name + "' (length or clearance)");
}

}  // namespace amflat::planning
