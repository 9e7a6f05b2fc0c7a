// amflat-scan SCENE.yaml OUT.{ply,xyz,bt} [--density N] [--noise SIGMA] [--holes N]
//             [--hole-radius R] [--resolution R] [--seed S]
//
// A synthetic scan of a primitive scene: points uniform on the surfaces of its box, sphere,
// cylinder and capsule obstacles (N per m^2, default 400), each moved along a random direction
// by Gaussian noise (SIGMA m, default 0.005), with N holes (default 20) of radius R (default
// 0.15 m) cut out where a sensor saw nothing. Same seed, same points. Writes a binary PLY, an
// XYZ file, or the points voxelized at --resolution (default 0.05) as an OctoMap .bt file.
// Mesh obstacles are skipped (no surface sampler for them).
#include "amflat/model/rotation.hpp"
#include "amflat/scene/occupancy_map.hpp"
#include "amflat/scene/scene_loader.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace {

using amflat::Shape;
using Eigen::Vector3d;

struct Options {
  double density = 400.0, noise = 0.005, hole_radius = 0.15, resolution = 0.05;
  int holes = 20;
  unsigned seed = 1;
};

// Points of one shape in its own frame (z the axis of cylinders and capsules).
class Sampler {
 public:
  Sampler(std::mt19937& rng, double density) : rng_(rng), density_(density) {}

  void shape(const Shape& s, std::vector<Vector3d>& out) {
    if (s.type == Shape::Type::Box) box(s.box_size, out);
    if (s.type == Shape::Type::Sphere) sphere(s.radius, 0.0, out), sphere(s.radius, 0.0, out, false);
    if (s.type == Shape::Type::Cylinder) {
      tube(s.radius, s.length, out);
      disc(s.radius, 0.5 * s.length, out), disc(s.radius, -0.5 * s.length, out);
    }
    if (s.type == Shape::Type::Capsule) {
      tube(s.radius, s.length, out);
      sphere(s.radius, 0.5 * s.length, out), sphere(s.radius, -0.5 * s.length, out, false);
    }
  }

 private:
  double u(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  // A count with mean area * density (the fractional part drawn): no bias for small faces.
  int count(double area) {
    const double mean = area * density_;
    return static_cast<int>(mean) + (u(0.0, 1.0) < mean - std::floor(mean) ? 1 : 0);
  }
  void box(const Vector3d& size, std::vector<Vector3d>& out) {
    for (int axis = 0; axis < 3; ++axis) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      for (const double side : {-0.5, 0.5}) {
        const int n = count(size[a] * size[b]);
        for (int i = 0; i < n; ++i) {
          Vector3d p;
          p[axis] = side * size[axis];
          p[a] = u(-0.5, 0.5) * size[a];
          p[b] = u(-0.5, 0.5) * size[b];
          out.push_back(p);
        }
      }
    }
  }
  // A hemisphere (upper: z >= z0) of radius r centred at (0, 0, z0).
  void sphere(double r, double z0, std::vector<Vector3d>& out, bool upper = true) {
    const int n = count(2.0 * M_PI * r * r);
    for (int i = 0; i < n; ++i) {
      const double z = u(0.0, 1.0), phi = u(0.0, 2.0 * M_PI), rho = std::sqrt(1.0 - z * z);
      out.emplace_back(r * rho * std::cos(phi), r * rho * std::sin(phi), z0 + (upper ? r : -r) * z);
    }
  }
  void tube(double r, double length, std::vector<Vector3d>& out) {
    const int n = count(2.0 * M_PI * r * length);
    for (int i = 0; i < n; ++i) {
      const double phi = u(0.0, 2.0 * M_PI);
      out.emplace_back(r * std::cos(phi), r * std::sin(phi), u(-0.5, 0.5) * length);
    }
  }
  void disc(double r, double z, std::vector<Vector3d>& out) {
    const int n = count(M_PI * r * r);
    for (int i = 0; i < n; ++i) {
      const double rho = r * std::sqrt(u(0.0, 1.0)), phi = u(0.0, 2.0 * M_PI);
      out.emplace_back(rho * std::cos(phi), rho * std::sin(phi), z);
    }
  }
  std::mt19937& rng_;
  double density_;
};

