#include "amflat/collision/collision_checker.hpp"
#include "amflat/collision/separation_sweep.hpp"
#include "convex_gjk.hpp"
#include "fcl_requests.hpp"

#include "amflat/model/kinematics.hpp"
#include "amflat/model/rotation.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include "amflat/collision/triangle_mesh.hpp"
#include "occupancy_box_tree.hpp"
#include "occupancy_distance_field.hpp"
#include "occupancy_object.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace amflat {
namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

constexpr double kPointLink = 1e-9;  // m: shorter links are spheres
constexpr double kCoreRadius = 1e-6;  // m: a part's core, a capsule this thin

// A mesh as a bounding-volume hierarchy of its triangles (oriented boxes and swept spheres).
Geometry make_mesh(const TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> triangles;
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(mesh.vertices.size()));
  model->addSubModel(mesh.vertices, triangles);
  model->endModel();
  model->computeLocalAABB();
  return model;
}
Geometry make_mesh(const Shape& s) { return make_mesh(load_triangle_mesh(s.mesh_file, s.mesh_scale)); }

Geometry make_geometry(const Shape& s) {
  switch (s.type) {
    case Shape::Type::Mesh: return make_mesh(s);
    case Shape::Type::Box: return std::make_shared<fcl::Boxd>(s.box_size.x(), s.box_size.y(), s.box_size.z());
    case Shape::Type::Sphere: return std::make_shared<fcl::Sphered>(s.radius);
    case Shape::Type::Cylinder: return std::make_shared<fcl::Cylinderd>(s.radius, s.length);
    case Shape::Type::Capsule: return std::make_shared<fcl::Capsuled>(s.radius, s.length);
  }
  return nullptr;
}

// A rotation taking z to the unit vector u (any one: capsules are symmetric about their axis).
Eigen::Matrix3d rotation_z_to(const Eigen::Vector3d& u) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u).toRotationMatrix();
}

// Penetration depth (EPA) for overlapping pairs, at FCL's default tolerance (tighter ones
// trip an assertion of Debian's libfcl inside EPA).
fcl::DistanceRequestd penetration_request() {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.enable_signed_distance = true;
  request.gjk_solver_type = fcl::GST_LIBCCD;  // GST_INDEP aborts on overlapping signed distance
  return request;
}

using collision_detail::separation_request;

// Meshes and occupancy maps: FCL gives no penetration depth.
bool surface_like(const fcl::CollisionObjectd* o) {
  return o->getObjectType() == fcl::OT_BVH || o->getObjectType() == fcl::OT_OCTREE;
}

// Whether FCL's distance(a, b) gives b's nearest point first: an octree's always comes first,
// a mesh's before a primitive shape's (FCL turns a shape-mesh query around); a robot mesh
// against a mesh obstacle keeps the order.
bool points_reversed(const fcl::CollisionObjectd* a, const fcl::CollisionObjectd* b) {
  return b->getObjectType() == fcl::OT_OCTREE || (b->getObjectType() == fcl::OT_BVH && a->getObjectType() == fcl::OT_GEOM);
}

// A cylinder, box or capsule as convex_gjk.hpp sees it, from the map search's reading of the
// object (one reading of FCL's geometry); none for other objects.
std::optional<detail::ConvexPrimitive> convex_primitive(const fcl::CollisionObjectd& o) {
  if (o.getObjectType() != fcl::OT_GEOM) return std::nullopt;
  const detail::MapShape m = detail::map_shape(o);
  detail::ConvexPrimitive p;
  p.centre = m.centre;
  p.rotation = m.rotation;
  switch (m.kind) {
    case detail::MapShape::Kind::Cylinder: p.kind = detail::ConvexPrimitive::Kind::Cylinder; break;
    case detail::MapShape::Kind::Box:
      p.kind = detail::ConvexPrimitive::Kind::Box;
      p.half_extents = m.half_extents;
      return p;
    case detail::MapShape::Kind::Swept:  // a sphere (FCL's closed forms) or a capsule
      if (o.collisionGeometry()->getNodeType() != fcl::GEOM_CAPSULE) return std::nullopt;
      p.kind = detail::ConvexPrimitive::Kind::Capsule;
      break;
    case detail::MapShape::Kind::Other: return std::nullopt;
  }
  p.radius = m.radius;
  p.half_length = m.half_length;
  return p;
}

// The separation of disjoint cylinder, box and capsule pairs that FCL would give to libccd's
// GJK (4-6 times slower, and at distance_tolerance 1e-10 still up to 5e-8 m high in tests):
// GJK on exact support maps, certified within 1e-9 m (convex_gjk.hpp); false for other pairs
// (capsule-capsule: FCL's closed form) and for what it cannot certify (near contact), which
// FCL measures as before.
bool convex_pair_separation(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b, fcl::DistanceResultd& result) {
  const std::optional<detail::ConvexPrimitive> pa = convex_primitive(a);
  if (!pa) return false;
  const std::optional<detail::ConvexPrimitive> pb = convex_primitive(b);
  if (!pb || (pa->kind == detail::ConvexPrimitive::Kind::Capsule && pb->kind == detail::ConvexPrimitive::Kind::Capsule)) return false;
  detail::ConvexSeparation s;
  if (!detail::convex_separation(*pa, *pb, 1e-10, 1e-9, s)) return false;
  result.min_distance = s.distance;
  result.nearest_points[0] = s.point_a;
  result.nearest_points[1] = s.point_b;
  return true;
}

bool overlapping(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b) {
  if (const detail::OccupancyBoxTree* map = detail::map_tree(*b)) return map->overlaps(detail::map_shape(*a));
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  return fcl::collide(a, b, request, result) > 0;
}

}  // namespace

RobotConfiguration hover_configuration(const Eigen::Vector3d& p_WB, double yaw, const Eigen::VectorXd& q) {
  RobotConfiguration x;
  x.p_WB = p_WB;
  x.R_WB = rotation_from_rpy(Eigen::Vector3d(0.0, 0.0, yaw));
  x.q = q;
  return x;
}

std::vector<LinkCapsule> link_capsules(const Model& model, const RobotConfiguration& x) {
  ArmFrames<double> frames;
  arm_frames<double>(model, x.q, frames);
  std::vector<LinkCapsule> capsules(model.dof());
  for (int i = 1; i <= model.dof(); ++i) {
    capsules[i - 1].a_W = x.p_WB + x.R_WB * frames.p_B_i[i - 1];
    capsules[i - 1].b_W = x.p_WB + x.R_WB * frames.p_B_i[i];
    capsules[i - 1].radius = model.joints[i - 1].capsule_radius;
  }
  return capsules;
}

Eigen::Vector3d tool_point(const Model& model, const RobotConfiguration& x) {
  if (model.dof() == 0) throw std::invalid_argument("tool_point: the robot has no arm");
  ArmFrames<double> frames;
  arm_frames<double>(model, x.q, frames);
  const int k = model.dof();
  return x.p_WB + x.R_WB * (frames.p_B_i[k] + frames.R_B_i[k] * model.payload_offset_k);
}

