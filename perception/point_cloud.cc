#include "perception/point_cloud.h"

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

Points Neighbourhood(const Points& points, const Eigen::Vector3d& centre, double radius) {
  Points out;
  const double r2 = radius * radius;
  for (const Eigen::Vector3d& p : points) {
    if ((p - centre).squaredNorm() <= r2) out.push_back(p);
  }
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
    const auto k = [&](int i) { return static_cast<std::int64_t>(std::floor(p[i] / voxel)) & 0x1fffff; };
    const std::int64_t key = (k(0) << 42) | (k(1) << 21) | k(2);
    auto [it, fresh] = index.emplace(key, cells.size());
    if (fresh) cells.emplace_back();
    cells[it->second].sum += p;
    ++cells[it->second].n;
  }
  Points out;
  out.reserve(cells.size());
  for (const Cell& c : cells) out.push_back(c.sum / c.n);
  return out;
}

}  // namespace pomona