std::vector<Vector3d> scan(const amflat::Scene& scene, const Options& o) {
  std::mt19937 rng(o.seed);
  Sampler sampler(rng, o.density);
  std::vector<Vector3d> surface;
  for (const amflat::Obstacle& ob : scene.world.obstacles) {
    std::vector<Vector3d> local;
    sampler.shape(ob.shape, local);
    const Eigen::Matrix3d R_WO = amflat::rotation_from_rpy(ob.placement.rpy);
    for (const Vector3d& p_O : local) surface.push_back(ob.placement.xyz + R_WO * p_O);
  }
  // Holes centred on surface points, so that they fall where there is something to miss.
  std::vector<Vector3d> holes;
  for (int i = 0; i < o.holes && !surface.empty(); ++i)
    holes.push_back(surface[std::uniform_int_distribution<std::size_t>(0, surface.size() - 1)(rng)]);
  // Isotropic: sigma / sqrt(3) per axis, sigma the rms displacement.
  std::normal_distribution<double> noise(0.0, o.noise > 0.0 ? o.noise / std::sqrt(3.0) : 1.0);
  std::vector<Vector3d> out;
  for (const Vector3d& p : surface) {
    bool seen = true;
    for (const Vector3d& h : holes) seen = seen && (p - h).norm() > o.hole_radius;
    Vector3d moved = p;
    if (o.noise > 0.0) moved += Vector3d(noise(rng), noise(rng), noise(rng));
    if (seen) out.push_back(moved);
  }
  return out;
}

void write_points(const std::vector<Vector3d>& points, const std::string& file) {
  std::ofstream out(file, std::ios::binary);
  const bool ply = file.size() > 4 && file.compare(file.size() - 4, 4, ".ply") == 0;
  if (ply) {
    out << "ply\nformat binary_little_endian 1.0\ncomment amflat-scan\nelement vertex " << points.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    for (const Vector3d& p : points) {
      const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
      out.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
    }
  } else {
    char line[96];
    for (const Vector3d& p : points) {
      std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", p.x(), p.y(), p.z());
      out << line;
    }
  }
  if (!out) throw std::runtime_error("cannot write " + file);
}

double number(const char* text, const char* option) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v) || v < 0.0)
    throw std::invalid_argument(std::string(option) + ": expected a number >= 0, got '" + text + "'");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: amflat-scan SCENE.yaml OUT.{ply,xyz,bt} [--density N] [--noise SIGMA] [--holes N] "
                 "[--hole-radius R] [--resolution R] [--seed S]\n";
    return 2;
  }
  try {
    Options o;
    for (int i = 3; i + 1 < argc; i += 2) {
      const std::string option = argv[i];
      const double v = number(argv[i + 1], argv[i]);
      if (option == "--density") o.density = v;
      else if (option == "--noise") o.noise = v;
      else if (option == "--holes") o.holes = static_cast<int>(v);
      else if (option == "--hole-radius") o.hole_radius = v;
      else if (option == "--resolution") o.resolution = v;
      else if (option == "--seed") o.seed = static_cast<unsigned>(v);
      else throw std::invalid_argument("unknown option " + option);
    }
    if ((argc - 3) % 2 != 0) throw std::invalid_argument(std::string("no value after ") + argv[argc - 1]);
    const amflat::Scene scene = amflat::load_scene_file(argv[1]);
    const std::vector<Vector3d> points = scan(scene, o);
    const std::string out = argv[2];
    if (out.size() > 3 && out.compare(out.size() - 3, 3, ".bt") == 0)
      amflat::write_octomap_binary(amflat::voxelize_points(points, o.resolution), out);
    else
      write_points(points, out);
    std::cout << points.size() << " points from " << scene.world.obstacles.size() << " obstacles -> " << out << "\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
