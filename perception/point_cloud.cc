#include "perception/point_cloud.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace pomona {

Points BackProject(const RgbdFrame& frame, const std::vector<int>& pixels) {
  Points out;
  out.reserve(pixels.size());
  const int w = frame.depth.width;
  for (int i : pixels) {
    const float z = frame.depth.data[i];
    if (!(z > 0.0f)) continue;
    out.push_back(frame.X_WC * frame.intrinsics.Backproject(i % w, i / w, z));
  }
  return out;
}

std::vector<int> DepthConsistent(const RgbdFrame& frame, const std::vector<int>& pixels, int min_agreeing,
                                 double tolerance) {
  const int w = frame.depth.width, h = frame.depth.height;
  std::vector<bool> given(frame.depth.data.size(), false);
  for (int i : pixels) given[i] = true;
  std::vector<int> out;
  out.reserve(pixels.size());
  for (int i : pixels) {
    const float z = frame.depth.data[i];
    if (!(z > 0.0f)) continue;
    const int x = i % w, y = i / w;
    int agreeing = 0;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if ((dx == 0 && dy == 0) || nx < 0 || nx >= w || ny < 0 || ny >= h || !given[ny * w + nx]) continue;
        const float zn = frame.depth.data[ny * w + nx];
        agreeing += zn > 0.0f && std::abs(zn - z) <= tolerance * z;
      }
    }
    if (agreeing >= min_agreeing) out.push_back(i);
  }
  return out;
}

Points OutsideSpheres(const Points& points, const std::vector<Eigen::Vector3d>& centres,
                      const std::vector<double>& radii, double margin) {
  Points out;
  out.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    bool outside = true;
    for (size_t k = 0; k < centres.size() && outside; ++k) {
      const double r = radii[k] + margin;
      outside = (p - centres[k]).squaredNorm() > r * r;
    }
    if (outside) out.push_back(p);
  }
  return out;
}

Points Neighbourhood(const Points& points, const Eigen::Vector3d& centre, double radius) {
  Points out;
  const double r2 = radius * radius;
  for (const Eigen::Vector3d& p : points) {
    if ((p - centre).squaredNorm() <= r2) out.push_back(p);
  }
  return out;
}

namespace {

std::int64_t CellKey(int x, int y, int z) {
  return (static_cast<std::int64_t>(x & 0x1fffff) << 42) | (static_cast<std::int64_t>(y & 0x1fffff) << 21) |
         static_cast<std::int64_t>(z & 0x1fffff);
}

Eigen::Vector3i CellOf(const Eigen::Vector3d& p, double cell) {
  return {static_cast<int>(std::floor(p.x() / cell)), static_cast<int>(std::floor(p.y() / cell)),
          static_cast<int>(std::floor(p.z() / cell))};
}

}  // namespace

Points WithoutSparseOutliers(const Points& points, double cell, double fraction, int min_count) {
  // Every point of a cell has the same neighbourhood: it is counted once per cell.
  std::vector<Eigen::Vector3i> cells;  // the distinct cells
  std::vector<int> count;              // points in each
  std::vector<size_t> cell_of;         // each point's cell
  cell_of.reserve(points.size());
  std::unordered_map<std::int64_t, size_t> index;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3i c = CellOf(p, cell);
    const auto [it, fresh] = index.emplace(CellKey(c.x(), c.y(), c.z()), cells.size());
    if (fresh) cells.push_back(c), count.push_back(0);
    ++count[it->second];
    cell_of.push_back(it->second);
  }
  std::vector<int> around_cell(cells.size(), 0);
  for (size_t k = 0; k < cells.size(); ++k) {
    const Eigen::Vector3i& c = cells[k];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = index.find(CellKey(c.x() + dx, c.y() + dy, c.z() + dz));
          if (it != index.end()) around_cell[k] += count[it->second];
        }
  }
  std::vector<int> around(points.size());
  for (size_t i = 0; i < points.size(); ++i) around[i] = around_cell[cell_of[i]];
  if (around.empty()) return {};
  std::vector<int> sorted = around;
  const size_t q = sorted.size() * 3 / 4;  // a surface point while outliers are under 3/4
  std::nth_element(sorted.begin(), sorted.begin() + q, sorted.end());
  const double least = std::max(static_cast<double>(min_count), fraction * sorted[q]);
  Points out;
  out.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    if (around[i] >= least) out.push_back(points[i]);
  return out;
}

Points VoxelDownsample(const Points& points, double voxel) {
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
  };
  std::unordered_map<std::int64_t, size_t> index;
  std::vector<Cell> cells;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3i c = CellOf(p, voxel);
    auto [it, fresh] = index.emplace(CellKey(c.x(), c.y(), c.z()), cells.size());
    if (fresh) cells.emplace_back();
    cells[it->second].sum += p;
    ++cells[it->second].n;
  }
  Points out;
  out.reserve(cells.size());
  for (const Cell& c : cells) out.push_back(c.sum / c.n);
  return out;
}

bool SeenThrough(const RgbdFrame& f, const Eigen::Vector3d& c_W, double r) {
  const Eigen::Vector3d p = f.X_WC.inverse() * c_W;
  if (p.z() <= r) return false;
  const Eigen::Vector2d uv = f.intrinsics.Project(p);
  const double rad = 0.5 * f.intrinsics.fx * r / p.z();
  const int u0 = std::max(0, static_cast<int>(std::floor(uv.x() - rad)));
  const int u1 = std::min(f.depth.width - 1, static_cast<int>(std::ceil(uv.x() + rad)));
  const int v0 = std::max(0, static_cast<int>(std::floor(uv.y() - rad)));
  const int v1 = std::min(f.depth.height - 1, static_cast<int>(std::ceil(uv.y() + rad)));
  int beyond = 0, total = 0;
  for (int v = v0; v <= v1; ++v) {
    for (int u = u0; u <= u1; ++u) {
      const float z = f.depth.data[static_cast<size_t>(v) * f.depth.width + u];
      if (z <= 0.0f || std::hypot(u - uv.x(), v - uv.y()) > rad) continue;
      ++total;
      beyond += z > p.z() + r;
    }
  }
  return total > 0 && 2 * beyond > total;
}

}  // namespace pomona
