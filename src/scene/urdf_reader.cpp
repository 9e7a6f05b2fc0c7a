// URDF arms: urdfdom parses, this file walks the chain from base_link to end_link and brings
// it into the model's general joint form (scene.hpp's frames; the derivation is in
// scenes/README.md, "Arms from URDF").
//
// Bodies: the base (base_link) and, per movable joint i, the link it moves; links hung on a
// body by fixed joints are merged into it (mass, inertia, collision geometry). Frame i-1 is
// joint i's frame turned so that its z is the joint axis: C_{i-1} A_i Q_i, with C the body's
// URDF link frame, A_i the fixed origins from C_{i-1} to joint i, Q_i z = axis_i. Then
// frame i = frame (i-1) Rz(q_i) Q_i^T G_i with G_i the next joint frame (or end_link) in C_i.
#include "urdf_reader.hpp"

#include "amflat/collision/triangle_mesh.hpp"
#include "amflat/scene/rigid_body_inertia.hpp"
#include "amflat/scene/scene_loader.hpp"
#include "scene_validation.hpp"
#include "yaml_reader.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>

namespace amflat::scene_detail {
namespace {

using Pose = Eigen::Isometry3d;

// urdfdom reports problems through console_bridge, and a broken sub-element (a box of two
// numbers, a mass of "abc") only logs an error and is dropped: any logged error fails the read.
class ErrorCollector : public console_bridge::OutputHandler {
 public:
  std::string first_error;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
};

struct Reader {
  const UrdfRequest& request;
  urdf::ModelInterfaceSharedPtr model;

  // Names and urdfdom's messages are printable()'d: a URDF's bytes are input like a scene's.
  [[noreturn]] void fail(const std::string& element, const std::string& problem) const {
    throw SceneError(request.file, 0, 0, printable(element), printable(problem));
  }
  static std::string link_name(const urdf::Link& link) { return "link " + quote(link.name); }
  static std::string joint_name(const urdf::Joint& joint) { return "joint " + quote(joint.name); }
};

Pose pose_of(const urdf::Pose& p) {
  Pose X = Pose::Identity();
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return X;
}

const char* type_name(int type) {
  switch (type) {
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::FIXED: return "fixed";
  }
  return "unknown";
}

urdf::ModelInterfaceSharedPtr parse(const UrdfRequest& request) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(request.file, error))
    throw SceneError(request.scene_source, 0, 0, "robot.urdf.file", "cannot read the URDF file " + quote(request.file));
  // console_bridge's handler is process-wide: one parse at a time (Python threads may load
  // scenes at once), and the handler restored however the parse ends.
  static std::mutex parsing;
  const std::lock_guard<std::mutex> lock(parsing);
  ErrorCollector collector;
  struct Restore {
    ~Restore() { console_bridge::restorePreviousOutputHandler(); }
  };
  console_bridge::useOutputHandler(&collector);
  const Restore restore;
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(request.file);
  if (!model || !collector.first_error.empty())
    throw SceneError(request.file, 0, 0, "",
                     printable("not a valid URDF: " + (collector.first_error.empty() ? "urdfdom rejects it" : collector.first_error)));
  return model;
}

// One rigid body of the model: its URDF link and the links fixed to it, each with its pose.
struct Body {
  urdf::LinkConstSharedPtr link;
  std::vector<std::pair<urdf::LinkConstSharedPtr, Pose>> parts;  // X_CL: part in the body's link
};

// The chain's movable joints from base_link down to end_link, and the fixed joints between.
struct Chain {
  std::vector<urdf::JointConstSharedPtr> joints;  // every joint on the path, in order
};

Chain find_chain(const Reader& r, const urdf::Link& base, const urdf::Link& end) {
  Chain chain;
  for (urdf::LinkConstSharedPtr link = r.model->getLink(end.name); link->name != base.name;) {
    if (!link->parent_joint)
      r.fail("link '" + end.name + "'", "end_link is not below base_link '" + base.name + "' in the URDF's tree");
    chain.joints.insert(chain.joints.begin(), link->parent_joint);
    link = r.model->getLink(link->parent_joint->parent_link_name);
  }
  for (const auto& joint : chain.joints) {
    if (joint->type != urdf::Joint::REVOLUTE && joint->type != urdf::Joint::CONTINUOUS && joint->type != urdf::Joint::FIXED)
      r.fail(Reader::joint_name(*joint), std::string("is ") + type_name(joint->type) +
                                             ": an arm's joints must be revolute, continuous or fixed");
    if (joint->mimic)  // coupled to another joint: not a degree of freedom of its own
      r.fail(Reader::joint_name(*joint), "mimics joint '" + joint->mimic->joint_name +
                                             "': coupled joints are not supported (an arm's joints are independent)");
  }
  return chain;
}

