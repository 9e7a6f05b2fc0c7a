// Clearance of the real motion as NLP rows (internal): at a collocation point, the separation
// of each nearby (robot part, obstacle) pair at the part's real pose from the flatness map
// (the base at its real attitude, each link capsule at its real joint angles), with its exact
// gradient with respect to the flat outputs.
//
// The gradient is the envelope one: d(distance) = n . v(p), where p is the part's closest
// point, n the unit vector from the obstacle's closest point to it, and v(p) the velocity of
// the part's material point at p under a variation of the base position, the base attitude
// (through roll, pitch, yaw) and the joints (revolute about the DH z axes). It holds where the
// closest points are unique, i.e. for separated convex pairs.
#pragma once

#include "amflat/collision/collision_checker.hpp"
#include "amflat/flatness/flatness_map.hpp"

#include <Eigen/Core>

#include <optional>
#include <utility>
#include <vector>

namespace amflat::detail {

// A (part, obstacle) pair checked on a segment: part 0 the base, i link i.
using PartObstacle = PartObstaclePair;

// The segments' candidate pairs (broad phase, from their end configurations: a segment with
// none gets no clearance points), and each clearance point's own pairs (near the part where
// the start trajectory has it).
struct ClearancePairs {
  std::vector<std::vector<PartObstacle>> per_segment;
  std::vector<std::vector<PartObstacle>> per_point;
  std::vector<std::vector<double>> lower;  // m, each per_point pair's lower bound
  // Each point's NLP rows: the indices into per_point of the pairs each row aggregates.
  std::vector<std::vector<std::vector<int>>> rows;
  // Each point's pose where its pairs were picked (none: a singular pose, no pairs): they
  // hold every obstacle within the pick's radius of the parts there.
  std::vector<std::optional<RobotConfiguration>> picked_at;
  double smoothing = 0.003;     // m, the aggregate's scale (OptimizerOptions::clearance_smoothing)
  double clearance = 0.0;       // m, an obstacle pair's bound (world.clearance + the margin)
  double self_clearance = 0.0;  // m, a self pair's (the margin, or half its start separation)
};

// The rows of one collocation point: values[i] = separation of pairs[i] at the map's
// configuration, jacobian.row(i) its gradient with respect to the flat outputs (columns as
// in FlatnessJacobian). False when a pair overlaps (no smooth value there).
bool clearance_rows(CollisionChecker& checker, const Model& model, const FlatnessJacobian& map,
                    const std::vector<PartObstacle>& pairs, Eigen::VectorXd& values, Eigen::MatrixXd& jacobian);
// The values alone, at the configuration of a map without its Jacobian.
bool clearance_values(CollisionChecker& checker, const FlatnessMap& map, const std::vector<PartObstacle>& pairs,
                      Eigen::VectorXd& values);

// The smooth minimum of margins[i] for i in members, -s log(sum exp(-margins[i] / s)), and
// its gradient: the softmin weights times the rows of d_margins.
double smooth_minimum(const Eigen::VectorXd& margins, const Eigen::MatrixXd& d_margins, const std::vector<int>& members,
                      double s, Eigen::RowVectorXd& gradient);
double smooth_minimum(const Eigen::VectorXd& margins, const std::vector<int>& members, double s);

}  // namespace amflat::detail