LinkSpheres link_spheres(double length, double capsule_radius) {
  LinkSpheres out;
  if (!(length > kPointLink)) {
    out.radius = capsule_radius;
    return out;
  }
  // A capsule point lies within rho of its axis and within half a spacing h of a centre along
  // it: within sqrt(rho^2 + (h/2)^2) of that centre.
  const double rho = capsule_radius, outer = rho + kSphereOvershoot;
  const int intervals = std::max(1, static_cast<int>(std::ceil(length / (2.0 * std::sqrt(outer * outer - rho * rho)))));
  out.count = intervals + 1;
  out.radius = std::hypot(rho, 0.5 * length / intervals);
  return out;
}

namespace {

// The grid of cells over a box of half extents h whose circumscribed spheres reach least far
// beyond their cells (|e| - min e, e a cell's half extents), at most kMaxShapeSpheres cells;
// a cylinder (disc) is cut along z only, its cross-section covered by discs of its radius.
struct Grid {
  Eigen::Vector3i n = Eigen::Vector3i::Ones();
  double overshoot = std::numeric_limits<double>::infinity();
};
Grid best_grid(const Eigen::Vector3d& h, bool disc) {
  Grid best;
  const int most = kMaxShapeSpheres;
  for (int nx = 1; nx <= (disc ? 1 : most); ++nx)
    for (int ny = 1; nx * ny <= (disc ? 1 : most); ++ny)
      for (int nz = 1; nx * ny * nz <= most; ++nz) {
        const Eigen::Vector3d e = h.cwiseQuotient(Eigen::Vector3d(nx, ny, nz));
        const double radius = disc ? std::hypot(h.x(), e.z()) : e.norm();
        const double over = radius - (disc ? std::min(h.x(), e.z()) : e.minCoeff());
        if (over < best.overshoot - 1e-15) best = {Eigen::Vector3i(nx, ny, nz), over};
      }
  return best;
}

}  // namespace

std::vector<CoveringSphere> shape_spheres(const Shape& shape, const TriangleMesh* mesh, double* overshoot) {
  std::vector<CoveringSphere> out;
  double over = 0.0;
  Eigen::Vector3d lo, hi;
  switch (shape.type) {
    case Shape::Type::Sphere: out.push_back({Eigen::Vector3d::Zero(), shape.radius}); break;
    case Shape::Type::Capsule: {
      const LinkSpheres layout = link_spheres(shape.length, shape.radius);
      for (int j = 0; j < layout.count; ++j) {
        const double f = layout.count > 1 ? static_cast<double>(j) / (layout.count - 1) : 0.5;
        out.push_back({Eigen::Vector3d(0.0, 0.0, (f - 0.5) * shape.length), layout.radius});
      }
      over = layout.radius - shape.radius;
      break;
    }
    case Shape::Type::Box:
    case Shape::Type::Cylinder:
    case Shape::Type::Mesh: {
      const bool disc = shape.type == Shape::Type::Cylinder;
      if (shape.type == Shape::Type::Mesh) {
        if (!mesh || mesh->vertices.empty()) throw std::invalid_argument("shape_spheres: a mesh shape needs its mesh");
        lo = hi = mesh->vertices[0];
        for (const Eigen::Vector3d& v : mesh->vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
      } else {
        hi = disc ? Eigen::Vector3d(shape.radius, shape.radius, 0.5 * shape.length) : 0.5 * shape.box_size;
        lo = -hi;
      }
      const Eigen::Vector3d h = 0.5 * (hi - lo);
      const Grid grid = best_grid(h, disc);
      double mesh_over = 0.0;
      const Eigen::Vector3d cell = (hi - lo).cwiseQuotient(grid.n.cast<double>());
      const double radius = disc ? std::hypot(shape.radius, 0.5 * cell.z()) : 0.5 * cell.norm();
      for (int i = 0; i < grid.n.x(); ++i)
        for (int j = 0; j < grid.n.y(); ++j)
          for (int l = 0; l < grid.n.z(); ++l) {
            // Neighbours share their faces exactly (no sliver left between them).
            const Eigen::Vector3i index(i, j, l);
            Eigen::Vector3d c_lo, c_hi;
            for (int a = 0; a < 3; ++a) {
              c_lo[a] = index[a] == 0 ? lo[a] : lo[a] + cell[a] * index[a];
              c_hi[a] = index[a] + 1 == grid.n[a] ? hi[a] : lo[a] + cell[a] * (index[a] + 1);
            }
            if (shape.type != Shape::Type::Mesh) {
              out.push_back({0.5 * (c_lo + c_hi), radius});
              continue;
            }
            // The mesh is a surface: only the cells a triangle's box meets, each cut down to the
            // boxes of the triangles it meets (the surface inside the cell lies in them).
            Eigen::Vector3d b_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), b_hi = -b_lo;
            for (const auto& t : mesh->triangles) {
              const Eigen::Vector3d &a = mesh->vertices[t[0]], &b = mesh->vertices[t[1]], &c = mesh->vertices[t[2]];
              const Eigen::Vector3d t_lo = a.cwiseMin(b).cwiseMin(c).cwiseMax(c_lo), t_hi = a.cwiseMax(b).cwiseMax(c).cwiseMin(c_hi);
              if (!(t_lo.array() <= t_hi.array()).all()) continue;
              b_lo = b_lo.cwiseMin(t_lo);
              b_hi = b_hi.cwiseMax(t_hi);
            }
            if (!(b_lo.array() <= b_hi.array()).all()) continue;
            const Eigen::Vector3d e = 0.5 * (b_hi - b_lo);
            out.push_back({0.5 * (b_lo + b_hi), e.norm()});
            mesh_over = std::max(mesh_over, e.norm() - e.minCoeff());
          }
      over = shape.type == Shape::Type::Mesh ? mesh_over : grid.overshoot;
      break;
    }
  }
  if (overshoot) *overshoot = over;
  return out;
}

double robot_reach(const Scene& scene, const Model& model) {
  const Shape& b = scene.robot.base.collision;
  const double base_extent = b.type == Shape::Type::Box ? 0.5 * b.box_size.norm()
                             : b.type == Shape::Type::Sphere ? b.radius
                                                             : std::hypot(b.radius, 0.5 * b.length + b.radius);
  double arm = 0.0, radius = 0.0;
  for (const ArmJoint& joint : model.joints) {
    arm += link_length(joint);
    radius = std::max(radius, joint.capsule_radius);
  }
  return std::max(base_extent, model.p_B0.norm() + arm + radius);
}

double displacement_bound(const RobotConfiguration& a, const RobotConfiguration& b, double reach) {
  return (b.p_WB - a.p_WB).norm() + reach * ((b.R_WB - a.R_WB).norm() + (b.q - a.q).lpNorm<1>());
}