bool on_chain(const Chain& chain, const urdf::Joint& joint) {
  return std::any_of(chain.joints.begin(), chain.joints.end(), [&](const auto& j) { return j->name == joint.name; });
}

// Gathers `link` and what hangs on it by fixed joints off the chain; a movable joint off the
// chain is a branch, which the model cannot hold.
void gather(const Reader& r, const Chain& chain, const urdf::LinkConstSharedPtr& link, const Pose& X_CL, Body& body) {
  body.parts.emplace_back(link, X_CL);
  for (const auto& joint : link->child_joints) {
    if (on_chain(chain, *joint)) continue;
    if (joint->type != urdf::Joint::FIXED)
      r.fail(Reader::joint_name(*joint), std::string("is ") + type_name(joint->type) + " and leaves the chain from base_link '" +
                                             r.request.base_link + "' to end_link '" + r.request.end_link +
                                             "' at link '" + link->name + "': a branching chain is not supported");
    gather(r, chain, r.model->getLink(joint->child_link_name), X_CL * pose_of(joint->parent_to_joint_origin_transform), body);
  }
}

// The bodies along the chain: [0] the base, [i] the link joint i moves. A fixed joint on the
// chain hangs its child on the current body.
std::vector<Body> bodies_of(const Reader& r, const Chain& chain, const urdf::LinkConstSharedPtr& base) {
  std::vector<Body> bodies(1);
  bodies[0].link = base;
  gather(r, chain, base, Pose::Identity(), bodies[0]);
  Pose X_CL = Pose::Identity();  // the current chain link in its body's link
  for (const auto& joint : chain.joints) {
    const urdf::LinkConstSharedPtr child = r.model->getLink(joint->child_link_name);
    if (joint->type == urdf::Joint::FIXED) {
      X_CL = X_CL * pose_of(joint->parent_to_joint_origin_transform);
      gather(r, chain, child, X_CL, bodies.back());
      continue;
    }
    bodies.push_back({child, {}});
    X_CL = Pose::Identity();
    gather(r, chain, child, X_CL, bodies.back());
  }
  return bodies;
}

// Mass properties of a body in its link frame C: each part's <inertial> moved there.
RigidBodyInertia inertia_of(const Reader& r, const Body& body) {
  RigidBodyInertia sum;
  for (const auto& [link, X_CL] : body.parts) {
    const bool required = link == body.link;  // a fixed-on part may be a massless frame
    if (!link->inertial) {
      if (required) r.fail(Reader::link_name(*link), "has no <inertial>: amflat needs every moving body's mass and inertia");
      continue;
    }
    const urdf::Inertial& in = *link->inertial;
    if (!(in.mass > 0.0)) r.fail(Reader::link_name(*link) + " <inertial><mass>", "must be > 0 (got " + format_number(in.mass) + ")");
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const std::string problem = inertia_problem(I);
    if (!problem.empty()) r.fail(Reader::link_name(*link) + " <inertial><inertia>", problem);
    const Pose X_CI = X_CL * pose_of(in.origin);  // the inertial frame in C
    sum = combine(sum, {in.mass, X_CI.translation(), X_CI.linear() * I * X_CI.linear().transpose()});
  }
  return sum;
}

// A mesh file as URDF names it: absolute, file://, or relative to the URDF's folder.
std::string mesh_path(const Reader& r, const urdf::Link& link, const std::string& name) {
  if (name.rfind("package://", 0) == 0)
    r.fail(Reader::link_name(link) + " <collision><mesh>", "'" + name +
               "': package:// paths need a ROS package index; give the path relative to the URDF file");
  const std::string path = name.rfind("file://", 0) == 0 ? name.substr(7) : name;
  if (!path.empty() && path[0] == '/') return path;
  return (std::filesystem::path(r.request.file).parent_path() / path).string();
}

std::string collision_name(const urdf::Link& link, std::size_t index) {
  return Reader::link_name(link) + " <collision>" + (link.collision_array.size() > 1 ? "[" + std::to_string(index) + "]" : "");
}

std::string numbers(std::initializer_list<double> values) {
  std::string out;
  for (double v : values) out += (out.empty() ? "" : " ") + format_number(v);
  return out;
}

