#include "occupancy_distance_field.hpp"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

namespace amflat::detail {
namespace {

constexpr double kFar = 1e20;  // "no obstacle" in squared cells: finite, so differences stay numbers

// Scratch space of one line.
struct Line {
  std::vector<double> g, z, d;
  std::vector<long> v;
  std::vector<int> envelope;
  explicit Line(long n)
      : g(static_cast<std::size_t>(n)), z(static_cast<std::size_t>(n + 1)), d(static_cast<std::size_t>(n)),
        v(static_cast<std::size_t>(n)), envelope(static_cast<std::size_t>(n)) {}
};

// The 1-D squared distance transform of f (n samples, stride apart) in place: the lower
// envelope of the parabolas (q - p)^2 + f(p). Samples with no obstacle yet
// (kFar) have no parabola (one can never be below a finite one): a line of them is left as it
// is, and the envelope costs the finite samples only (few in a room's padding or a terrain).
void transform_line(float* f, long n, long stride, Line& line) {
  const float far = static_cast<float>(kFar);
  int m = 0;
  for (long q = 0; q < n; ++q) {
    const float value = f[q * stride];
    if (!(value < 0.5f * far)) continue;
    const auto i = static_cast<std::size_t>(m++);
    line.v[i] = q;
    line.g[i] = value;
  }
  if (m == 0) return;
  double* const g = line.g.data();
  double* const z = line.z.data();
  const long* const v = line.v.data();
  int* const envelope = line.envelope.data();
  int k = 0;
  envelope[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int i = 1; i < m; ++i) {
    const double q = static_cast<double>(v[i]), fq = g[i] + q * q;
    double s = 0.0;
    while (true) {
      const int j = envelope[k];
      const double p = static_cast<double>(v[j]);
      s = (fq - (g[j] + p * p)) / (2.0 * (q - p));
      if (s > z[k]) break;
      --k;  // z[0] is -infinity: k stays >= 0
    }
    ++k;
    envelope[k] = i;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (long q = 0; q < n; ++q) {
    while (z[k + 1] < static_cast<double>(q)) ++k;
    const int j = envelope[k];
    const double dq = static_cast<double>(q - v[j]);
    f[q * stride] = static_cast<float>(std::min(dq * dq + g[j], kFar));
  }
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
  for (const OccupiedVoxel& voxel : map.voxels) {
    const long n = std::max(1L, std::lround(voxel.size / res_));
    Eigen::Vector3d corner = (voxel.centre_W - Eigen::Vector3d::Constant(0.5 * voxel.size) - origin_W_) / res_;
    const long i0 = std::lround(corner.x()), j0 = std::lround(corner.y()), k0 = std::lround(corner.z());
    for (long k = k0; k < k0 + n; ++k)
      for (long j = j0; j < j0 + n; ++j)
        for (long i = i0; i < i0 + n; ++i)
          if (i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz) f[static_cast<std::size_t>((k * ny + j) * nx + i)] = 0.0f;
  }
  Line line(std::max({nx, ny, nz}));
  for (long k = 0; k < nz; ++k)
    for (long j = 0; j < ny; ++j) transform_line(&f[static_cast<std::size_t>((k * ny + j) * nx)], nx, 1, line);
  for (long k = 0; k < nz; ++k)
    for (long i = 0; i < nx; ++i) transform_line(&f[static_cast<std::size_t>(k * ny * nx + i)], ny, nx, line);
  for (long j = 0; j < ny; ++j)
    for (long i = 0; i < nx; ++i) transform_line(&f[static_cast<std::size_t>(j * nx + i)], nz, nx * ny, line);
  for (float& cell : f) cell = cell >= 0.5f * static_cast<float>(kFar) ? static_cast<float>(kFar) : static_cast<float>(std::sqrt(double(cell)) * res_);
  distance_ = std::move(f);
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