double self_displacement_bound(const RobotConfiguration& a, const RobotConfiguration& b, double reach) {
  return 2.0 * reach * (b.q - a.q).lpNorm<1>();
}

std::string part_name(int part) { return part == 0 ? "base" : "link " + std::to_string(part); }

std::string describe(const ClosestPair& pair, const Scene& scene) {
  std::ostringstream s;
  s << part_name(pair.robot_part) << " and ";
  const std::size_t primitives = scene.world.obstacles.size();
  if (pair.obstacle >= static_cast<int>(primitives) &&
      pair.obstacle < static_cast<int>(primitives + scene.world.maps.size())) {
    const OccupancyMap& map = *scene.world.maps[static_cast<std::size_t>(pair.obstacle) - primitives];
    s << "the occupied voxels of " << map.field << " ('" << map.file << "')";
  } else if (pair.obstacle >= 0) {
    const Obstacle& o = scene.world.obstacles[pair.obstacle];
    s << "obstacle " << pair.obstacle << " (" << to_string(o.shape.type) << " at (" << o.placement.xyz.x() << ", "
      << o.placement.xyz.y() << ", " << o.placement.xyz.z() << "))";
  } else {
    s << part_name(pair.other_part);
  }
  return s.str();
}

struct CollisionChecker::Impl {
  Model model;
  CollisionOptions options;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles;
  fcl::DynamicAABBTreeCollisionManagerd world;
  // The robot's objects: part p's are parts[part_begin[p]..part_begin[p + 1]). A part without
  // real shapes has one, the base's shape or a link's capsule (a sphere for a point link).
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> parts;
  std::vector<std::size_t> part_begin;
  std::vector<std::shared_ptr<fcl::Capsuled>> link_shapes;  // [i - 1]: link i's capsule (null: real shapes)
  // Each part's real shapes (URDF), [p]: empty for a capsule link or a single-shape base. The
  // geometry is constant and shared by copies; X_PS is the shape's pose in the part's frame.
  struct RealShape {
    Geometry geometry;
    fcl::Transform3d X_PS = fcl::Transform3d::Identity();
  };
  std::vector<std::vector<RealShape>> real_shapes;
  std::vector<std::vector<CoveringSphere>> real_spheres;  // [i - 1]: link i's, in frame i (empty: its capsule's)
  double real_base_reach = 0.0;  // the farthest a real base shape gets from B's origin
  std::vector<fcl::Transform3d> placed_frames;  // [p]: part p's frame in W at the last place()
  // Each part's core (the base origin, a link's axis) as a thin capsule, and how far the part
  // reaches beyond it: the part lies within its core grown by that much.
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> cores;
  std::vector<std::shared_ptr<fcl::Capsuled>> core_shapes;
  std::vector<double> core_reach;
  // Each link's covering spheres ([i - 1] for link i).
  std::vector<LinkSpheres> sphere_layout;
  std::vector<std::vector<std::unique_ptr<fcl::CollisionObjectd>>> spheres;
  std::vector<LinkCapsule> placed_capsules;  // the links at the last place()
  bool spheres_placed = false;
  std::vector<int> ids;  // user data: part or obstacle index, kept at stable addresses
  std::vector<std::pair<int, int>> self_pairs;
  // The occupancy maps are obstacles[map_begin..]: outside the broad phase (its octree
  // traversal hands callbacks temporary boxes, not the map's object), so each query that uses
  // the broad phase visits them itself.
  std::size_t map_begin = 0;
  std::vector<int> map_ids;
  std::vector<std::shared_ptr<const detail::OccupancyDistanceField>> map_fields;  // [j]: obstacles[map_begin + j]
  std::vector<std::shared_ptr<const detail::OccupancyBoxTree>> map_trees;  // [j]: its exact search

  Shape base_shape;  // the base's collision shape, in B

  Impl(const Scene& scene, const CollisionOptions& o)
      : model(make_model(scene)), options(o), base_shape(model.base_collision) {
    load_obstacles(scene);
    load_real_shapes();
    build_robot();
  }
  // A copy: the other's obstacle geometries (meshes, octrees, distance fields) shared, the
  // collision objects and the robot's own, since queries move them. (FCL hands out an
  // object's geometry as const only; no query changes it, and it was made non-const here.)
  static Geometry shared_geometry(const fcl::CollisionObjectd& o) {
    return std::const_pointer_cast<fcl::CollisionGeometryd>(o.collisionGeometry());
  }
  Impl(const Impl& other)
      : model(other.model),
        options(other.options),
        real_shapes(other.real_shapes),
        real_spheres(other.real_spheres),
        real_base_reach(other.real_base_reach),
        base_shape(other.base_shape) {
    // FCL's CollisionObject constructor recomputes its geometry's local AABB (a write into
    // the shared geometry): copies are made one at a time.
    static std::mutex copying;
    const std::lock_guard<std::mutex> lock(copying);
    const std::size_t n = other.map_begin;
    ids.resize(n + model.dof() + 1);
    for (std::size_t i = 0; i < other.obstacles.size(); ++i) {
      const fcl::CollisionObjectd& o = *other.obstacles[i];
      obstacles.push_back(std::make_unique<fcl::CollisionObjectd>(shared_geometry(o), o.getTransform()));
      obstacles.back()->computeAABB();
      if (i < n) {
        ids[i] = static_cast<int>(i);
        obstacles.back()->setUserData(&ids[i]);
        world.registerObject(obstacles.back().get());
      }
    }
    world.setup();
    map_begin = n;
    map_ids = other.map_ids;
    for (std::size_t j = 0; j < map_ids.size(); ++j) obstacles[n + j]->setUserData(&map_ids[j]);
    map_fields = other.map_fields;
    map_trees = other.map_trees;
    build_robot();
  }

  void load_obstacles(const Scene& scene) {
    const int k = model.dof(), n = static_cast<int>(scene.world.obstacles.size());
    ids.resize(n + k + 1);
    for (int i = 0; i < n; ++i) {
      const Obstacle& ob = scene.world.obstacles[i];
      fcl::Transform3d X = fcl::Transform3d::Identity();
      X.linear() = rotation_from_rpy(ob.placement.rpy);
      X.translation() = ob.placement.xyz;
      Geometry geometry;
      try {
        geometry = make_geometry(ob.shape);
      } catch (const std::exception& e) {  // a mesh file that does not read as a mesh
        throw std::runtime_error(scene.source + ": world.obstacles[" + std::to_string(i) + "].file: " + e.what());
      }
      obstacles.push_back(std::make_unique<fcl::CollisionObjectd>(geometry, X));
      ids[i] = i;
      obstacles.back()->setUserData(&ids[i]);
      obstacles.back()->computeAABB();
      world.registerObject(obstacles.back().get());
    }
    world.setup();
    map_begin = obstacles.size();
    map_ids.resize(scene.world.maps.size());
    for (std::size_t j = 0; j < scene.world.maps.size(); ++j) {
      map_ids[j] = n + static_cast<int>(j);
      map_fields.push_back(detail::distance_field(scene.world.maps[j]));
      map_trees.push_back(detail::box_tree(scene.world.maps[j]));
      obstacles.push_back(detail::make_occupancy_object(*scene.world.maps[j], map_trees.back()));
      obstacles.back()->setUserData(&map_ids[j]);
    }
  }