// A <collision>'s geometry as a Shape in its own frame, checked: a non-positive size is a
// named error here (urdfdom takes any number), as a mesh that does not read.
Shape shape_of(const Reader& r, const urdf::Link& link, std::size_t index, const urdf::Geometry& g) {
  const std::string where = collision_name(link, index);
  Shape shape;
  switch (g.type) {
    case urdf::Geometry::SPHERE: {
      shape.type = Shape::Type::Sphere;
      shape.radius = static_cast<const urdf::Sphere&>(g).radius;
      if (!(shape.radius > 0.0)) r.fail(where + "<sphere radius>", "must be > 0 (got " + format_number(shape.radius) + ")");
      return shape;
    }
    case urdf::Geometry::BOX: {
      const urdf::Vector3& d = static_cast<const urdf::Box&>(g).dim;
      shape.type = Shape::Type::Box;
      shape.box_size = Eigen::Vector3d(d.x, d.y, d.z);
      if (!(d.x > 0.0 && d.y > 0.0 && d.z > 0.0))
        r.fail(where + "<box size>", "every edge must be > 0 (got " + numbers({d.x, d.y, d.z}) + ")");
      return shape;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      shape.type = Shape::Type::Cylinder;
      shape.radius = c.radius;
      shape.length = c.length;
      if (!(c.radius > 0.0)) r.fail(where + "<cylinder radius>", "must be > 0 (got " + format_number(c.radius) + ")");
      if (!(c.length > 0.0)) r.fail(where + "<cylinder length>", "must be > 0 (got " + format_number(c.length) + ")");
      return shape;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(g);
      shape.type = Shape::Type::Mesh;
      shape.mesh_file = std::filesystem::absolute(mesh_path(r, link, m.filename)).lexically_normal().string();
      shape.mesh_scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
      if (!(m.scale.x > 0.0 && m.scale.y > 0.0 && m.scale.z > 0.0))
        r.fail(where + "<mesh scale>", "every factor must be > 0 (got " + numbers({m.scale.x, m.scale.y, m.scale.z}) + ")");
      return shape;
    }
  }
  r.fail(where, "unknown geometry type");
}

// Points whose convex hull holds the shape (its own frame): a box's or cylinder's corners (the
// cylinder's bounding box: conservative), a mesh's vertices; a sphere is its centre, grown
// by `grow`.
std::vector<Eigen::Vector3d> hull_points(const Reader& r, const urdf::Link& link, const Shape& s, double& grow) {
  grow = 0.0;
  auto corners = [](const Eigen::Vector3d& half) {
    std::vector<Eigen::Vector3d> out;
    for (int c = 0; c < 8; ++c)
      out.emplace_back(c & 1 ? half.x() : -half.x(), c & 2 ? half.y() : -half.y(), c & 4 ? half.z() : -half.z());
    return out;
  };
  switch (s.type) {
    case Shape::Type::Sphere: grow = s.radius; return {Eigen::Vector3d::Zero()};
    case Shape::Type::Box: return corners(0.5 * s.box_size);
    case Shape::Type::Cylinder: return corners(Eigen::Vector3d(s.radius, s.radius, 0.5 * s.length));
    case Shape::Type::Mesh:
      try {
        return load_triangle_mesh(s.mesh_file, s.mesh_scale).vertices;
      } catch (const std::runtime_error& e) {
        r.fail(Reader::link_name(link) + " <collision><mesh>", e.what());
      }
    case Shape::Type::Capsule: break;
  }
  r.fail(Reader::link_name(link) + " <collision>", "unknown geometry type");
}

// A body's collision shapes, each with its pose in the body's link frame C.
struct BodyShape {
  const urdf::Link* link;
  PartShape part;  // R, p: X_CG
};
std::vector<BodyShape> body_shapes(const Reader& r, const Body& body) {
  std::vector<BodyShape> out;
  for (const auto& [link, X_CL] : body.parts)
    for (std::size_t i = 0; i < link->collision_array.size(); ++i) {
      const auto& collision = link->collision_array[i];
      if (!collision || !collision->geometry) continue;
      BodyShape s{link.get(), {}};
      s.part.shape = shape_of(r, *link, i, *collision->geometry);
      const Pose X_CG = X_CL * pose_of(collision->origin);
      s.part.R = X_CG.linear();
      s.part.p = X_CG.translation();
      s.part.name = collision_name(*link, i);
      out.push_back(std::move(s));
    }
  return out;
}

// The shapes in the part's frame P, given C in P.
std::vector<PartShape> in_part_frame(const std::vector<BodyShape>& shapes, const Pose& X_PC) {
  std::vector<PartShape> out;
  for (const BodyShape& s : shapes) {
    PartShape moved = s.part;
    moved.R = X_PC.linear() * s.part.R;
    moved.p = X_PC * s.part.p;
    out.push_back(std::move(moved));
  }
  return out;
}

