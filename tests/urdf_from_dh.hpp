// A URDF text describing exactly a DH scene's robot (its base, mount, links, limits and
// capsules), and that scene rewritten to read it: the two sides of the URDF-DH equivalence.
#pragma once

#include "amflat/model/rotation.hpp"
#include "amflat/scene/scene.hpp"

#include <Eigen/Geometry>

#include <cstdio>
#include <sstream>
#include <string>

namespace amflat::testing {

inline std::string numbers(const Eigen::Vector3d& v) {
  char text[96];
  std::snprintf(text, sizeof text, "%.17g %.17g %.17g", v.x(), v.y(), v.z());
  return text;
}

inline std::string origin(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  return "<origin xyz=\"" + numbers(xyz) + "\" rpy=\"" + numbers(rpy) + "\"/>";
}

inline std::string inertial(double mass, const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy, const Eigen::Matrix3d& I) {
  char text[400];
  std::snprintf(text, sizeof text,
                "<inertial>%s<mass value=\"%.17g\"/><inertia ixx=\"%.17g\" ixy=\"%.17g\" ixz=\"%.17g\" iyy=\"%.17g\" "
                "iyz=\"%.17g\" izz=\"%.17g\"/></inertial>",
                origin(xyz, rpy).c_str(), mass, I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2));
  return text;
}

inline std::string geometry(const Shape& s) {
  char text[200];
  if (s.type == Shape::Type::Box)
    std::snprintf(text, sizeof text, "<box size=\"%s\"/>", numbers(s.box_size).c_str());
  else if (s.type == Shape::Type::Cylinder)
    std::snprintf(text, sizeof text, "<cylinder radius=\"%.17g\" length=\"%.17g\"/>", s.radius, s.length);
  else
    std::snprintf(text, sizeof text, "<sphere radius=\"%.17g\"/>", s.radius);
  return text;
}

inline Shape sphere(double radius) {
  Shape s;
  s.type = Shape::Type::Sphere;
  s.radius = radius;
  return s;
}

// Links base, link1..linkk and a massless tip (frame k); link i is the URDF link of joint i,
// whose next joint's origin is DH's Rz(theta) Tz(d) Tx(a) Rx(alpha) = (xyz, rpy (alpha, 0, theta)).
// Each link's capsule is a sphere of the capsule's radius at its joint: the same bound.
inline std::string urdf_from_dh(const RobotDescription& robot) {
  std::ostringstream u;
  u << "<?xml version=\"1.0\"?>\n<robot name=\"from_dh\">\n<link name=\"base\">"
    << inertial(robot.base.mass, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), robot.base.inertia_B)
    << "<collision><geometry>" << geometry(robot.base.collision) << "</geometry></collision></link>\n";
  Eigen::Vector3d xyz = robot.arm.mount.xyz, rpy = robot.arm.mount.rpy;  // joint i's origin in its parent
  std::string parent = "base";
  for (std::size_t i = 0; i < robot.arm.links.size(); ++i) {
    const LinkDescription& link = robot.arm.links[i];
    const std::string name = "link" + std::to_string(i + 1);
    const Eigen::Matrix3d R = rotation_from_rpy({link.dh.alpha, 0.0, link.dh.theta});
    const Eigen::Vector3d p(link.dh.a * std::cos(link.dh.theta), link.dh.a * std::sin(link.dh.theta), link.dh.d);
    u << "<joint name=\"joint" << i + 1 << "\" type=\"revolute\"><parent link=\"" << parent << "\"/><child link=\"" << name
      << "\"/>" << origin(xyz, rpy) << "<axis xyz=\"0 0 1\"/>";
    char limit[200];
    std::snprintf(limit, sizeof limit, "<limit lower=\"%.17g\" upper=\"%.17g\" effort=\"%.17g\" velocity=\"%.17g\"/>",
                  link.limits.q_min, link.limits.q_max, link.limits.tau_max, link.limits.dq_max);
    u << limit << "</joint>\n<link name=\"" << name << "\">"
      << inertial(link.mass, p + R * link.com_i, {link.dh.alpha, 0.0, link.dh.theta}, link.inertia_i)
      << "<collision><geometry>" << geometry(sphere(link.radius)) << "</geometry></collision></link>\n";
    xyz = p;
    rpy = Eigen::Vector3d(link.dh.alpha, 0.0, link.dh.theta);
    parent = name;
  }
  u << "<link name=\"tip\"/><joint name=\"tip_mount\" type=\"fixed\"><parent link=\"" << parent
    << "\"/><child link=\"tip\"/>" << origin(xyz, rpy) << "</joint>\n</robot>\n";
  return u.str();
}

// Scene text with its robot.base and robot.arm blocks (two-space keys under robot:) replaced
// by robot.urdf, with the DH scene's geometry: each link its bounding capsule (the URDF's
// spheres at the joints give the DH capsule's radius), `collision: capsules`.
inline std::string with_urdf_robot(const std::string& scene_text, const std::string& urdf_file) {
  std::istringstream in(scene_text);
  std::ostringstream out;
  std::string line;
  bool in_robot = false, dropping = false;
  while (std::getline(in, line)) {
    const bool top_key = !line.empty() && line[0] != ' ' && line[0] != '#';
    if (top_key) in_robot = line.rfind("robot:", 0) == 0;
    const bool robot_key = in_robot && line.size() > 2 && line.rfind("  ", 0) == 0 && line[2] != ' ' && line[2] != '#';
    if (robot_key) dropping = line.rfind("  base:", 0) == 0 || line.rfind("  arm:", 0) == 0;
    if (top_key) dropping = false;
    if (dropping) continue;
    out << line << "\n";
    if (top_key && in_robot) out << "  urdf: {file: " << urdf_file << ", base_link: base, end_link: tip, collision: capsules}\n";
  }
  return out.str();
}

}  // namespace amflat::testing
