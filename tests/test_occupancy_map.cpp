// Occupancy maps from files: point clouds written by an independent writer (numpy,
// tests/clouds/write_clouds.py), OctoMap files written by octomap, voxelization, the scene
// fields and their named errors.
#include "cli_helpers.hpp"

#include "amflat/scene/occupancy_map.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <octomap/OcTree.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <tuple>

namespace amflat {
namespace {

using testing::read_text;
using testing::write_text;

// Each test has a folder of its own (ctest runs them as separate processes, in parallel),
// with the numpy writer's clouds in it.
class PointClouds : public ::testing::Test {
 protected:
  void SetUp() override {
    kDir = std::string(AMFLAT_BINARY_DIR) + "/test_occupancy_map/" + ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::create_directories(kDir);
    // Debian's python3 (python3-numpy, tools/install-deps), not whichever is first on PATH.
    const std::string command = "/usr/bin/python3 " + std::string(AMFLAT_SOURCE_DIR) + "/tests/clouds/write_clouds.py " + kDir;
    ASSERT_EQ(std::system(command.c_str()), 0);
  }
  std::vector<Eigen::Vector3d> reference(const std::string& name) const {
    std::vector<Eigen::Vector3d> out;
    std::istringstream s(read_text(kDir + "/" + name));
    for (double x, y, z; s >> x >> y >> z;) out.emplace_back(x, y, z);
    return out;
  }
  std::string kDir;
};

TEST_F(PointClouds, EveryFormatReadsTheWrittenPointsExactly) {
  const std::vector<Eigen::Vector3d> floats = reference("reference.txt"), doubles = reference("reference_double.txt");
  ASSERT_EQ(floats.size(), 257u);
  for (const auto& [file, expected] : std::vector<std::pair<std::string, const std::vector<Eigen::Vector3d>*>>{
           {"cloud_ascii.ply", &floats}, {"cloud_le.ply", &floats}, {"cloud_be.ply", &doubles},
           {"cloud_ascii.pcd", &floats}, {"cloud_binary.pcd", &floats}, {"cloud.xyz", &floats}}) {
    const std::vector<Eigen::Vector3d> points = read_point_cloud(kDir + "/" + file);
    ASSERT_EQ(points.size(), expected->size()) << file;
    for (std::size_t i = 0; i < points.size(); ++i) EXPECT_EQ(points[i], (*expected)[i]) << file << " point " << i;
  }
}

std::string error_of(const std::string& file) {
  try {
    read_point_cloud(file);
  } catch (const MapFileError& e) {
    return e.what();
  }
  return "";
}

TEST_F(PointClouds, BadFilesAreNamedErrors) {
  const std::string le = read_text(kDir + "/cloud_le.ply");
  write_text(kDir + "/truncated.ply", le.substr(0, le.size() - 5));
  EXPECT_EQ(error_of(kDir + "/truncated.ply"), "truncated: 257 points declared, the data holds 256");
  write_text(kDir + "/header.ply", le.substr(0, 60));
  EXPECT_EQ(error_of(kDir + "/header.ply"), "truncated: the PLY header has no 'end_header' line");
  write_text(kDir + "/magic.ply", "plx\n" + le.substr(4));
  EXPECT_EQ(error_of(kDir + "/magic.ply"), "not a PLY file (it does not start with 'ply')");
  std::string ascii = read_text(kDir + "/cloud_ascii.pcd");
  const std::size_t data = ascii.find("DATA ascii\n") + 11;
  ascii.replace(ascii.find(' ', data), 1, " nan ");
  write_text(kDir + "/nan.pcd", ascii);
  EXPECT_EQ(error_of(kDir + "/nan.pcd"), "point 0 is not finite");
  const std::string pcd = read_text(kDir + "/cloud_binary.pcd");
  write_text(kDir + "/truncated.pcd", pcd.substr(0, pcd.size() - 16));
  EXPECT_EQ(error_of(kDir + "/truncated.pcd"), "truncated: 257 points declared, the data holds 256");
  write_text(kDir + "/short.xyz", "1 2 3\n4 5\n");
  EXPECT_EQ(error_of(kDir + "/short.xyz"), "data line 2: 2 numbers, expected 3");
  write_text(kDir + "/word.xyz", "1 2 x\n");
  EXPECT_EQ(error_of(kDir + "/word.xyz"), "data line 1: not a number");
  EXPECT_EQ(error_of(kDir + "/cloud.las"), "unknown point cloud format '.las' (expected .ply, .pcd or .xyz)");
}

// Header counts are claims, not allocations: a PLY claiming 10^11 vertices with one row is
// truncated, and a PCD field repeated 10^9 times or a SIZE that narrows to 4 are refused.
TEST_F(PointClouds, HeaderCountsDoNotAllocate) {
  write_text(kDir + "/huge.ply", "ply\nformat ascii 1.0\nelement vertex 100000000000\nproperty float x\n"
                                 "property float y\nproperty float z\nend_header\n1 2 3\n");
  EXPECT_EQ(error_of(kDir + "/huge.ply").rfind("truncated", 0), 0u) << error_of(kDir + "/huge.ply");
  const std::string header = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n";
  write_text(kDir + "/count.pcd", header + "COUNT 1 1 1000000000\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_EQ(error_of(kDir + "/count.pcd"), "PCD header: COUNT 1000000000 of field z is not in [1, 4096]");
  write_text(kDir + "/size.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4294967300\nTYPE F F F\nCOUNT 1 1 1\n"
                                 "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n");
  EXPECT_EQ(error_of(kDir + "/size.pcd"), "PCD header: unsupported field size 4294967300");
}

TEST(Voxelize, EachPointMarksTheGridCubeHoldingIt) {
  const double res = 0.1;
  std::vector<Eigen::Vector3d> points;
  std::set<std::tuple<long, long, long>> cells;
  std::srand(3);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p = Eigen::Vector3d::Random() * 1.3;
    points.push_back(p);
    cells.insert({std::lround(std::floor(p.x() / res)), std::lround(std::floor(p.y() / res)), std::lround(std::floor(p.z() / res))});
  }
  const OccupancyMap map = voxelize_points(points, res);
  EXPECT_EQ(map.points_W.size(), points.size());
  // Leaves may be merged cubes: expand them into resolution cells.
  std::set<std::tuple<long, long, long>> marked;
  for (const OccupiedVoxel& v : map.voxels) {
    const int n = static_cast<int>(std::lround(v.size / res));
    const Eigen::Vector3d low = v.centre_W - Eigen::Vector3d::Constant(0.5 * v.size);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          marked.insert({std::lround(low.x() / res) + i, std::lround(low.y() / res) + j, std::lround(low.z() / res) + k});
  }
  EXPECT_EQ(marked, cells);
  EXPECT_THROW(voxelize_points(points, 0.0), MapFileError);
  points.push_back(Eigen::Vector3d(0.0, std::nan(""), 0.0));
  EXPECT_THROW(voxelize_points(points, res), MapFileError);
}

std::string octomap_error(const std::string& file) {
  try {
    read_octomap(file);
  } catch (const MapFileError& e) {
    return e.what();
  }
  return "";
}

// A 20 x 7 sheet of 5 cm voxels (x in [0, 1], y in [0, 0.35], z in [1, 1.05]) and a free leaf.
void write_sheet(const std::string& dir) {
  octomap::OcTree tree(0.05);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 7; ++j) tree.updateNode(octomap::point3d((i + 0.5f) * 0.05f, (j + 0.5f) * 0.05f, 1.0f), true);
  tree.updateNode(octomap::point3d(-1.0f, 0.0f, 0.0f), false);  // a free leaf: not an obstacle
  ASSERT_TRUE(tree.writeBinaryConst(dir + "/map.bt"));
  ASSERT_TRUE(tree.write(dir + "/map.ot"));
  const std::string bt = read_text(dir + "/map.bt");
  write_text(dir + "/magic.bt", "# Octomap OcTree binry file\n" + bt.substr(bt.find('\n') + 1));
}

TEST_F(PointClouds, OctomapBinaryAndFullFilesReadBackTheirLeaves) {
  write_sheet(kDir);
  for (const std::string file : {"/map.bt", "/map.ot"}) {
    const OccupancyMap map = read_octomap(kDir + file);
    EXPECT_EQ(map.resolution, 0.05) << file;
    double volume = 0.0;
    for (const OccupiedVoxel& v : map.voxels) volume += std::pow(v.size, 3);
    EXPECT_NEAR(volume, 140 * std::pow(0.05, 3), 1e-12) << file;
    EXPECT_NEAR(map.min_W.x(), 0.0, 1e-6);
    EXPECT_NEAR(map.max_W.x(), 1.0, 1e-6);
    EXPECT_NEAR(map.max_W.y(), 0.35, 1e-6);
  }
  const std::string bt = read_text(kDir + "/map.bt");
  write_text(kDir + "/truncated.bt", bt.substr(0, bt.size() - 3));
  EXPECT_EQ(octomap_error(kDir + "/truncated.bt").rfind("truncated: the node data ends after", 0), 0u);
  EXPECT_EQ(octomap_error(kDir + "/magic.bt").rfind("not an OctoMap file", 0), 0u);
  std::string sized = bt;
  sized.replace(sized.find("size "), 5, "size 1");
  write_text(kDir + "/sized.bt", sized);
  EXPECT_EQ(octomap_error(kDir + "/sized.bt").find("the header says 1"), 0u);
  std::string res = bt;
  res.replace(res.find("res "), 4, "res -");
  write_text(kDir + "/res.bt", res);
  EXPECT_EQ(octomap_error(kDir + "/res.bt"), "the resolution is not a positive number");
  const std::string ot = read_text(kDir + "/map.ot");
  write_text(kDir + "/truncated.ot", ot.substr(0, ot.size() - 1));
  EXPECT_EQ(octomap_error(kDir + "/truncated.ot").rfind("truncated:", 0), 0u);
}

// A scene with world fields added after world.clearance.
std::string scene_with(const std::string& fields) {
  std::string text = read_text(testing::scene("shelf_pickup.yaml"));
  const std::string at = "  clearance: 0.04\n";
  text.replace(text.find(at), at.size(), at + fields);
  return text;
}

std::string scene_error(const std::string& text, const std::string& dir) {
  try {
    parse_scene(text, dir + "/scene.yaml");
  } catch (const SceneError& e) {
    return e.field() + ": " + e.problem();
  }
  return "";
}

// The distance field is dense over the map's box: one far point at a fine resolution would
// need 10^10 cells. Refused when the scene is read, naming the field.
TEST_F(PointClouds, AMapTooLargeForItsDistanceFieldIsANamedError) {
  write_text(kDir + "/far.xyz", "0 0 1\n200 150 3\n");
  const std::string e = scene_error(scene_with("  point_cloud: {file: far.xyz, resolution: 0.01}\n"), kDir);
  EXPECT_EQ(e.rfind("world.point_cloud.file: the point cloud '" + kDir + "/far.xyz' spans 200", 0), 0u) << e;
  EXPECT_NE(e.find("more than 1.34218e+08 (use a coarser resolution or crop the map)"), std::string::npos) << e;
  write_text(kDir + "/near.xyz", "0 0 1\n2 1.5 3\n");
  EXPECT_EQ(scene_error(scene_with("  point_cloud: {file: near.xyz, resolution: 0.05}\n"), kDir), "");
}

TEST_F(PointClouds, SceneFieldsReadMapsAndNameBadOnes) {
  write_sheet(kDir);
  const std::string le = read_text(kDir + "/cloud_le.ply");
  write_text(kDir + "/truncated.ply", le.substr(0, le.size() - 5));
  auto scene_error = [&](const std::string& text) { return amflat::scene_error(text, kDir); };
  const Scene scene = parse_scene(scene_with("  point_cloud: {file: cloud_le.ply, resolution: 0.1}\n"
                                             "  octomap: {file: map.bt}\n"),
                                  kDir + "/scene.yaml");
  ASSERT_EQ(scene.world.maps.size(), 2u);
  EXPECT_EQ(scene.world.maps[0]->field, "world.octomap");
  EXPECT_EQ(scene.world.maps[1]->field, "world.point_cloud");
  EXPECT_EQ(scene.world.maps[1]->points_W.size(), 257u);
  EXPECT_EQ(scene.world.obstacles.size(), 7u);  // combined with the primitives
  EXPECT_EQ(scene_error(scene_with("  point_cloud: {file: cloud_le.ply, resolution: 0}\n")),
            "world.point_cloud.resolution: must be at least 0.001 m (got 0.000000)");
  EXPECT_EQ(scene_error(scene_with("  point_cloud: {file: truncated.ply, resolution: 0.1}\n")),
            "world.point_cloud.file: the point cloud '" + kDir +
                "/truncated.ply': truncated: 257 points declared, the data holds 256");
  EXPECT_EQ(scene_error(scene_with("  octomap: {file: missing.bt}\n")),
            "world.octomap.file: cannot read the OctoMap file '" + kDir + "/missing.bt' (No such file or directory)");
  EXPECT_EQ(scene_error(scene_with("  octomap: {file: magic.bt}\n")).rfind("world.octomap.file: the OctoMap file '", 0), 0u);
  EXPECT_EQ(scene_error(scene_with("  point_cloud: {file: cloud_le.ply}\n")).rfind("world.point_cloud.resolution:", 0), 0u);
}

TEST_F(PointClouds, CheckSceneExitsTwoOnABadMapFile) {
  std::string ascii = read_text(kDir + "/cloud_ascii.pcd");
  ascii.replace(ascii.find(' ', ascii.find("DATA ascii\n") + 11), 1, " nan ");
  write_text(kDir + "/nan.pcd", ascii);
  write_text(kDir + "/bad_map.yaml", scene_with("  point_cloud: {file: nan.pcd, resolution: 0.05}\n"));
  const testing::CommandResult r = testing::run_amflat("check-scene " + kDir + "/bad_map.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("world.point_cloud.file: the point cloud '" + kDir + "/nan.pcd': point 0 is not finite"),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace amflat
