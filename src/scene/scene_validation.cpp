#include "scene_validation.hpp"

#include "amflat/scene/scene_loader.hpp"

#include "amflat/scene/rotor_layout.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <cmath>
#include <optional>
#include <locale>
#include <sstream>
#include <utility>

namespace amflat::scene_detail {

void SourceMap::record(const std::string& path, SourceLocation where) {
  locations_.emplace(path, where);  // first wins: a path is visited once per read
}

void SourceMap::record_items(const std::string& path, std::vector<SourceLocation> items) {
  items_.emplace(path, std::move(items));
}

// "list[12]" -> the 13th recorded item of "list", if there is one.
bool SourceMap::find_item(const std::string& path, SourceLocation& where) const {
  const std::size_t open = path.find_last_of('[');
  if (path.empty() || path.back() != ']' || open == std::string::npos) return false;
  const auto list = items_.find(path.substr(0, open));
  if (list == items_.end()) return false;
  const std::string digits = path.substr(open + 1, path.size() - open - 2);
  if (digits.empty() || digits.size() > 18 ||
      digits.find_first_not_of("0123456789") != std::string::npos) {
    return false;
  }
  const std::size_t index = std::stoull(digits);
  if (index >= list->second.size()) return false;
  where = list->second[index];
  return true;
}

SourceLocation SourceMap::find(const std::string& path) const {
  std::string current = path;
  for (;;) {
    const auto it = locations_.find(current);
    if (it != locations_.end()) return it->second;
    SourceLocation item;
    if (find_item(current, item)) return item;
    if (current.empty()) return {};
    const std::size_t cut = current.find_last_of(".[");
    current = cut == std::string::npos ? std::string() : current.substr(0, cut);
  }
}

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::string text;
  for (int digits = 6; digits <= 17; ++digits) {
    std::ostringstream out;
    out.imbue(std::locale::classic());
    out.precision(digits);
    out << value;
    text = out.str();
    std::istringstream back(text);
    back.imbue(std::locale::classic());
    double parsed = 0.0;
    if (back >> parsed && parsed == value) break;
  }
  return text;
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSymmetryTolerance = 1e-12;  // relative to the largest entry
constexpr double kTriangleTolerance = 1e-9;   // relative to the largest principal moment
constexpr double kSamePosition = 1e-6;        // m: rotor centres closer than this coincide
constexpr double kRankTolerance = 1e-9;       // singular-value ratio of a rank-deficient rotor layout

// Computed values (eigenvalues) are shown to 6 digits: their last bits mean nothing.
std::string approx(double value) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out.precision(6);
  out << value;
  return out.str();
}

std::string interval(double lo, double hi) {
  return "[" + format_number(lo) + ", " + format_number(hi) + "]";
}

std::string indexed(const std::string& path, Eigen::Index i) {
  return path + "[" + std::to_string(i) + "]";
}

}  // namespace

