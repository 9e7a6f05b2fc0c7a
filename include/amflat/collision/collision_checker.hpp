// Whole-body collision queries of the robot against the scene's obstacles and itself (FCL,
// kept out of this header: it is slow to compile).
//
// Robot geometry, part by part (0 = the base, i = link i): a part is the union of its shapes,
// and its distance to anything is the least over them.
//   - DH robots: the base's collision shape at X_WB, and one capsule per link from the origin
//     of frame i-1 to that of frame i with the link's radius (a sphere when the two coincide),
//     from the same kinematics as the dynamics.
//   - URDF robots: every <collision> of the part's links (box, cylinder, sphere, mesh), exact,
//     at its fixed pose in the part's frame (B, or frame i, which moves as the general joint
//     model frame i = frame (i-1) Rz(q + q_offset) X_JF). The link's bounding capsule (the
//     capsule about its axis holding all its shapes; robot.urdf.collision: capsules makes it
//     the link's shape again) stays for the reach bound and the reports.
// Validity (clear_by, in_collision, obstacle_separation, self_separation), closest_obstacle,
// closest_self and first_contact use these shapes, so the planner's checks and the audit are
// exact. Only the optimizer's link rows are conservative: a link stands for its covering
// spheres, which contain it (link_spheres: at most kSphereOvershoot beyond a capsule;
// shape_spheres: at most their `overshoot` beyond a real shape's grid cells), and a core
// (PartObstaclePair) contains its part.
// Distances are signed: negative is a penetration depth (exact for the sphere, box, cylinder
// and capsule pairs used here, through libccd's GJK/EPA); against a mesh obstacle, and for
// a robot mesh against anything, FCL measures separation only, and contact is reported as
// distance 0. Meshes are surfaces: a robot entirely inside a closed mesh does not touch it,
// nor does an obstacle entirely inside a robot mesh.
#pragma once

#include "amflat/collision/triangle_mesh.hpp"
#include "amflat/model/model.hpp"
#include "amflat/scene/scene.hpp"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <vector>

namespace amflat {

struct RobotConfiguration {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();      // m, base origin in W
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  Eigen::VectorXd q;                                   // rad
};

// The configuration of a hover point: base level (roll = pitch = 0) at the given yaw.
RobotConfiguration hover_configuration(const Eigen::Vector3d& p_WB, double yaw, const Eigen::VectorXd& q);

// A link's capsule in W: the segment a_W..b_W swept by a sphere of `radius`.
struct LinkCapsule {
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero(), b_W = Eigen::Vector3d::Zero();
  double radius = 0.0;
};
std::vector<LinkCapsule> link_capsules(const Model& model, const RobotConfiguration& x);

// The tool point in W: the origin of the last link's frame plus the payload offset in it (where
// the payload hangs). Throws std::invalid_argument without an arm (k = 0: no tool).
Eigen::Vector3d tool_point(const Model& model, const RobotConfiguration& x);

// The farthest any robot point gets from the base origin, in any configuration (m): the base
// shape's extent, or the mount offset plus the link lengths and the largest link radius.
// Moving the base by d, the yaw by dpsi or any joint by dq moves no point by more than
// d + reach (|dpsi| + |dq|).
double robot_reach(const Scene& scene, const Model& model);

// Robot parts: 0 = the base, i = link i.
std::string part_name(int part);

struct ClosestPair {
  double distance = 0.0;  // m, signed: < 0 is penetration
  int robot_part = 0;
  int obstacle = -1;      // index into scene.world.obstacles then world.maps (see WorldDescription), -1: a self pair
  int other_part = -1;    // the other robot part of a self pair
  Eigen::Vector3d point_robot_W = Eigen::Vector3d::Zero(), point_other_W = Eigen::Vector3d::Zero();
  bool found = false;     // false: nothing to measure (no obstacles, no self pairs)
};
// "link 2 and obstacle 3 (box at (2, 0, 1))" and the like.
std::string describe(const ClosestPair& pair, const Scene& scene);

struct CollisionOptions {
  // Between non-adjacent links, and between links 2.. and the base; parts with only
  // zero-length links between them meet at a joint and are adjacent.
  bool self_collision = true;
  double self_margin = 0.0;    // m: self pairs closer than this count as colliding
};

// A robot part and an obstacle. With `core`, the part stands for its core grown by the
// part's reach beyond it: a link's axis by its radius (the capsule itself), the base's centre
// by its circumradius; a link with real (URDF) shapes, its covering spheres' centres each by
// its sphere's radius (the nearest of them: tighter than its bounding capsule, which could not
// pass where its shapes do). The grown core contains the part, so its separation is
// conservative, and it stays smooth while the part itself overlaps the obstacle (for a
// capsule link, exact while its axis is clear).
// With obstacle = -1 it is a self pair of `part` and `other_part` (a core only for a link `part`).
// With sphere >= 0 (links only, not a core) the part stands for that one of its covering
// spheres (see link_spheres): a sphere's separation from a convex obstacle is smooth where a
// capsule's is not (a link parallel to a face, whose closest point jumps from end to end).
// It is measured as its centre's less its radius, so it goes on below zero (a penetration)
// while the centre is clear of the obstacle.
struct PartObstaclePair {
  int part = 0;
  int obstacle = 0;
  bool core = false;
  int other_part = -1;
  int sphere = -1;
  bool operator==(const PartObstaclePair& o) const {
    return part == o.part && obstacle == o.obstacle && core == o.core && other_part == o.other_part &&
           sphere == o.sphere;
  }
};

// A link's covering spheres: centres evenly along its axis, both ends included, with the
// radius that covers its capsule, at most kSphereOvershoot beyond the capsule's radius.
constexpr double kSphereOvershoot = 0.005;  // m
struct LinkSpheres {
  int count = 1;        // centres at a + j / (count - 1) (b - a), j = 0..count-1 (one: a point link)
  double radius = 0.0;  // m
};
LinkSpheres link_spheres(double length, double capsule_radius);

// The covering spheres of a real (URDF) shape, in the shape's own frame, which they contain: a
// sphere itself; a box cut into a grid of equal cells, each in its circumscribed sphere; a
// cylinder cut along its axis, each slice in the sphere through its rims; a mesh's bounding
// box cut into cells, each cut down to the bounding box of the pieces of the triangles' boxes
// inside it (the surface there lies in that), in its circumscribed sphere. At most
// kMaxShapeSpheres, the grid chosen so that a sphere reaches least far beyond its cell (box)
// or slice (cylinder): `overshoot`, the most any sphere reaches beyond them along an axis (for
// a mesh, beyond its cut-down cells), the bound by which rows using the spheres are
// conservative.
constexpr int kMaxShapeSpheres = 32;
struct CoveringSphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.0;
};
std::vector<CoveringSphere> shape_spheres(const Shape& shape, const TriangleMesh* mesh, double* overshoot = nullptr);

