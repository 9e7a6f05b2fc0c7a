// Occupancy maps: loading a 10^6-point cloud (read + voxelize) and the clearance queries of a
// k = 2 robot in a map of 10^6 occupied voxels (issue 15's targets: <= 1 s and <= 5 us).
//
// The map: a 50 m x 50 m bumpy terrain at 5 cm (one voxel per column, heights in [0, 0.3] m
// from a smooth function, so that octomap cannot merge leaves), 10^6 voxels. The robot flies
// 0.35 to 1.5 m above it with its arm hanging or swung (BM_MapSeparationNear: the arm's tip 0 to
// 0.3 m above it).
#include "amflat/collision/collision_checker.hpp"
#include "amflat/scene/occupancy_map.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <random>

namespace {

using namespace amflat;

constexpr double kRes = 0.05;
constexpr int kSide = 1000;  // voxels per side: 10^6 in all

std::vector<Eigen::Vector3d> terrain_points() {
  std::vector<Eigen::Vector3d> points;
  points.reserve(kSide * kSide);
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j) {
      const double x = (i + 0.5) * kRes, y = (j + 0.5) * kRes;
      const double h = 0.15 + 0.1 * std::sin(0.7 * x) * std::cos(0.5 * y) + 0.05 * std::sin(2.3 * x + 1.1 * y);
      points.emplace_back(x, y, (std::floor(h / kRes) + 0.5) * kRes);
    }
  return points;
}

const std::string& cloud_file() {
  static const std::string file = [] {
    const std::string path = "/tmp/amflat_bench_terrain.ply";
    const std::vector<Eigen::Vector3d> points = terrain_points();
    std::ofstream out(path, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\nelement vertex " << points.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    for (const Eigen::Vector3d& p : points) {
      const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
      out.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
    }
    return path;
  }();
  return file;
}

void BM_LoadPointCloud(benchmark::State& state) {
  const std::string& file = cloud_file();
  std::size_t voxels = 0;
  for (auto _ : state) {
    const OccupancyMap map = voxelize_points(read_point_cloud(file), kRes);
    voxels = map.voxels.size();
    benchmark::DoNotOptimize(voxels);
  }
  state.counters["points"] = kSide * kSide;
  state.counters["voxels"] = static_cast<double>(voxels);
}
BENCHMARK(BM_LoadPointCloud)->Unit(benchmark::kMillisecond)->Iterations(3);

struct Fixture {
  Scene scene;
  std::unique_ptr<CollisionChecker> checker;
  std::vector<RobotConfiguration> configurations;
  std::vector<RobotConfiguration> near;  // the hanging arm's tip 0 to 0.3 m above the terrain
  Fixture() {
    scene = load_scene_file(std::string(AMFLAT_SOURCE_DIR) + "/scenes/shelf_pickup.yaml");
    scene.world.obstacles.clear();
    scene.world.maps.push_back(std::make_shared<OccupancyMap>(voxelize_points(terrain_points(), kRes)));
    checker = std::make_unique<CollisionChecker>(scene);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 256; ++i) {
      RobotConfiguration x;
      x.p_WB = Eigen::Vector3d(5.0 + 40.0 * u(rng), 5.0 + 40.0 * u(rng), 1.1 + 0.9 * u(rng));
      x.q = Eigen::Vector2d(-1.57 + 1.0 * u(rng), -0.5 + u(rng));
      configurations.push_back(x);
      x.p_WB.z() = 1.05 + 0.2 * u(rng);
      x.q = Eigen::Vector2d(-1.5707963, 0.0);
      if (!checker->in_collision(x)) near.push_back(x);
    }
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

// The robot's clearance from the map (separation, no nearest points): planning's query.
void BM_MapSeparation(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(f.checker->obstacle_separation(f.configurations[i++ % 256]));
  state.counters["voxels"] = static_cast<double>(f.scene.world.maps[0]->voxels.size());
}
BENCHMARK(BM_MapSeparation)->Unit(benchmark::kMicrosecond);

// The same near the terrain: the exact query's cost grows with the separation (FCL's octree
// traversal visits every node closer than its seed), so near contact it is cheaper.
void BM_MapSeparationNear(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(f.checker->obstacle_separation(f.near[i++ % f.near.size()]));
  state.counters["configurations"] = static_cast<double>(f.near.size());
}
BENCHMARK(BM_MapSeparationNear)->Unit(benchmark::kMicrosecond);

// The closest pair with its points (the audit's query).
void BM_MapClosest(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(f.checker->closest_obstacle(f.configurations[i++ % 256]).distance);
}
BENCHMARK(BM_MapClosest)->Unit(benchmark::kMicrosecond);

// Validity at the clearance (OMPL's check).
void BM_MapClearBy(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(f.checker->clear_by(f.configurations[i++ % 256], 0.05));
}
BENCHMARK(BM_MapClearBy)->Unit(benchmark::kMicrosecond);

// The optimizer's rows at one collocation point: each covering sphere of both links and the
// base's core against the map, with nearest points.
void BM_MapPairSeparations(benchmark::State& state) {
  Fixture& f = fixture();
  std::vector<PartObstaclePair> pairs{{0, 0, true}};
  for (int link = 1; link <= 2; ++link)
    for (int j = 0; j < f.checker->sphere_count(link); ++j) pairs.push_back({link, 0, false, -1, j});
  std::vector<ClosestPair> out;
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(f.checker->pair_separations(f.configurations[i++ % 256], pairs, out));
  state.counters["pairs"] = static_cast<double>(pairs.size());
}
BENCHMARK(BM_MapPairSeparations)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
