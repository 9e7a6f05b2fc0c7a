// What the plan's stages share, built once from the scene: the robot's model and the collision
// world (meshes loaded once), instead of each stage rebuilding them from the Scene.
#pragma once

#include "amflat/collision/collision_checker.hpp"
#include "amflat/model/model.hpp"
#include "amflat/scene/scene.hpp"

namespace amflat {

struct PlanningProblem {
  explicit PlanningProblem(const Scene& s) : scene(s), model(make_model(s)), world(s) {}
  PlanningProblem(Scene&&) = delete;  // the scene must outlive the problem
  const Scene& scene;      // outlives the problem
  const Model model;       // the robot without payload (a stage sets its payload on a copy)
  CollisionChecker world;  // queries move its robot objects: one problem per thread; the
                           // waypoint planner's legs check copies (the geometry shared)
};

}  // namespace amflat