  // The real shapes' geometry (meshes loaded once, here), their links' covering spheres and
  // the base shapes' reach, from the model's constant description.
  void load_real_shapes() {
    const int k = model.dof();
    real_shapes.assign(static_cast<std::size_t>(k + 1), {});
    real_spheres.assign(static_cast<std::size_t>(k), {});
    for (int p = 0; p <= k; ++p) {
      const std::vector<PartShape>& shapes = p == 0 ? model.base_shapes : model.joints[static_cast<std::size_t>(p - 1)].shapes;
      for (const PartShape& s : shapes) {
        RealShape real;
        real.X_PS.linear() = s.R;
        real.X_PS.translation() = s.p;
        std::optional<TriangleMesh> mesh;
        try {
          if (s.shape.type == Shape::Type::Mesh) mesh = load_triangle_mesh(s.shape.mesh_file, s.shape.mesh_scale);
        } catch (const std::exception& e) {  // read when the scene was, gone since
          throw std::runtime_error(s.name + ": " + e.what());
        }
        real.geometry = mesh ? make_mesh(*mesh) : make_geometry(s.shape);
        if (p == 0) {
          // Its farthest point from B's origin: a mesh's vertex, the other shapes' bounding-box
          // corner (a sphere's centre grown by its radius).
          double extent = 0.0;
          if (mesh)
            for (const Eigen::Vector3d& v : mesh->vertices) extent = std::max(extent, (s.R * v + s.p).norm());
          else if (s.shape.type == Shape::Type::Sphere)
            extent = s.p.norm() + s.shape.radius;
          else {
            const Eigen::Vector3d h = s.shape.type == Shape::Type::Box
                                          ? Eigen::Vector3d(0.5 * s.shape.box_size)
                                          : Eigen::Vector3d(s.shape.radius, s.shape.radius, 0.5 * s.shape.length);
            for (int c = 0; c < 8; ++c)
              extent = std::max(extent, (s.R * Eigen::Vector3d(c & 1 ? h.x() : -h.x(), c & 2 ? h.y() : -h.y(),
                                                                 c & 4 ? h.z() : -h.z()) + s.p).norm());
          }
          real_base_reach = std::max(real_base_reach, extent);
        } else {
          for (const CoveringSphere& c : shape_spheres(s.shape, mesh ? &*mesh : nullptr))
            real_spheres[static_cast<std::size_t>(p - 1)].push_back({s.R * c.centre + s.p, c.radius});
        }
        real_shapes[static_cast<std::size_t>(p)].push_back(std::move(real));
      }
    }
  }

  // The robot's parts, cores and covering spheres, and the self pairs (after the obstacles:
  // ids[map_begin..] are the parts').
  void build_robot() {
    const int k = model.dof();
    const auto n = static_cast<int>(map_begin);
    part_begin.assign(1, 0);
    for (int p = 0; p <= k; ++p) {
      const std::vector<RealShape>& real = real_shapes[static_cast<std::size_t>(p)];
      for (const RealShape& shape : real) parts.push_back(std::make_unique<fcl::CollisionObjectd>(shape.geometry));
      if (p == 0 && real.empty()) parts.push_back(std::make_unique<fcl::CollisionObjectd>(make_geometry(base_shape)));
      if (p > 0) {
        link_shapes.push_back(real.empty() ? std::make_shared<fcl::Capsuled>(model.joints[p - 1].capsule_radius, 0.0) : nullptr);
        if (real.empty()) parts.push_back(std::make_unique<fcl::CollisionObjectd>(link_shapes.back()));
      }
      part_begin.push_back(parts.size());
    }
    for (int p = 0; p <= k; ++p) {
      ids[n + p] = p;
      for (std::size_t o = part_begin[p]; o < part_begin[p + 1]; ++o) parts[o]->setUserData(&ids[n + p]);
      core_shapes.push_back(std::make_shared<fcl::Capsuled>(kCoreRadius, 0.0));
      cores.push_back(std::make_unique<fcl::CollisionObjectd>(core_shapes.back()));
    }
    placed_frames.assign(static_cast<std::size_t>(k + 1), fcl::Transform3d::Identity());
    // The base's core: its centre grown by its circumradius. A flat core (the mid-plane of a
    // box or cylinder base) is tighter, but its closest points are not unique next to a face or
    // an edge parallel to it (a level base beside an upright post), and Ipopt stalls there.
    const Shape& b = base_shape;
    const Geometry base_core = std::make_shared<fcl::Capsuled>(kCoreRadius, 0.0);
    core_reach.push_back((!real_shapes[0].empty()         ? real_base_reach
                          : b.type == Shape::Type::Box     ? 0.5 * b.box_size.norm()
                          : b.type == Shape::Type::Sphere  ? b.radius
                          : b.type == Shape::Type::Capsule ? 0.5 * b.length + b.radius
                                                           : std::hypot(b.radius, 0.5 * b.length)) -
                         kCoreRadius);
    cores[0] = std::make_unique<fcl::CollisionObjectd>(base_core);
    // Beyond the core's own surface (a link's core is a capsule kCoreRadius thick).
    for (int i = 1; i <= k; ++i) core_reach.push_back(model.joints[i - 1].capsule_radius - kCoreRadius);
    for (int i = 1; i <= k; ++i) {
      const ArmJoint& joint = model.joints[i - 1];
      sphere_layout.push_back(link_spheres(link_length(joint), joint.capsule_radius));
      spheres.emplace_back();
      // Each sphere is held as its centre (a ball kCoreRadius thick); its separation is the
      // centre's less its radius, which goes on smoothly below zero while the centre is clear
      // (an optimizer's iterate may dip a sphere into an obstacle; a ball's own separation
      // would stop there with no value).
      const auto shape = std::make_shared<fcl::Sphered>(kCoreRadius);
      for (int j = 0; j < sphere_count(i); ++j) {
        spheres.back().push_back(std::make_unique<fcl::CollisionObjectd>(shape));
        spheres.back().back()->setUserData(&ids[n + i]);
      }
    }
    // Parts meet at a joint when only zero-length links lie between them (a spherical
    // wrist, a link with a = d = 0): such pairs always touch and are not checked.
    auto zero_length = [&](int link) {
      return link_length(model.joints[link - 1]) <= kPointLink;
    };
    if (options.self_collision)
      for (int a = 0; a <= k; ++a)
        for (int other = a + 2; other <= k; ++other) {
          bool adjacent = true;
          for (int j = a + 1; j < other; ++j) adjacent = adjacent && zero_length(j);
          if (!adjacent) self_pairs.push_back({a, other});
        }
  }

