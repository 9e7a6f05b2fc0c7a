#include "amflat/scene/rotor_layout.hpp"

#include <algorithm>
#include <cmath>

namespace amflat {

Eigen::Matrix<double, 4, Eigen::Dynamic> rotor_allocation_matrix(const std::vector<RotorDescription>& rotors) {
  Eigen::Matrix<double, 4, Eigen::Dynamic> A(4, static_cast<Eigen::Index>(rotors.size()));
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    const RotorDescription& r = rotors[i];
    const double spin = r.spin == RotorDescription::Spin::Cw ? 1.0 : -1.0;
    A.col(static_cast<Eigen::Index>(i)) << 1.0, r.xyz_B.y(), -r.xyz_B.x(), spin * r.torque_coefficient;
  }
  return A;
}

RotorWrenchExtents rotor_wrench_extents(const std::vector<RotorDescription>& rotors) {
  const Eigen::Matrix<double, 4, Eigen::Dynamic> A = rotor_allocation_matrix(rotors);
  RotorWrenchExtents e;
  Eigen::Vector3d high = Eigen::Vector3d::Zero(), low = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    e.thrust_min += rotors[i].thrust_min;
    e.thrust_max += rotors[i].thrust_max;
    for (int a = 0; a < 3; ++a) {
      const double lo = A(a + 1, static_cast<Eigen::Index>(i)) * rotors[i].thrust_min;
      const double hi = A(a + 1, static_cast<Eigen::Index>(i)) * rotors[i].thrust_max;
      high[a] += std::max(lo, hi);
      low[a] += std::min(lo, hi);
    }
  }
  e.base_torque_max = high.cwiseAbs().cwiseMax(low.cwiseAbs());
  return e;
}

}  // namespace amflat
