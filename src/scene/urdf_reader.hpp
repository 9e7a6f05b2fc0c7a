// Arms from URDF (robot.urdf in a scene): the chain from base_link to end_link, read with
// urdfdom into the model's general joint form. Internal to amflat_scene.
#pragma once

#include "amflat/scene/scene.hpp"

#include <optional>
#include <string>
#include <vector>

namespace amflat::scene_detail {

// A joint's limits given in the scene (robot.urdf.joints[]): required for a continuous joint,
// an override otherwise.
struct UrdfJointLimits {
  std::string joint;
  JointLimits limits;
  std::string field;  // its scene path, for messages ("robot.urdf.joints[0]")
};

struct UrdfRequest {
  std::string file;  // absolute, or relative to the working directory
  std::string base_link, end_link;
  std::vector<UrdfJointLimits> joint_limits;
  std::string scene_source;  // the scene file, for errors about scene fields
  // robot.urdf.collision: capsules: each part as its bounding capsule (sphere, for the base)
  // alone, as DH arms are; otherwise (shapes, the default) its real <collision> shapes.
  bool bounding_capsules = false;
};

// The base and the arm the URDF describes; robot.urdf (names for messages) filled in.
// Throws SceneError naming the URDF file and the link or joint.
struct UrdfRobot {
  BaseDescription base;
  ArmDescription arm;
  UrdfSource source;
};
UrdfRobot read_urdf_robot(const UrdfRequest& request);

}  // namespace amflat::scene_detail
