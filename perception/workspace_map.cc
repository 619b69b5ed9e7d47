#include "perception/workspace_map.h"

#include <cmath>
#include <octomap/OcTree.h>
#include <sstream>
#include <unordered_map>

#include "common/atomic_file.h"

namespace pomona {
namespace {

std::uint64_t Pack(const octomap::OcTreeKey& k) {
  return static_cast<std::uint64_t>(k[0]) << 32 | static_cast<std::uint64_t>(k[1]) << 16 | k[2];
}

}  // namespace

WorkspaceMap::WorkspaceMap(double resolution, double max_range_m, int min_points, int line_points)
    : resolution_(resolution),
      max_range_(max_range_m),
      min_points_(min_points),
      line_points_(line_points),
      tree_(std::make_unique<octomap::OcTree>(resolution)) {}

WorkspaceMap::~WorkspaceMap() = default;

void WorkspaceMap::Insert(const Points& points_W, const Eigen::Vector3d& origin_W) {
  const octomap::point3d origin(origin_W.x(), origin_W.y(), origin_W.z());
  std::unordered_map<octomap::OcTreeKey, int, octomap::OcTreeKey::KeyHash> count;
  for (const Eigen::Vector3d& p : points_W) ++count[tree_->coordToKey(p.x(), p.y(), p.z())];
  // The points in the 3 x 3 x 3 leaves round k.
  auto block = [&](const octomap::OcTreeKey& k) {
    int n = 0;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = count.find(octomap::OcTreeKey(k[0] + dx, k[1] + dy, k[2] + dz));
          if (it != count.end()) n += it->second;
        }
      }
    }
    return n;
  };
  octomap::Pointcloud hits;
  octomap::KeySet free;
  for (const Eigen::Vector3d& p : points_W) {
    const octomap::point3d end(p.x(), p.y(), p.z());
    const octomap::OcTreeKey key = tree_->coordToKey(end);
    if (count[key] >= min_points_) {
      hits.push_back(end);
      thin_.erase(Pack(key));
    } else if (line_points_ > 0 && block(key) >= line_points_) {
      hits.push_back(end);
      thin_.insert(Pack(key));
    } else if ((end - origin).norm() <= max_range_) {
      // Too few points to be an obstacle: only the free space in front of it.
      octomap::KeyRay ray;
      if (tree_->computeRayKeys(origin, end, ray)) free.insert(ray.begin(), ray.end());
    }
  }
  tree_->insertPointCloud(hits, origin, max_range_, /*lazy_eval=*/false, /*discretize=*/true);
  for (const octomap::OcTreeKey& k : free) {
    const octomap::OcTreeNode* n = tree_->search(k);
    if (!n || !tree_->isNodeOccupied(n)) tree_->updateNode(k, false);
  }
}

void WorkspaceMap::ClearSphere(const Eigen::Vector3d& c, double radius) {
  const double r = radius + 0.5 * resolution_;
  for (double x = -r; x <= r; x += resolution_) {
    for (double y = -r; y <= r; y += resolution_) {
      for (double z = -r; z <= r; z += resolution_) {
        if (x * x + y * y + z * z > r * r) continue;
        const octomap::point3d p(c.x() + x, c.y() + y, c.z() + z);
        if (tree_->search(p)) tree_->setNodeValue(p, tree_->getClampingThresMinLog());
      }
    }
  }
}

Points WorkspaceMap::OccupiedCentres(const Eigen::Vector3d& spare, double spare_radius) const {
  Points out;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const double size = it.getSize();
    const octomap::point3d c = it.getCoordinate();
    const int n = std::max(1, static_cast<int>(std::lround(size / resolution_)));
    const double lo = -0.5 * size + 0.5 * resolution_;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) {
          const Eigen::Vector3d p(c.x() + lo + i * resolution_, c.y() + lo + j * resolution_, c.z() + lo + k * resolution_);
          if ((p - spare).norm() >= spare_radius || !Thin(p)) out.push_back(p);
        }
      }
    }
  }
  return out;
}

Points WorkspaceMap::InOccupied(const Points& points_W) const {
  Points out;
  for (const Eigen::Vector3d& p : points_W) {
    const octomap::OcTreeNode* n = tree_->search(p.x(), p.y(), p.z());
    if (n && tree_->isNodeOccupied(n) && !Thin(p)) out.push_back(p);
  }
  return out;
}

bool WorkspaceMap::Observed(const Eigen::Vector3d& p) const { return tree_->search(p.x(), p.y(), p.z()) != nullptr; }

bool WorkspaceMap::Thin(const Eigen::Vector3d& p) const { return thin_.count(Pack(tree_->coordToKey(p.x(), p.y(), p.z()))) > 0; }

void WorkspaceMap::Write(const std::string& path) const {
  std::ostringstream s;
  if (!tree_->writeBinaryConst(s)) throw std::runtime_error("cannot encode the workspace map for " + path);
  WriteFileAtomic(path, s.str());
}

}  // namespace pomona
