// A state sampler biased towards narrow passages (internal to the waypoint planner): a share
// of its samples are bridge-test samples (Hsu et al. 2003, "The bridge test for sampling
// narrow passages with probabilistic roadmap planners"): two invalid configurations a small
// Gaussian step apart whose midpoint is valid, i.e. free space squeezed between obstacles,
// such as a window the arm passes folded. The rest are uniform. OMPL's own
// BridgeTestValidStateSampler is a valid-state sampler (PRM's), which tree planners such as
// RRTConnect do not use, and it draws from the space's sampler, which this one replaces.
#pragma once

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/util/RandomNumbers.h>

#include <memory>

namespace amflat::planning {

class PassageSampler final : public ompl::base::StateSampler {
 public:
  // share: of the samples drawn by the bridge test (up to `attempts` tries each, then
  // uniform); std_dev: the Gaussian step, in the space's (weighted) distance.
  PassageSampler(const ompl::base::StateSpace* space, std::weak_ptr<ompl::base::SpaceInformation> si, double share,
                 double std_dev, int attempts = 20);

  void sampleUniform(ompl::base::State* state) override;
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override;
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double std_dev) override;

  long bridge_samples() const { return bridge_samples_; }

 private:
  bool bridge(ompl::base::State* state);

  ompl::base::StateSamplerPtr uniform_;
  std::weak_ptr<ompl::base::SpaceInformation> si_;
  double share_, std_dev_;
  int attempts_;
  long bridge_samples_ = 0;
  ompl::RNG rng_;
};

// Installs a PassageSampler as the space's sampler (share 0: none, the space's own).
void use_passage_sampler(const ompl::base::SpaceInformationPtr& si, double share);

}  // namespace amflat::planning
