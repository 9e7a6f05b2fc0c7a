// A solve's stall watch (internal): the best feasible iterate, and whether the objective has
// stopped improving.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

namespace amflat::detail {

// The best feasible iterate of a solve, and whether the solve has stalled: its objective
// has not improved by kImprovement of itself for kIterations iterations in a row.
class StallWatch {
 public:
  static constexpr int kIterations = 30;
  static constexpr double kImprovement = 1e-6;
  static constexpr double kFeasibility = 1e-7;  // Ipopt's (scaled) primal infeasibility

  // feasibility: the largest infeasibility an iterate may have to count.
  explicit StallWatch(double feasibility = kFeasibility) : feasibility_(feasibility) {}

  // One iteration: p (empty when unknown) with its objective and infeasibility. True while
  // the solve should go on.
  bool offer(const Eigen::VectorXd& p, double objective, double infeasibility) {
    if (p.size() == 0 || !(infeasibility <= feasibility_)) {
      if (since_best_ >= 0) ++since_best_;
    } else if (since_best_ < 0 || objective < best_objective_ - kImprovement * std::max(1.0, std::abs(best_objective_))) {
      best_objective_ = objective;
      best_ = p;
      since_best_ = 0;
    } else {
      ++since_best_;
    }
    return !stalled();
  }
  bool stalled() const { return since_best_ >= kIterations; }
  const Eigen::VectorXd& best() const { return best_; }
  double best_objective() const { return best_objective_; }

 private:
  double feasibility_;
  Eigen::VectorXd best_;
  double best_objective_ = 0.0;
  int since_best_ = -1;  // -1: no feasible iterate yet
};

}  // namespace amflat::detail