  // A lower bound on the separation of robot object `robot` (part `part`, or its covering sphere)
  // from obstacle i, from the map's distance field; -infinity for a primitive obstacle (no bound).
  // The exact query can be skipped where the bound already clears a threshold.
  double map_lower_bound(std::size_t i, int part, int sphere) const {
    if (i < map_begin) return -std::numeric_limits<double>::infinity();
    const detail::OccupancyDistanceField& field = *map_fields[i - map_begin];
    if (part == 0) return field.lower_bound(cores[0]->getTranslation()) - (core_reach[0] + kCoreRadius);
    const LinkCapsule& c = placed_capsules[static_cast<std::size_t>(part - 1)];
    const std::vector<CoveringSphere>& real = real_spheres[static_cast<std::size_t>(part - 1)];
    if (sphere >= 0 && !real.empty()) {
      const CoveringSphere& s = real.at(static_cast<std::size_t>(sphere));
      return field.lower_bound(placed_frames[static_cast<std::size_t>(part)] * s.centre) - s.radius;
    }
    if (sphere >= 0) {
      const int count = sphere_layout[static_cast<std::size_t>(part - 1)].count;
      const double f = count > 1 ? static_cast<double>(sphere) / (count - 1) : 0.0;
      return field.lower_bound((1.0 - f) * c.a_W + f * c.b_W) - sphere_layout[static_cast<std::size_t>(part - 1)].radius;
    }
    // Axis samples at most `step` apart: every axis point is within step / 2 of one.
    const double length = (c.b_W - c.a_W).norm(), step = 0.05;
    const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
    double least = std::numeric_limits<double>::infinity();
    for (int s = 0; s <= n; ++s) least = std::min(least, field.lower_bound(c.a_W + (c.b_W - c.a_W) * (double(s) / n)));
    return least - 0.5 * length / n - c.radius;
  }

  // The robot's parts as (lower bound on the separation from map i, part), nearest first.
  std::vector<std::pair<double, std::size_t>> parts_by_map_bound(std::size_t i) const {
    std::vector<std::pair<double, std::size_t>> order;
    for (std::size_t p = 0; p < parts.size(); ++p) order.emplace_back(map_lower_bound(i, part_of(parts[p].get()), -1), p);
    std::sort(order.begin(), order.end());
    return order;
  }

  int part_of(const fcl::CollisionObjectd* o) const { return *static_cast<const int*>(o->getUserData()); }

  // Part p's real shapes placed with its frame at X_WP.
  void place_real(std::size_t p, const fcl::Transform3d& X_WP) {
    placed_frames[p] = X_WP;
    const std::vector<RealShape>& real = real_shapes[p];
    for (std::size_t j = 0; j < real.size(); ++j) {
      fcl::CollisionObjectd& o = *parts[part_begin[p] + j];
      o.setTransform(X_WP * real[j].X_PS);
      o.computeAABB();
    }
  }

  // Moves the robot's objects to x; a link's capsule is rebuilt with its current length.
  void place(const RobotConfiguration& x) {
    fcl::Transform3d X = fcl::Transform3d::Identity();
    X.linear() = x.R_WB;
    X.translation() = x.p_WB;
    if (real_shapes[0].empty()) {
      parts[0]->setTransform(X);
      parts[0]->computeAABB();
    } else {
      place_real(0, X);
    }
    cores[0]->setTransform(X);
    cores[0]->computeAABB();
    std::vector<LinkCapsule> capsules = link_capsules(model, x);
    if (std::any_of(link_shapes.begin(), link_shapes.end(), [](const auto& c) { return !c; })) {
      ArmFrames<double> frames;
      arm_frames<double>(model, x.q, frames);
      for (std::size_t i = 0; i < capsules.size(); ++i) {
        if (link_shapes[i]) continue;
        fcl::Transform3d X_Bi = fcl::Transform3d::Identity();
        X_Bi.linear() = frames.R_B_i[i + 1];
        X_Bi.translation() = frames.p_B_i[i + 1];
        place_real(i + 1, X * X_Bi);
      }
    }
    for (std::size_t i = 0; i < capsules.size(); ++i) {
      const Eigen::Vector3d axis = capsules[i].b_W - capsules[i].a_W;
      const double length = axis.norm();
      fcl::Transform3d L = fcl::Transform3d::Identity();
      L.linear() = length > kPointLink ? rotation_z_to(axis / length) : Eigen::Matrix3d::Identity();
      L.translation() = 0.5 * (capsules[i].a_W + capsules[i].b_W);
      if (link_shapes[i]) {
        link_shapes[i]->lz = length;
        link_shapes[i]->computeLocalAABB();
        parts[part_begin[i + 1]]->setTransform(L);
        parts[part_begin[i + 1]]->computeAABB();
      }
      core_shapes[i + 1]->lz = length;
      core_shapes[i + 1]->computeLocalAABB();
      cores[i + 1]->setTransform(L);
      cores[i + 1]->computeAABB();
    }
    placed_capsules = std::move(capsules);
    spheres_placed = false;
  }

  // The covering spheres at the last place(): only the clearance queries use them, so the
  // planner's validity checks do not pay for them.
  void place_spheres() {
    if (spheres_placed) return;
    for (std::size_t i = 0; i < placed_capsules.size(); ++i) {
      if (!real_spheres[i].empty()) {
        for (std::size_t j = 0; j < real_spheres[i].size(); ++j) {
          fcl::Transform3d S = fcl::Transform3d::Identity();
          S.translation() = placed_frames[i + 1] * real_spheres[i][j].centre;
          spheres[i][j]->setTransform(S);
          spheres[i][j]->computeAABB();
        }
        continue;
      }
      const int count = sphere_layout[i].count;
      for (int j = 0; j < count; ++j) {
        const double f = count > 1 ? static_cast<double>(j) / (count - 1) : 0.0;
        fcl::Transform3d S = fcl::Transform3d::Identity();
        S.translation() = (1.0 - f) * placed_capsules[i].a_W + f * placed_capsules[i].b_W;
        spheres[i][static_cast<std::size_t>(j)]->setTransform(S);
        spheres[i][static_cast<std::size_t>(j)]->computeAABB();
      }
    }
    spheres_placed = true;
  }

  int sphere_count(int link) const {
    const auto i = static_cast<std::size_t>(link - 1);
    return real_spheres.at(i).empty() ? sphere_layout.at(i).count : static_cast<int>(real_spheres[i].size());
  }

  // A covering sphere's radius beyond its centre ball.
  double sphere_reach(int link, int sphere) const {
    const auto i = static_cast<std::size_t>(link - 1);
    return (real_spheres.at(i).empty() ? sphere_layout.at(i).radius : real_spheres[i].at(static_cast<std::size_t>(sphere)).radius) -
           kCoreRadius;
  }