// The largest distance from the segment [a, b] (in the body's link frame C) of any point of
// the body's collision geometry: the radius of a capsule about the segment that holds it all.
double bounding_radius(const Reader& r, const Body& body, const std::vector<BodyShape>& shapes, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b) {
  double radius = 0.0;
  const Eigen::Vector3d ab = b - a;
  for (const BodyShape& s : shapes) {
    double grow = 0.0;
    for (const Eigen::Vector3d& point : hull_points(r, *s.link, s.part.shape, grow)) {
      const Eigen::Vector3d p = s.part.R * point + s.part.p;
      const double t = ab.squaredNorm() > 0.0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      radius = std::max(radius, (p - (a + t * ab)).norm() + grow);
    }
  }
  if (shapes.empty())
    r.fail(Reader::link_name(*body.link), "has no <collision> geometry (on it or on the links fixed to it): "
                                          "amflat keeps every part of the robot clear of the obstacles");
  return radius;
}

// The base's bounding shape, centred at the base CoM c (in base_link): a single box or cylinder
// placed there unrotated as it is, anything else as the sphere about c that holds it. (With
// the real shapes it only bounds them: reach, reports.)
Shape base_shape(const Reader& r, const Body& base, const std::vector<BodyShape>& shapes, const Eigen::Vector3d& c) {
  Shape shape;
  if (shapes.size() == 1) {
    const PartShape& s = shapes[0].part;
    if ((s.p - c).norm() < 1e-12 && s.R.isIdentity(1e-15) &&
        (s.shape.type == Shape::Type::Box || s.shape.type == Shape::Type::Cylinder))
      return s.shape;
  }
  shape.type = Shape::Type::Sphere;
  shape.radius = bounding_radius(r, base, shapes, c, c);
  return shape;
}

Eigen::Vector3d unit_axis(const Reader& r, const urdf::Joint& joint) {
  const Eigen::Vector3d u(joint.axis.x, joint.axis.y, joint.axis.z);
  if (!(u.norm() > 1e-9)) r.fail(Reader::joint_name(joint) + " <axis>", "is zero: a revolute joint needs a direction");
  return u.normalized();
}

// A rotation taking z onto the unit vector u, the identity when u is z.
Eigen::Matrix3d rotation_z_onto(const Eigen::Vector3d& u) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u).toRotationMatrix();
}

JointLimits limits_of(const Reader& r, const urdf::Joint& joint, bool& from_scene) {
  for (const UrdfJointLimits& given : r.request.joint_limits)
    if (given.joint == joint.name) {
      from_scene = true;
      return given.limits;
    }
  from_scene = false;
  if (joint.type == urdf::Joint::CONTINUOUS || !joint.limits)
    r.fail(Reader::joint_name(joint), "is continuous: give its limits in the scene, robot.urdf.joints: [{name: " + joint.name +
                                          ", q: [min, max], dq: ..., tau: ...}]");
  JointLimits limits;
  limits.q_min = joint.limits->lower;
  limits.q_max = joint.limits->upper;
  limits.dq_max = joint.limits->velocity;
  limits.tau_max = joint.limits->effort;
  return limits;
}

// Every robot.urdf.joints entry names a movable joint of the chain.
void check_limit_names(const Reader& r, const std::vector<urdf::JointConstSharedPtr>& movable) {
  for (const UrdfJointLimits& given : r.request.joint_limits)
    if (std::none_of(movable.begin(), movable.end(), [&](const auto& j) { return j->name == given.joint; }))
      throw SceneError(r.request.scene_source, 0, 0, given.field + ".name",
                       quote(given.joint) + " is no revolute or continuous joint of the chain from " +
                           quote(r.request.base_link) + " to " + quote(r.request.end_link) + " in " + quote(r.request.file));
}

urdf::LinkConstSharedPtr find_link(const Reader& r, const std::string& name, const char* field) {
  urdf::LinkConstSharedPtr link = r.model->getLink(name);
  if (!link)
    throw SceneError(r.request.scene_source, 0, 0, std::string("robot.urdf.") + field,
                     "no link " + quote(name) + " in " + quote(r.request.file));
  return link;
}

}  // namespace

