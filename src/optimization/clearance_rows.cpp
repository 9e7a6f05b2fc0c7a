#include "clearance_rows.hpp"

#include "amflat/model/kinematics.hpp"
#include "amflat/model/rotation.hpp"

#include <cmath>
#include <limits>

namespace amflat::detail {

bool clearance_rows(CollisionChecker& checker, const Model& model, const FlatnessJacobian& map,
                    const std::vector<PartObstacle>& pairs, Eigen::VectorXd& values, Eigen::MatrixXd& jacobian) {
  const int k = model.dof(), columns = flat_output_count(k);
  values.resize(static_cast<Eigen::Index>(pairs.size()));
  jacobian.setZero(static_cast<Eigen::Index>(pairs.size()), columns);
  if (pairs.empty()) return true;
  const FlatnessMap& m = map.value;
  const RobotConfiguration x{m.p_WB, m.R_WB, m.q};
  std::vector<ClosestPair> closest;
  if (!checker.pair_separations(x, pairs, closest)) return false;
  ArmFrames<double> frames;
  arm_frames<double>(model, m.q, frames);
  // World angular variation per unit change of (roll, pitch, yaw): R_WB Xi(rpy).
  const Eigen::Matrix3d dtheta_drpy = m.R_WB * euler_rate_to_body_rate(m.rpy);
  const auto J_position = map.jacobian.middleRows(FlatnessJacobian::kPosition, 3);
  const auto J_rpy = map.jacobian.middleRows(FlatnessJacobian::kRollPitchYaw, 3);
  constexpr int kJointColumn = 18;  // eta (the joint angles) among the flat outputs
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const ClosestPair& c = closest[i];
    const Eigen::Index row = static_cast<Eigen::Index>(i);
    values[row] = c.distance;
    const Eigen::Vector3d gap = c.point_robot_W - c.point_other_W;
    const double length = gap.norm();
    if (!(length > 0.0)) return false;  // touching: the direction is undefined
    const Eigen::Vector3d n = gap / length;
    // Link i moves with joints 1..i, joint j about z_{j-1} through the origin of frame j-1.
    auto joint_gradient = [&](int part, const Eigen::Vector3d& point, double sign) {
      for (int j = 1; j <= part; ++j) {
        const Eigen::Vector3d z = m.R_WB * frames.R_B_i[static_cast<std::size_t>(j - 1)].col(2);
        const Eigen::Vector3d o = m.p_WB + m.R_WB * frames.p_B_i[static_cast<std::size_t>(j - 1)];
        jacobian(row, kJointColumn + j - 1) += sign * n.dot(z.cross(point - o));
      }
    };
    joint_gradient(pairs[i].part, c.point_robot_W, 1.0);
    if (pairs[i].obstacle < 0) {
      // A self pair: a motion of the whole robot keeps the distance; the joints move the two
      // closest points apart or together.
      joint_gradient(pairs[i].other_part, c.point_other_W, -1.0);
      continue;
    }
    const Eigen::Vector3d r = c.point_robot_W - m.p_WB;
    const Eigen::RowVector3d d_position = n.transpose();
    const Eigen::RowVector3d d_theta = r.cross(n).transpose();
    jacobian.row(row) += d_position * J_position + (d_theta * dtheta_drpy) * J_rpy;
  }
  return true;
}

bool clearance_values(CollisionChecker& checker, const FlatnessMap& m, const std::vector<PartObstacle>& pairs,
                      Eigen::VectorXd& values) {
  values.resize(static_cast<Eigen::Index>(pairs.size()));
  if (pairs.empty()) return true;
  std::vector<ClosestPair> closest;
  if (!checker.pair_separations(RobotConfiguration{m.p_WB, m.R_WB, m.q}, pairs, closest)) return false;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    if (!((closest[i].point_robot_W - closest[i].point_other_W).norm() > 0.0)) return false;  // as clearance_rows
    values[static_cast<Eigen::Index>(i)] = closest[i].distance;
  }
  return true;
}

double smooth_minimum(const Eigen::VectorXd& margins, const std::vector<int>& members, double s) {
  double least = std::numeric_limits<double>::infinity();
  for (int i : members) least = std::min(least, margins[i]);
  double sum = 0.0;
  for (int i : members) sum += std::exp(-(margins[i] - least) / s);
  return least - s * std::log(sum);
}

double smooth_minimum(const Eigen::VectorXd& margins, const Eigen::MatrixXd& d_margins, const std::vector<int>& members,
                      double s, Eigen::RowVectorXd& gradient) {
  double least = std::numeric_limits<double>::infinity();
  for (int i : members) least = std::min(least, margins[i]);
  // Shifted by the least margin: every exponent is at most 0, the sum at least 1.
  double sum = 0.0;
  gradient.setZero(d_margins.cols());
  for (int i : members) {
    const double w = std::exp(-(margins[i] - least) / s);
    sum += w;
    gradient += w * d_margins.row(i);
  }
  gradient /= sum;
  return least - s * std::log(sum);
}

}  // namespace amflat::detail