  // The objects standing for a part (its shapes), a core or a covering sphere (see
  // PartObstaclePair), each with how far the part reaches beyond it. The core of a link with
  // real shapes is its covering spheres' centres, each grown by its radius: they hold the link
  // as its bounding capsule does, and much more tightly (a core row must be met where the
  // shapes pass, inside a slot the capsule could not enter).
  std::vector<std::pair<fcl::CollisionObjectd*, double>> robot_objects(int part, bool core, int sphere) {
    std::vector<std::pair<fcl::CollisionObjectd*, double>> out;
    if (core && part > 0 && !real_spheres.at(static_cast<std::size_t>(part - 1)).empty()) {
      place_spheres();
      for (int j = 0; j < sphere_count(part); ++j)
        out.emplace_back(spheres[static_cast<std::size_t>(part - 1)][static_cast<std::size_t>(j)].get(), sphere_reach(part, j));
      return out;
    }
    if (core || sphere >= 0) {
      out.emplace_back(robot_object(part, core, sphere),
                       core ? core_reach.at(static_cast<std::size_t>(part)) : sphere_reach(part, sphere));
      return out;
    }
    for (std::size_t o = part_begin.at(static_cast<std::size_t>(part)); o < part_begin[static_cast<std::size_t>(part) + 1]; ++o)
      out.emplace_back(parts[o].get(), 0.0);
    return out;
  }

  fcl::CollisionObjectd* robot_object(int part, bool core, int sphere) {
    if (sphere >= 0) {
      if (part < 1) throw std::out_of_range("only links have covering spheres");
      place_spheres();
      return spheres.at(static_cast<std::size_t>(part - 1)).at(static_cast<std::size_t>(sphere)).get();
    }
    return core ? cores.at(static_cast<std::size_t>(part)).get() : parts.at(part_begin.at(static_cast<std::size_t>(part))).get();
  }

  // Map j (obstacles[map_begin + j]) if b is one.
  std::optional<std::size_t> map_of(const fcl::CollisionObjectd* b) const {
    if (b->getObjectType() != fcl::OT_OCTREE) return std::nullopt;
    const auto index = static_cast<std::size_t>(part_of(b));
    if (index < map_begin || index >= obstacles.size()) return std::nullopt;
    return index - map_begin;
  }

  // Robot object a and map j by the map's own exact search (not FCL's octree traversal: slow,
  // and with the quirks of fcl#504, #639), below cap.
  detail::MapNearest map_nearest(const fcl::CollisionObjectd* a, std::size_t j, double cap, bool points) const {
    return map_trees[j]->nearest(detail::map_shape(*a), cap, points);
  }

  // The separation of robot object a from obstacle b (FCL's, or convex_pair_separation's),
  // nearest points robot first. With a cap, a map's separation is only measured below it (cap
  // itself when not below).
  void separation(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, const fcl::DistanceRequestd& request,
                  fcl::DistanceResultd& result, double cap = std::numeric_limits<double>::infinity()) const {
    if (const auto j = map_of(b)) {
      const detail::MapNearest near = map_nearest(a, *j, cap, request.enable_nearest_points);
      result.min_distance = near.found ? near.distance : cap;
      result.nearest_points[0] = near.point_part_W;
      result.nearest_points[1] = near.point_map_W;
      return;
    }
    if (convex_pair_separation(*a, *b, result)) return;
    fcl::distance(a, b, request, result);
    if (points_reversed(a, b)) std::swap(result.nearest_points[0], result.nearest_points[1]);
    // FCL's sphere-triangle distance (fcl/narrowphase/detail/primitive_shape_algorithm/
    // sphere_triangle-inl.h) gives each nearest point in its own object's frame, where GJK
    // (every other shape against a mesh) gives W: moved to W here, for a robot mesh against a
    // ball and for a ball (the links' covering spheres among them) against a mesh obstacle.
    auto ball = [](const fcl::CollisionObjectd* o) {
      return o->getObjectType() == fcl::OT_GEOM && o->collisionGeometry()->getNodeType() == fcl::GEOM_SPHERE;
    };
    const bool mesh_ball = (a->getObjectType() == fcl::OT_BVH && ball(b)) || (ball(a) && b->getObjectType() == fcl::OT_BVH);
    if (request.enable_nearest_points && mesh_ball) {
      result.nearest_points[0] = a->getTransform() * result.nearest_points[0];
      result.nearest_points[1] = b->getTransform() * result.nearest_points[1];
    }
  }

  // A convex pair that GJK's certificate (separating planes) shows disjoint: its separation
  // and nearest points, robot first. Most pairs measured are disjoint, and for them FCL's
  // overlap test before the distance costs as much again; false: measure the pair as before.
  bool certified_separation(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, fcl::DistanceResultd& result) const {
    return !map_of(b) && convex_pair_separation(*a, *b, result) && result.min_distance > 0.0;
  }

  // Signed distance: the exact separation of disjoint pairs, the penetration depth of
  // overlapping ones (against a mesh FCL has no depth: contact is reported as 0).
  // With a cap, a map's separation is only measured below it (see separation()).
  double signed_distance(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, ClosestPair* out,
                         double cap = std::numeric_limits<double>::infinity()) const {
    fcl::DistanceResultd result;
    if (map_of(b)) {  // one search: an overlap is distance 0 (no depth), as against a mesh
      separation(a, b, separation_request(out != nullptr), result, cap);
    } else if (certified_separation(a, b, result)) {
    } else if (overlapping(a, b)) {
      fcl::distance(a, b, penetration_request(), result);
      // No depth against a mesh, and none from EPA for shapes that merely touch (FCL's
      // sentinel -1): contact, reported as 0.
      if (surface_like(a) || surface_like(b) || !(result.min_distance <= 0.0) || result.min_distance == -1.0)
        result.min_distance = 0.0;
    } else {
      separation(a, b, separation_request(out != nullptr), result, cap);
      if (result.min_distance < 0.0) result.min_distance = 0.0;  // GJK meets what collide called touching
    }
    if (out) put_measure(result, *out);
    return result.min_distance;
  }

  // A distance result's distance and nearest points (robot first) into out, found; its parts
  // are the caller's.
  static void put_measure(const fcl::DistanceResultd& result, ClosestPair& out) {
    out.distance = result.min_distance;
    out.point_robot_W = result.nearest_points[0];
    out.point_other_W = result.nearest_points[1];
    out.found = true;
  }

  // Separation of a pair, or -1 when they overlap (no penetration depth: cheap and safe
  // where only validity matters).
  double separation_or_overlap(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b,
                               double cap = std::numeric_limits<double>::infinity()) const {
    if (const auto j = map_of(b)) {
      const detail::MapNearest near = map_nearest(a, *j, cap, false);
      return near.overlap ? -1.0 : near.found ? near.distance : cap;
    }
    fcl::DistanceResultd result;
    if (certified_separation(a, b, result)) return result.min_distance;
    if (overlapping(a, b)) return -1.0;
    separation(a, b, separation_request(false), result, cap);
    return std::max(result.min_distance, 0.0);  // touching, to the tolerance
  }