// A physical inertia tensor is symmetric, positive definite and its principal moments obey
// I1 + I2 >= I3 (the mass cannot lie further from an axis than from the other two).
std::string inertia_problem(const Eigen::Matrix3d& inertia) {
  static const char* const kAxis = "xyz";
  const double tolerance = kSymmetryTolerance * inertia.cwiseAbs().maxCoeff();
  for (int r = 0; r < 3; ++r) {
    for (int c = r + 1; c < 3; ++c) {
      if (std::abs(inertia(r, c) - inertia(c, r)) <= tolerance) continue;
      const std::string rc = std::string("I_") + kAxis[r] + kAxis[c];
      const std::string cr = std::string("I_") + kAxis[c] + kAxis[r];
      return "not symmetric (" + rc + " = " + format_number(inertia(r, c)) + " but " + cr + " = " +
             format_number(inertia(c, r)) + ")";
    }
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d m = solver.eigenvalues();  // ascending
  const std::string listed = approx(m(0)) + ", " + approx(m(1)) + ", " + approx(m(2));
  if (!(m(0) > 0.0)) return "not positive definite (eigenvalues " + listed + ")";
  if (!(m(0) + m(1) >= m(2) * (1.0 - kTriangleTolerance)))
    return "principal moments " + listed + " violate the triangle inequality (" + approx(m(0)) + " + " +
           approx(m(1)) + " < " + approx(m(2)) + "): no rigid body has this inertia";
  return "";
}

namespace {

class Validator {
 public:
  Validator(const Scene& scene, const SourceMap& where) : scene_(scene), where_(where) {}

  void run() {
    non_negative("gravity", scene_.gravity, "; it is a magnitude, acting along -z (world z is up)");
    check_base(scene_.robot.base);
    check_actuators(scene_.robot.limits);
    check_rotors(scene_.robot.rotors);
    check_arm(scene_.robot.arm);
    check_world(scene_.world);
    check_task(scene_.task);
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& problem) const {
    const std::optional<UrdfSource>& urdf = scene_.robot.urdf;
    if (urdf && (path.rfind("link '", 0) == 0 || path.rfind("joint '", 0) == 0))
      throw SceneError(urdf->file, 0, 0, path, problem);
    const SourceLocation at = where_.find(path);
    throw SceneError(scene_.source, at.line, at.column, path, problem);
  }

  // Where link i's (1-based; 0 = base) value `what` was written: the scene field, or for a
  // URDF robot the URDF link or joint (limits the scene gave: robot.urdf.joints).
  std::string link_field(std::size_t i, const std::string& what) const {
    const std::optional<UrdfSource>& urdf = scene_.robot.urdf;
    if (!urdf) return i == 0 ? "robot.base." + what : "robot.arm.links[" + std::to_string(i - 1) + "]." + what;
    const std::string link = "link '" + urdf->links[i] + "'";
    if (what == "mass") return link + " <inertial><mass>";
    if (what == "inertia") return link + " <inertial><inertia>";
    if (what == "radius" || what == "collision") return link + " <collision>";
    const std::string joint = urdf->joints[i - 1];
    if (urdf->scene_limits[i - 1] || what == "limits.ddq") return "robot.urdf.joints[" + joint + "]." + what.substr(7);
    if (what == "limits.q") return "joint '" + joint + "' <limit lower upper>";
    if (what == "limits.dq") return "joint '" + joint + "' <limit velocity>";
    return "joint '" + joint + "' <limit effort>";
  }

  // Written as !(x > 0) rather than x <= 0 so that NaN fails too.
  void positive(const std::string& path, double value) const {
    if (!(value > 0.0)) fail(path, "must be > 0 (got " + format_number(value) + ")");
  }

  void non_negative(const std::string& path, double value, const std::string& why = "") const {
    if (!(value >= 0.0)) fail(path, "must be >= 0 (got " + format_number(value) + ")" + why);
  }

  void check_base(const BaseDescription& base) const {
    positive(link_field(0, "mass"), base.mass);
    check_inertia(link_field(0, "inertia"), base.inertia_B);
    check_shape(link_field(0, "collision"), base.collision);
  }

  void check_shape(const std::string& path, const Shape& shape) const {
    if (shape.type == Shape::Type::Mesh) {
      for (Eigen::Index i = 0; i < 3; ++i) positive(indexed(path + ".scale", i), shape.mesh_scale(i));
      return;
    }
    if (shape.type == Shape::Type::Box) {
      for (Eigen::Index i = 0; i < 3; ++i) positive(indexed(path + ".size", i), shape.box_size(i));
      return;
    }
    positive(path + ".radius", shape.radius);
    if (shape.type != Shape::Type::Sphere) positive(path + ".length", shape.length);
  }

  void check_inertia(const std::string& path, const Eigen::Matrix3d& inertia) const {
    const std::string problem = inertia_problem(inertia);
    if (!problem.empty()) fail(path, problem);
  }

  void check_actuators(const ActuatorLimits& limits) const {
    const std::string thrust = "robot.limits.thrust";
    const std::string got = " (got " + interval(limits.thrust_min, limits.thrust_max) + ")";
    if (limits.thrust_given) {
      if (!(limits.thrust_min >= 0.0)) fail(thrust, "minimum thrust must be >= 0" + got);
      if (!(limits.thrust_min < limits.thrust_max)) fail(thrust, "minimum thrust must be < maximum thrust" + got);
    }
    if (!(limits.tilt_max > 0.0 && limits.tilt_max < kPi / 2)) {
      fail("robot.limits.tilt_max", "must be in (0, pi/2) rad, the angle between z_B and the vertical (got " +
                                        format_number(limits.tilt_max) + ")");
    }
    if (limits.base_torque_given)
      for (Eigen::Index i = 0; i < 3; ++i) positive(indexed("robot.limits.base_torque", i), limits.base_torque_max(i));
    // Infinity stands for "not given"; a written value must be a finite positive number.
    positive("robot.limits.speed_max", limits.speed_max);
    positive("robot.limits.body_rate_max[0]", limits.body_rate_roll_pitch_max);
    positive("robot.limits.body_rate_max[1]", limits.body_rate_yaw_max);
  }

  void check_rotors(const std::vector<RotorDescription>& rotors) const {
    if (rotors.empty()) return;
    const std::string path = "robot.rotors";
    if (rotors.size() > static_cast<std::size_t>(kMaxRotors))
      fail(path, "has " + std::to_string(rotors.size()) + " rotors; amflat supports at most " +
                     std::to_string(kMaxRotors) + " (the reachable-wrench set's facets grow as n^3)");
    if (rotors.size() < 4)
      fail(path, "has " + std::to_string(rotors.size()) +
                     " rotors; at least 4 are needed to produce the thrust and three base torques");
    for (std::size_t i = 0; i < rotors.size(); ++i) {
      const RotorDescription& r = rotors[i];
      const std::string at = indexed(path, static_cast<Eigen::Index>(i));
      const std::string got = " (got " + interval(r.thrust_min, r.thrust_max) + ")";
      if (!(r.thrust_min >= 0.0)) fail(at + ".thrust", "minimum thrust must be >= 0" + got);
      if (!(r.thrust_min < r.thrust_max)) fail(at + ".thrust", "minimum thrust must be < maximum thrust" + got);
      non_negative(at + ".torque_coefficient", r.torque_coefficient);
      for (std::size_t j = 0; j < i; ++j)
        if ((rotors[j].xyz_B - r.xyz_B).norm() < kSamePosition)
          fail(at + ".xyz", "the same position as " + indexed(path, static_cast<Eigen::Index>(j)) +
                                " (two rotors cannot share a centre; a coaxial pair differs in z)");
    }
    const Eigen::Matrix<double, 4, Eigen::Dynamic> A = rotor_allocation_matrix(rotors);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU);
    const Eigen::VectorXd sigma = svd.singularValues();
    if (sigma[3] <= kRankTolerance * sigma[0]) {
      int rank = 0;
      for (Eigen::Index i = 0; i < 4; ++i) rank += sigma[i] > kRankTolerance * sigma[0];
      // The unreachable direction of (T, tau): the left singular vector of the zero value.
      const Eigen::Vector4d u = svd.matrixU().col(3);
      fail(path, "the rotor layout cannot produce every thrust and torque direction (the allocation matrix has rank " +
                     std::to_string(rank) + " < 4): no thrusts give the wrench direction (T, tau_x, tau_y, tau_z) = (" +
                     approx(u[0]) + ", " + approx(u[1]) + ", " + approx(u[2]) + ", " + approx(u[3]) +
                     "); e.g. collinear rotors, all spin the same way, no drag torque, or spins that tie the yaw torque to a "
                     "roll or pitch torque (adjacent rotors of a quad spinning alike)");
    }
    const ActuatorLimits& limits = scene_.robot.limits;
    const RotorWrenchExtents extents = rotor_wrench_extents(rotors);
    if (limits.thrust_given && (limits.thrust_max <= extents.thrust_min || limits.thrust_min >= extents.thrust_max))
      fail("robot.limits.thrust", "the range " + interval(limits.thrust_min, limits.thrust_max) +
                                      " does not overlap the rotors' total thrust range " +
                                      interval(extents.thrust_min, extents.thrust_max));
  }

  void check_arm(const ArmDescription& arm) const {
    if (arm.links.size() > static_cast<std::size_t>(kMaxArmJoints)) {
      fail("robot.arm.links", "has " + std::to_string(arm.links.size()) + " links; amflat supports at most " +
                                  std::to_string(kMaxArmJoints));
    }
    for (std::size_t i = 0; i < arm.links.size(); ++i) {
      check_link(i + 1, arm.links[i]);
    }
  }

  void check_link(std::size_t i, const LinkDescription& link) const {
    positive(link_field(i, "mass"), link.mass);
    check_inertia(link_field(i, "inertia"), link.inertia_i);
    positive(link_field(i, "radius"), link.radius);
    const JointLimits& lim = link.limits;
    if (!(lim.q_min < lim.q_max)) {
      fail(link_field(i, "limits.q"), "lower limit must be < upper limit (got " + interval(lim.q_min, lim.q_max) + ")");
    }
    positive(link_field(i, "limits.dq"), lim.dq_max);
    positive(link_field(i, "limits.ddq"), lim.ddq_max);
    positive(link_field(i, "limits.tau"), lim.tau_max);
  }

  void check_world(const WorldDescription& world) const {
    static const char* const kAxis = "xyz";
    for (Eigen::Index i = 0; i < 3; ++i) {
      if (world.bounds_min(i) < world.bounds_max(i)) continue;
      fail("world.bounds", std::string("min must be < max on every axis (") + kAxis[i] +
                               ": min " + format_number(world.bounds_min(i)) + ", max " +
                               format_number(world.bounds_max(i)) + ")");
    }
    for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
      check_shape("world.obstacles[" + std::to_string(i) + "]", world.obstacles[i].shape);
    }
    non_negative("world.clearance", world.clearance);
  }

  void check_task(const TaskDescription& task) const {
    non_negative("task.payload", task.payload);
    check_point("task.start", task.start);
    double payload = task.payload;
    for (std::size_t i = 0; i < task.via.size(); ++i) {
      const std::string path = "task.via[" + std::to_string(i) + "]";
      const TaskPoint& via = task.via[i];
      check_point(path, via);
      const bool change = via.payload && *via.payload != payload;
      // The payload is grasped or released in a hover: the flatness map's CoM jumps there.
      if (change && via.stop && !*via.stop)
        fail(path + ".stop", "must be true (or absent) where the payload changes (from " + format_number(payload) +
                                 " to " + format_number(*via.payload) + " kg): a grasp or release is a hover");
      if (via.payload) payload = *via.payload;
    }
    check_point("task.goal", task.goal);
  }

  void check_point(const std::string& path, const TaskPoint& point) const {
    check_in_bounds(path + ".xyz", point.xyz_W);
    check_joints(path + ".q", point.q);
    if (point.payload) non_negative(path + ".payload", *point.payload);
  }

  void check_in_bounds(const std::string& path, const Eigen::Vector3d& xyz) const {
    static const char* const kAxis = "xyz";
    const WorldDescription& world = scene_.world;
    for (Eigen::Index i = 0; i < 3; ++i) {
      if (xyz(i) >= world.bounds_min(i) && xyz(i) <= world.bounds_max(i)) continue;
      fail(path, "(" + format_number(xyz(0)) + ", " + format_number(xyz(1)) + ", " +
                     format_number(xyz(2)) + ") is outside the world bounds: " + kAxis[i] +
                     " must be in " + interval(world.bounds_min(i), world.bounds_max(i)));
    }
  }

  void check_joints(const std::string& path, const Eigen::VectorXd& q) const {
    const std::vector<LinkDescription>& links = scene_.robot.arm.links;
    const auto k = static_cast<Eigen::Index>(links.size());
    if (q.size() != k) {
      fail(path, "has " + std::to_string(q.size()) + " values but the arm has k = " +
                     std::to_string(k) + " links");
    }
    for (Eigen::Index i = 0; i < k; ++i) {
      const JointLimits& lim = links[static_cast<std::size_t>(i)].limits;
      if (q(i) >= lim.q_min && q(i) <= lim.q_max) continue;
      fail(indexed(path, i), format_number(q(i)) + " rad is outside the joint limits " +
                                 interval(lim.q_min, lim.q_max) + " of " +
                                 link_field(static_cast<std::size_t>(i) + 1, "limits.q"));
    }
  }

  const Scene& scene_;
  const SourceMap& where_;
};

}  // namespace

void validate_scene(const Scene& scene, const SourceMap& where) { Validator(scene, where).run(); }

}  // namespace amflat::scene_detail
