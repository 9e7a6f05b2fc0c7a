#include "occupancy_distance_field.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <mutex>
#include <stdexcept>

namespace amflat::detail {
namespace {

constexpr double kFar = 1e20;  // "no obstacle" in squared cells: finite, so differences stay numbers

// Scratch space of one line.
struct Line {
  std::vector<double> g, d, z;
  std::vector<long> v;
  std::vector<std::int32_t> source;
  explicit Line(long n)
      : g(static_cast<std::size_t>(n)), d(static_cast<std::size_t>(n)), z(static_cast<std::size_t>(n + 1)),
        v(static_cast<std::size_t>(n)), source(static_cast<std::size_t>(n)) {}
};

// The 1-D squared distance transform of f (n samples, stride apart) in place: the lower
// envelope of the parabolas (q - p)^2 + f(p); `nearest` follows, each sample taking the one of
// the sample whose parabola it lies on (the feature transform).
void transform_line(float* f, std::int32_t* nearest, long n, long stride, Line& line) {
  std::vector<double>& g = line.g;
  std::vector<double>& d = line.d;
  std::vector<double>& z = line.z;
  std::vector<long>& v = line.v;
  for (long q = 0; q < n; ++q) g[static_cast<std::size_t>(q)] = f[q * stride];
  for (long q = 0; q < n; ++q) line.source[static_cast<std::size_t>(q)] = nearest[q * stride];
  long k = 0;
  v[0] = 0;
  z[0] = -kFar;
  z[1] = kFar;
  for (long q = 1; q < n; ++q) {
    double s = 0.0;
    while (true) {
      const long p = v[static_cast<std::size_t>(k)];
      s = ((g[static_cast<std::size_t>(q)] + double(q) * q) - (g[static_cast<std::size_t>(p)] + double(p) * p)) / (2.0 * (q - p));
      if (s > z[static_cast<std::size_t>(k)] || k == 0) break;
      --k;
    }
    if (s <= z[static_cast<std::size_t>(k)]) s = z[static_cast<std::size_t>(k)];  // k == 0: replace
    ++k;
    v[static_cast<std::size_t>(k)] = q;
    z[static_cast<std::size_t>(k)] = s;
    z[static_cast<std::size_t>(k + 1)] = kFar;
  }
  k = 0;
  for (long q = 0; q < n; ++q) {
    while (z[static_cast<std::size_t>(k + 1)] < q) ++k;
    const long p = v[static_cast<std::size_t>(k)];
    d[static_cast<std::size_t>(q)] = double(q - p) * (q - p) + g[static_cast<std::size_t>(p)];
    nearest[q * stride] = line.source[static_cast<std::size_t>(p)];
  }
  for (long q = 0; q < n; ++q) f[q * stride] = static_cast<float>(std::min(d[static_cast<std::size_t>(q)], kFar));
}

}  // namespace

OccupancyDistanceField::OccupancyDistanceField(const OccupancyMap& map, double pad)
    : res_(map.resolution), voxels_min_W_(map.min_W), voxels_max_W_(map.max_W) {
  if (!(distance_field_cells(map) <= kMaxDistanceFieldCells))  // the scene loader refuses such maps
    throw std::logic_error("an occupancy map too large for its distance field");
  const long margin = static_cast<long>(std::ceil(pad / res_));
  Eigen::Vector3d lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = (std::floor(map.min_W[a] / res_ + 0.5) - margin) * res_;  // voxel faces lie on multiples of res
    hi[a] = (std::floor(map.max_W[a] / res_ + 0.5) + margin) * res_;
    size_[a] = std::max(1, static_cast<int>(std::lround((hi[a] - lo[a]) / res_)));
  }
  origin_W_ = lo;
  const long nx = size_.x(), ny = size_.y(), nz = size_.z();
  std::vector<float> f(static_cast<std::size_t>(nx * ny * nz), static_cast<float>(kFar));
  nearest_.assign(f.size(), -1);
  for (const OccupiedVoxel& voxel : map.voxels) {
    const long n = std::max(1L, std::lround(voxel.size / res_));
    Eigen::Vector3d corner = (voxel.centre_W - Eigen::Vector3d::Constant(0.5 * voxel.size) - origin_W_) / res_;
    const long i0 = std::lround(corner.x()), j0 = std::lround(corner.y()), k0 = std::lround(corner.z());
    for (long k = k0; k < k0 + n; ++k)
      for (long j = j0; j < j0 + n; ++j)
        for (long i = i0; i < i0 + n; ++i)
          if (i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz) {
            const long cell = (k * ny + j) * nx + i;
            f[static_cast<std::size_t>(cell)] = 0.0f;
            nearest_[static_cast<std::size_t>(cell)] = static_cast<std::int32_t>(cell);
          }
  }
  Line line(std::max({nx, ny, nz}));
  auto at = [&](long cell) { return std::make_pair(&f[static_cast<std::size_t>(cell)], &nearest_[static_cast<std::size_t>(cell)]); };
  for (long k = 0; k < nz; ++k)
    for (long j = 0; j < ny; ++j) {
      const auto [fp, np] = at((k * ny + j) * nx);
      transform_line(fp, np, nx, 1, line);
    }
  for (long k = 0; k < nz; ++k)
    for (long i = 0; i < nx; ++i) {
      const auto [fp, np] = at(k * ny * nx + i);
      transform_line(fp, np, ny, nx, line);
    }
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i) {
      const auto [fp, np] = at(j * nx + i);
      transform_line(fp, np, nz, nx * ny, line);
    }
  for (float& cell : f) cell = cell >= 0.5f * static_cast<float>(kFar) ? static_cast<float>(kFar) : static_cast<float>(std::sqrt(double(cell)) * res_);
  distance_ = std::move(f);
}