  struct ClosestData {  // for the broad-phase distance callback
    const Impl* impl = nullptr;
    fcl::CollisionObjectd* robot = nullptr;
    ClosestPair best;
  };

  // Calls f(object of part a, object of part b) for each pair of their shapes.
  template <class F>
  void each_shape_pair(int a, int b, F&& f) const {
    for (std::size_t i = part_begin[a]; i < part_begin[a + 1]; ++i)
      for (std::size_t j = part_begin[b]; j < part_begin[b + 1]; ++j)
        if (!f(parts[i].get(), parts[j].get())) return;
  }

  bool self_clear() const {
    for (const auto& [a, b] : self_pairs) {
      bool clear = true;
      each_shape_pair(a, b, [&](fcl::CollisionObjectd* u, fcl::CollisionObjectd* v) {
        clear = !(options.self_margin > 0.0 ? separation_or_overlap(u, v) < options.self_margin : overlapping(u, v));
        return clear;
      });
      if (!clear) return false;
    }
    return true;
  }
};

namespace {

struct CollideData {
  bool hit = false;
};

bool collide_callback(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* data) {
  auto* d = static_cast<CollideData*>(data);
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  if (fcl::collide(a, b, request, result) > 0) d->hit = true;
  return d->hit;  // stop at the first contact
}

}  // namespace

CollisionChecker::CollisionChecker(const Scene& scene, const CollisionOptions& options)
    : impl_(std::make_unique<Impl>(scene, options)) {}
CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(const CollisionChecker& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

const Model& CollisionChecker::model() const { return impl_->model; }
int CollisionChecker::obstacle_count() const { return static_cast<int>(impl_->obstacles.size()); }

bool CollisionChecker::in_collision(const RobotConfiguration& x) {
  impl_->place(x);
  for (auto& part : impl_->parts) {
    CollideData data;
    impl_->world.collide(part.get(), &data, collide_callback);
    if (data.hit) return true;
    for (std::size_t j = impl_->map_begin; j < impl_->obstacles.size(); ++j)
      if (overlapping(part.get(), impl_->obstacles[j].get())) return true;
  }
  return !impl_->self_clear();
}

bool CollisionChecker::clear_by(const RobotConfiguration& x, double clearance) {
  impl_->place(x);
  // Only obstacles whose boxes come within the clearance of a part's box need a distance:
  // the part's box grown by the clearance finds them (much cheaper than the broad phase's
  // nearest-distance search, which computes distances until it has the minimum).
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(std::max(clearance, 0.0));
  for (auto& part : impl_->parts) {
    fcl::AABBd box = part->getAABB();
    box.expand(grow);
    const int index = impl_->part_of(part.get());
    for (std::size_t i = 0; i < impl_->obstacles.size(); ++i) {
      fcl::CollisionObjectd* obstacle = impl_->obstacles[i].get();
      if (!box.overlap(obstacle->getAABB())) continue;
      if (impl_->map_lower_bound(i, index, -1) >= clearance) continue;  // clear of the map by its distance field
      double d = impl_->separation_or_overlap(part.get(), obstacle);
      // A negative clearance allows that much penetration: measure the depth only then.
      if (d < 0.0 && clearance < 0.0) d = impl_->signed_distance(part.get(), obstacle, nullptr);
      if (d < clearance) return false;
    }
  }
  return impl_->self_clear();
}

ClosestPair CollisionChecker::closest_obstacle(const RobotConfiguration& x) {
  impl_->place(x);
  ClosestPair best;
  best.distance = std::numeric_limits<double>::infinity();
  for (auto& part : impl_->parts) {
    Impl::ClosestData data;
    data.impl = impl_.get();
    data.robot = part.get();
    data.best.distance = std::numeric_limits<double>::infinity();
    impl_->world.distance(part.get(), &data, [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw,
                                                double& dist) {
      auto* d = static_cast<Impl::ClosestData*>(raw);
      // The manager passes the query object and a registered one, in either order.
      fcl::CollisionObjectd* robot = a == d->robot ? a : b;
      fcl::CollisionObjectd* obstacle = a == d->robot ? b : a;
      ClosestPair pair;
      d->impl->signed_distance(robot, obstacle, &pair);
      if (pair.distance < d->best.distance) {
        pair.robot_part = d->impl->part_of(robot);
        pair.obstacle = d->impl->part_of(obstacle);
        d->best = pair;
      }
      // The bound prunes boxes farther than it; kept above 0 so that every overlapping
      // obstacle (box distance 0) is still measured and the deepest one found.
      dist = std::min(dist, std::max(pair.distance, 1e-12));
      return false;
    });
    if (data.best.found && data.best.distance < best.distance) best = data.best;
  }
  // The maps as in obstacle_separation: parts by their bounds, each capped by the best so far
  // (a capped query that finds nothing below the cap returns the cap and is not taken).
  for (std::size_t j = impl_->map_begin; j < impl_->obstacles.size(); ++j) {
    for (const auto& [bound, p] : impl_->parts_by_map_bound(j)) {
      if (bound >= best.distance) break;
      ClosestPair pair;
      impl_->signed_distance(impl_->parts[p].get(), impl_->obstacles[j].get(), &pair, best.distance);
      if (pair.distance < best.distance) {
        pair.robot_part = impl_->part_of(impl_->parts[p].get());
        pair.obstacle = static_cast<int>(j);
        best = pair;
      }
    }
  }
  if (!best.found) best.distance = std::numeric_limits<double>::infinity();
  return best;
}

std::vector<PartObstaclePair> CollisionChecker::self_pairs() const {
  std::vector<PartObstaclePair> out;
  for (const auto& [a, b] : impl_->self_pairs) out.push_back({a, -1, false, b});
  return out;
}

int CollisionChecker::sphere_count(int link) const { return impl_->sphere_count(link); }

double CollisionChecker::max_part_displacement(const RobotConfiguration& a, const RobotConfiguration& b) const {
  const Model& model = impl_->model;
  // The rotation angle from |Ra - Rb|_F = 2 sqrt(2) sin(angle / 2), well conditioned near 0.
  const double base_angle = 2.0 * std::asin(std::min(1.0, (a.R_WB - b.R_WB).norm() / (2.0 * std::sqrt(2.0))));
  const auto reach = [&](int part) { return impl_->core_reach[static_cast<std::size_t>(part)] + kCoreRadius; };
  double most = (a.p_WB - b.p_WB).norm() + reach(0) * base_angle;
  if (model.dof() == 0) return most;
  const std::vector<LinkCapsule> from = link_capsules(model, a), to = link_capsules(model, b);
  double angle = base_angle;
  for (int i = 1; i <= model.dof(); ++i) {
    angle += std::abs(b.q[i - 1] - a.q[i - 1]);
    const LinkCapsule &c0 = from[static_cast<std::size_t>(i - 1)], &c1 = to[static_cast<std::size_t>(i - 1)];
    most = std::max(most, std::max((c1.a_W - c0.a_W).norm(), (c1.b_W - c0.b_W).norm()) + reach(i) * angle);
  }
  return most;
}

std::vector<int> CollisionChecker::obstacles_near(const RobotConfiguration& x, int part, double radius, int sphere) {
  impl_->place(x);
  std::vector<fcl::CollisionObjectd*> robot;
  for (const auto& [o, reach] : impl_->robot_objects(part, false, sphere)) robot.push_back(o);
  fcl::AABBd box = robot[0]->getAABB();
  for (fcl::CollisionObjectd* o : robot) box += o->getAABB();
  box.expand(Eigen::Vector3d::Constant(std::max(radius, 0.0) + (sphere >= 0 ? impl_->sphere_reach(part, sphere) : 0.0)));
  std::vector<std::pair<double, int>> near;
  for (std::size_t i = 0; i < impl_->obstacles.size(); ++i) {
    fcl::CollisionObjectd* obstacle = impl_->obstacles[i].get();
    if (!box.overlap(obstacle->getAABB())) continue;
    if (impl_->map_lower_bound(i, part, sphere) >= radius) continue;  // far from the map by its distance field
    double d = std::numeric_limits<double>::infinity();
    for (fcl::CollisionObjectd* o : robot) d = std::min(d, std::max(0.0, impl_->separation_or_overlap(o, obstacle)));
    if (sphere >= 0) d = std::max(0.0, d - impl_->sphere_reach(part, sphere));
    if (d < radius) near.emplace_back(d, static_cast<int>(i));
  }
  std::sort(near.begin(), near.end());
  std::vector<int> out;
  for (const auto& [d, i] : near) out.push_back(i);
  return out;
}

bool CollisionChecker::pair_separations(const RobotConfiguration& x, const std::vector<PartObstaclePair>& pairs,
                                        std::vector<ClosestPair>& out) {
  impl_->place(x);
  out.resize(pairs.size());
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const PartObstaclePair& query = pairs[i];
    // A part of several shapes (or a core of several spheres): the nearest of them, less its
    // reach (the others' distances are no smaller).
    const auto robot = impl_->robot_objects(query.part, query.core, query.sphere);
    const auto other = query.obstacle >= 0
                           ? std::vector<std::pair<fcl::CollisionObjectd*, double>>{{impl_->obstacles.at(static_cast<std::size_t>(query.obstacle)).get(), 0.0}}
                           : impl_->robot_objects(query.other_part, false, -1);
    ClosestPair& pair = out[i];
    bool first = true;
    for (const auto& [a, reach] : robot)
      for (const auto& [b, unused] : other) {
        ClosestPair candidate;
        fcl::DistanceResultd certified;
        if (impl_->certified_separation(a, b, certified)) {
          Impl::put_measure(certified, candidate);
        } else {
          if (overlapping(a, b)) return false;
          impl_->signed_distance(a, b, &candidate);
        }
        candidate.distance -= reach;
        if (first || candidate.distance < pair.distance) pair = candidate;
        first = false;
      }
    pair.other_part = query.obstacle >= 0 ? -1 : query.other_part;
    pair.robot_part = query.part;
    pair.obstacle = query.obstacle;
  }
  return true;
}

