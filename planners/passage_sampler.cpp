#include "passage_sampler.hpp"

#include <ompl/base/StateSpace.h>

namespace amflat::planning {

namespace ob = ompl::base;

PassageSampler::PassageSampler(const ob::StateSpace* space, std::weak_ptr<ob::SpaceInformation> si, double share,
                               double std_dev, int attempts)
    : ob::StateSampler(space),
      uniform_(space->allocDefaultStateSampler()),
      si_(std::move(si)),
      share_(share),
      std_dev_(std_dev),
      attempts_(attempts) {}

bool PassageSampler::bridge(ob::State* state) {
  const std::shared_ptr<ob::SpaceInformation> si = si_.lock();
  if (!si) return false;
  ob::State* a = space_->allocState();
  ob::State* b = space_->allocState();
  bool found = false;
  for (int i = 0; i < attempts_ && !found; ++i) {
    uniform_->sampleUniform(a);
    if (si->isValid(a)) continue;  // the bridge's ends lie in obstacles
    uniform_->sampleGaussian(b, a, std_dev_);
    if (si->isValid(b)) continue;
    space_->interpolate(a, b, 0.5, state);
    found = si->satisfiesBounds(state) && si->isValid(state);
  }
  space_->freeState(a);
  space_->freeState(b);
  return found;
}

void PassageSampler::sampleUniform(ob::State* state) {
  if (rng_.uniform01() < share_ && bridge(state)) {
    ++bridge_samples_;
    return;
  }
  uniform_->sampleUniform(state);
}

void PassageSampler::sampleUniformNear(ob::State* state, const ob::State* near, double distance) {
  uniform_->sampleUniformNear(state, near, distance);
}

void PassageSampler::sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) {
  uniform_->sampleGaussian(state, mean, std_dev);
}

void use_passage_sampler(const ob::SpaceInformationPtr& si, double share) {
  if (!(share > 0.0)) return;
  ob::StateSpace* space = si->getStateSpace().get();
  // A twentieth of the space's longest distance (weighted: yaw and joints count in metres
  // of path length): 0.2 to 0.4 m in rooms of a few metres, a wall's or a slab's thickness.
  // Measured on windows, a slot and a hatch: 0.02 and 0.2 of it found fewer passages.
  const double std_dev = 0.05 * space->getMaximumExtent();
  const std::weak_ptr<ob::SpaceInformation> weak = si;  // the space must not own its owner
  space->setStateSamplerAllocator([weak, share, std_dev](const ob::StateSpace* s) {
    return std::make_shared<PassageSampler>(s, weak, share, std_dev);
  });
}

}  // namespace amflat::planning