std::optional<Eigen::Vector3d> OccupancyDistanceField::nearest_voxel(const Eigen::Vector3d& p_W) const {
  if (!p_W.allFinite()) return std::nullopt;  // a cast of NaN to an index is undefined
  Eigen::Vector3d cell = ((p_W - origin_W_) / res_).cwiseMax(0.0);
  cell = cell.cwiseMin((size_.cast<double>() - Eigen::Vector3d::Constant(0.5)));  // outside: the nearest edge cell
  const long i = static_cast<long>(cell.x()), j = static_cast<long>(cell.y()), k = static_cast<long>(cell.z());
  const std::int32_t source = nearest_[static_cast<std::size_t>((k * size_.y() + j) * size_.x() + i)];
  if (source < 0) return std::nullopt;
  const long si = source % size_.x(), sj = (source / size_.x()) % size_.y(), sk = source / (size_.x() * size_.y());
  return origin_W_ + (Eigen::Vector3d(double(si), double(sj), double(sk)) + Eigen::Vector3d::Constant(0.5)) * res_;
}

double OccupancyDistanceField::lower_bound(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d cell = (p_W - origin_W_) / res_;
  const Eigen::Vector3d outside = (voxels_min_W_ - p_W).cwiseMax(p_W - voxels_max_W_).cwiseMax(0.0);
  const double box = outside.norm();
  if (!(cell.minCoeff() >= 0.0) || !(cell.x() < size_.x() && cell.y() < size_.y() && cell.z() < size_.z())) return box;
  const long i = static_cast<long>(cell.x()), j = static_cast<long>(cell.y()), k = static_cast<long>(cell.z());
  const double e = distance_[static_cast<std::size_t>((k * size_.y() + j) * size_.x() + i)];
  const Eigen::Vector3d centre = origin_W_ + (Eigen::Vector3d(double(i), double(j), double(k)) + Eigen::Vector3d::Constant(0.5)) * res_;
  return std::max({box, e - (p_W - centre).norm() - 0.5 * std::sqrt(3.0) * res_, 0.0});
}

std::shared_ptr<const OccupancyDistanceField> distance_field(const std::shared_ptr<const OccupancyMap>& map) {
  // Kept while its map lives (checkers come and go: planning builds one per thread and stage).
  static std::mutex mutex;
  static std::vector<std::pair<std::weak_ptr<const OccupancyMap>, std::shared_ptr<const OccupancyDistanceField>>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  cache.erase(std::remove_if(cache.begin(), cache.end(), [](const auto& e) { return e.first.expired(); }), cache.end());
  for (const auto& [owner, field] : cache)
    if (owner.lock() == map) return field;
  // 1 m of padding: beyond it the bounding box bounds the distance well enough for skipping.
  cache.emplace_back(map, std::make_shared<const OccupancyDistanceField>(*map, kDistanceFieldPad));
  return cache.back().second;
}

}  // namespace amflat::detail