UrdfRobot read_urdf_robot(const UrdfRequest& request) {
  Reader r{request, parse(request)};
  const urdf::LinkConstSharedPtr base = find_link(r, request.base_link, "base_link");
  // The base is base_link and what hangs below it on fixed joints: links above it would be
  // left out of its mass and shape.
  if (base->parent_joint)
    r.fail("link '" + request.base_link + "'", "base_link is below link '" + base->parent_joint->parent_link_name +
                                                   "': it must be the URDF's root (the links above it would be left out of the base)");
  const urdf::LinkConstSharedPtr end = find_link(r, request.end_link, "end_link");
  const Chain chain = find_chain(r, *base, *end);
  std::vector<urdf::JointConstSharedPtr> movable;
  for (const auto& joint : chain.joints)
    if (joint->type != urdf::Joint::FIXED) movable.push_back(joint);
  if (movable.size() > static_cast<std::size_t>(kMaxArmJoints))
    r.fail("link '" + request.end_link + "'", "the chain has " + std::to_string(movable.size()) +
                                                  " movable joints; amflat supports at most " + std::to_string(kMaxArmJoints));
  check_limit_names(r, movable);
  const std::vector<Body> bodies = bodies_of(r, chain, base);

  // G[i]: the pose in body i's link C_i of frame i (joint i+1 turned onto z; end_link for k).
  // A[i]: joint i+1's frame in C_i; found walking the chain's fixed origins.
  const std::size_t k = movable.size();
  std::vector<Pose> A(k + 1, Pose::Identity()), G(k + 1, Pose::Identity());
  std::vector<Eigen::Matrix3d> Q(k + 1, Eigen::Matrix3d::Identity());
  std::size_t body = 0;
  Pose X = Pose::Identity();
  for (const auto& joint : chain.joints) {
    X = X * pose_of(joint->parent_to_joint_origin_transform);
    if (joint->type == urdf::Joint::FIXED) continue;
    A[body] = X;
    Q[body + 1] = rotation_z_onto(unit_axis(r, *joint));
    ++body;
    X = Pose::Identity();
  }
  for (std::size_t i = 0; i < k; ++i) {
    G[i] = A[i];
    G[i].linear() = A[i].linear() * Q[i + 1];
  }
  G[k] = X;  // end_link in C_k

  UrdfRobot out;
  out.source.file = request.file;
  out.source.base_link = request.base_link;
  out.source.end_link = request.end_link;
  const RigidBodyInertia base_inertia = inertia_of(r, bodies[0]);
  out.base.mass = base_inertia.mass;
  out.base.inertia_B = base_inertia.inertia_com;
  const std::vector<BodyShape> base_shapes = body_shapes(r, bodies[0]);
  out.base.collision = base_shape(r, bodies[0], base_shapes, base_inertia.com);
  if (!request.bounding_capsules) {
    Pose X_BC = Pose::Identity();  // B is base_link moved to the CoM
    X_BC.translation() = -base_inertia.com;
    out.base.shapes = in_part_frame(base_shapes, X_BC);
  }
  // B: base_link moved to the base's CoM.
  out.arm.mount.xyz = G[0].translation() - base_inertia.com;
  out.arm.R_B0 = G[0].linear();
  out.source.links.push_back(base->name);
  for (std::size_t i = 1; i <= k; ++i) {
    const urdf::Joint& joint = *movable[i - 1];
    LinkDescription link;
    JointPlacement placement;  // Q_i^T G_i
    placement.R_JF = Q[i].transpose() * G[i].linear();
    placement.p_JF = Q[i].transpose() * G[i].translation();
    link.placement = placement;
    const RigidBodyInertia inertia = inertia_of(r, bodies[i]);
    const Eigen::Matrix3d R_iC = G[i].linear().transpose();  // C_i's axes in frame i
    link.mass = inertia.mass;
    link.com_i = R_iC * (inertia.com - G[i].translation());
    link.inertia_i = R_iC * inertia.inertia_com * R_iC.transpose();
    // The capsule's axis: origin i-1 (joint i's origin, C_i's) to origin i.
    const std::vector<BodyShape> shapes = body_shapes(r, bodies[i]);
    link.radius = bounding_radius(r, bodies[i], shapes, Eigen::Vector3d::Zero(), G[i].translation());
    if (!request.bounding_capsules) link.shapes = in_part_frame(shapes, G[i].inverse());
    bool from_scene = false;
    link.limits = limits_of(r, joint, from_scene);
    out.arm.links.push_back(link);
    out.source.links.push_back(bodies[i].link->name);
    out.source.joints.push_back(joint.name);
    out.source.scene_limits.push_back(from_scene);
  }
  return out;
}

}  // namespace amflat::scene_detail