// One checker per thread: queries move the robot's FCL objects. A copy shares the obstacles'
// geometry and the robot's real shapes (meshes, maps and their distance fields are loaded and
// built once) and has collision objects of its own: copy a checker for each thread or planner.
class CollisionChecker {
 public:
  explicit CollisionChecker(const Scene& scene, const CollisionOptions& options = {});
  ~CollisionChecker();
  CollisionChecker(const CollisionChecker& other);
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;

  // True when a robot part overlaps an obstacle, or a self pair is closer than self_margin.
  bool in_collision(const RobotConfiguration& x);
  // True when every obstacle is at least `clearance` away and no self pair is in collision
  // (stops at the first offending pair: cheaper than closest()).
  bool clear_by(const RobotConfiguration& x, double clearance);
  // The closest robot-obstacle pair (signed distance).
  ClosestPair closest_obstacle(const RobotConfiguration& x);
  // The closest self pair (signed distance; not found when there is none to check).
  ClosestPair closest_self(const RobotConfiguration& x);
  // The smallest separation of the self pairs, -1 when any overlaps, infinite when there are
  // none (no penetration depth is computed: cheap, for validity).
  double self_separation(const RobotConfiguration& x);
  // The same against the obstacles. Planning uses these: penetration depth (libccd's EPA)
  // trips an assertion of Debian's libfcl on some overlaps and aborts the process.
  double obstacle_separation(const RobotConfiguration& x);
  // The first robot part and obstacle found overlapping (distance 0, no depth), if any.
  ClosestPair first_contact(const RobotConfiguration& x);

  // The self pairs checked (see CollisionOptions), as pairs with obstacle -1.
  std::vector<PartObstaclePair> self_pairs() const;
  // The obstacles within `radius` of robot part `part` at x (separation, no depth), nearest
  // first; with sphere >= 0, of that covering sphere of link `part`.
  std::vector<int> obstacles_near(const RobotConfiguration& x, int part, double radius, int sphere = -1);
  // How many covering spheres link i has (see link_spheres).
  int sphere_count(int link) const;
  // The most any point of any part can have moved from configuration a to b, part by part: the
  // base by |dp_WB| plus its reach from the origin times the attitude's rotation angle, a link
  // by the farther of its axis' ends plus its radius times its frame's rotation angle (at
  // most the base's plus each joint's up to it). Every obstacle separation changes by at most
  // this (a Verlet list's skin test); far tighter than displacement_bound for a small base
  // under an arm.
  double max_part_displacement(const RobotConfiguration& a, const RobotConfiguration& b) const;
  // The separation of each pair at x, with its closest points, into out (in the order of
  // pairs). False, with out incomplete, as soon as a pair overlaps: no penetration depth is
  // computed (libccd's EPA is not robust enough for an optimizer's iterates), so a caller
  // needs a configuration where every listed pair is apart.
  bool pair_separations(const RobotConfiguration& x, const std::vector<PartObstaclePair>& pairs,
                        std::vector<ClosestPair>& out);

  const Model& model() const;
  int obstacle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace amflat
