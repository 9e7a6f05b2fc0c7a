// Speed of the whole-body collision queries (target: a full-robot check against 50
// obstacles in at most 20 us) and of waypoint planning with RRTConnect (target: at most 0.5
// s per leg; the per-scene figures come from `tools/bench`, which plans every scene).
#include "amflat/collision/collision_checker.hpp"
#include "amflat/planning/waypoint_planner.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <benchmark/benchmark.h>

#include <random>
#include <sstream>

namespace amflat {
namespace {

// The paper's robot (k = 2) among 50 random boxes, spheres, cylinders and capsules filling
// a 10 m x 10 m x 4 m volume, and random hover configurations in it.
struct ClutteredWorld {
  Scene scene;
  std::vector<RobotConfiguration> configurations;

  ClutteredWorld() {
    scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml");
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    scene.world.obstacles.clear();
    for (int i = 0; i < 50; ++i) {
      Obstacle o;
      o.shape.type = static_cast<Shape::Type>(i % 4);
      o.shape.box_size = Eigen::Vector3d(0.2 + u(rng), 0.2 + u(rng), 0.2 + u(rng));
      o.shape.radius = 0.1 + 0.3 * u(rng);
      o.shape.length = 0.2 + u(rng);
      o.placement.xyz = Eigen::Vector3d(-5 + 10 * u(rng), -5 + 10 * u(rng), 4 * u(rng));
      o.placement.rpy = Eigen::Vector3d(u(rng), u(rng), 3 * u(rng));
      scene.world.obstacles.push_back(o);
    }
    for (int i = 0; i < 256; ++i)
      configurations.push_back(hover_configuration({-5 + 10 * u(rng), -5 + 10 * u(rng), 4 * u(rng)}, 6 * u(rng),
                                                   Eigen::Vector2d(-2 + 4 * u(rng), -2 + 4 * u(rng))));
  }
};

void BM_InCollision50Obstacles(benchmark::State& st) {
  ClutteredWorld w;
  CollisionChecker checker(w.scene);
  std::size_t i = 0, hits = 0;
  for (auto _ : st) hits += checker.in_collision(w.configurations[i++ % w.configurations.size()]);
  st.SetLabel("k = 2, " + std::to_string(100 * hits / std::max<std::size_t>(1, i)) + "% in collision");
}

void BM_ClearBy50Obstacles(benchmark::State& st) {
  ClutteredWorld w;
  CollisionChecker checker(w.scene);
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(checker.clear_by(w.configurations[i++ % w.configurations.size()], 0.2));
  st.SetLabel("k = 2, clearance 0.2 m (the planner's validity check)");
}

void BM_ClosestObstacle50(benchmark::State& st) {
  ClutteredWorld w;
  CollisionChecker checker(w.scene);
  std::size_t i = 0;
  for (auto _ : st) benchmark::DoNotOptimize(checker.closest_obstacle(w.configurations[i++ % w.configurations.size()]));
  st.SetLabel("k = 2, signed distance and closest pair");
}

void BM_PlanPaperDelivery(benchmark::State& st) {
  const Scene scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/paper_delivery.yaml");
  unsigned seed = 1;
  for (auto _ : st) {
    PlannerOptions options;
    options.seed = seed++;
    benchmark::DoNotOptimize(plan_waypoints(scene, options));
  }
  st.SetLabel("RRTConnect, 2 legs, simplified and checked at 1 cm");
}

BENCHMARK(BM_InCollision50Obstacles);
BENCHMARK(BM_ClearBy50Obstacles);
BENCHMARK(BM_ClosestObstacle50);
BENCHMARK(BM_PlanPaperDelivery)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace amflat

BENCHMARK_MAIN();