ClosestPair CollisionChecker::first_contact(const RobotConfiguration& x) {
  impl_->place(x);
  struct Data {
    const Impl* impl;
    fcl::CollisionObjectd* robot = nullptr;
    ClosestPair pair;
  } data{impl_.get(), nullptr, ClosestPair{}};
  for (auto& part : impl_->parts) {
    data.robot = part.get();
    impl_->world.collide(part.get(), &data, [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw) {
      auto* d = static_cast<Data*>(raw);
      if (!overlapping(a, b)) return false;
      fcl::CollisionObjectd* robot = a == d->robot ? a : b;
      d->pair.found = true;
      d->pair.distance = 0.0;
      d->pair.robot_part = d->impl->part_of(robot);
      d->pair.obstacle = d->impl->part_of(robot == a ? b : a);
      return true;
    });
    for (std::size_t j = impl_->map_begin; j < impl_->obstacles.size() && !data.pair.found; ++j) {
      if (!overlapping(part.get(), impl_->obstacles[j].get())) continue;
      data.pair.found = true;
      data.pair.robot_part = impl_->part_of(part.get());
      data.pair.obstacle = static_cast<int>(j);
    }
    if (data.pair.found) break;
  }
  return data.pair;
}

double CollisionChecker::obstacle_separation(const RobotConfiguration& x) {
  impl_->place(x);
  struct Data {
    const Impl* impl;
    double best = std::numeric_limits<double>::infinity();
  } data{impl_.get()};
  for (auto& part : impl_->parts) {
    impl_->world.distance(part.get(), &data, [](fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* raw,
                                                double& dist) {
      auto* d = static_cast<Data*>(raw);
      d->best = std::min(d->best, d->impl->separation_or_overlap(a, b));
      dist = std::min(dist, std::max(d->best, 1e-12));
      return d->best < 0.0;  // an overlap ends the search
    });
    if (data.best < 0.0) break;
  }
  // A map only matters below the best so far. Its parts go in the order of their bounds from
  // the map's distance field, each measured with the best so far as the cap and skipped once
  // the bound reaches it: the near parts make the far ones' queries short or unneeded (the
  // octree query's cost grows with the separation).
  for (std::size_t j = impl_->map_begin; j < impl_->obstacles.size() && data.best >= 0.0; ++j) {
    for (const auto& [bound, p] : impl_->parts_by_map_bound(j)) {
      if (bound >= data.best) break;
      data.best = std::min(data.best, impl_->separation_or_overlap(impl_->parts[p].get(), impl_->obstacles[j].get(), data.best));
      if (data.best < 0.0) break;
    }
  }
  return data.best;
}

double CollisionChecker::self_separation(const RobotConfiguration& x) {
  impl_->place(x);
  double d = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : impl_->self_pairs) {
    impl_->each_shape_pair(a, b, [&](fcl::CollisionObjectd* u, fcl::CollisionObjectd* v) {
      d = std::min(d, impl_->separation_or_overlap(u, v));
      return d >= 0.0;
    });
    if (d < 0.0) break;
  }
  return d;
}

ClosestPair CollisionChecker::closest_self(const RobotConfiguration& x) {
  impl_->place(x);
  ClosestPair best;
  best.distance = std::numeric_limits<double>::infinity();
  for (const auto& [a, b] : impl_->self_pairs) {
    impl_->each_shape_pair(a, b, [&](fcl::CollisionObjectd* u, fcl::CollisionObjectd* v) {
      ClosestPair pair;
      impl_->signed_distance(u, v, &pair);
      if (pair.distance < best.distance) {
        pair.robot_part = a;
        pair.other_part = b;
        pair.obstacle = -1;
        best = pair;
      }
      return true;
    });
  }
  return best;
}

}  // namespace amflat
