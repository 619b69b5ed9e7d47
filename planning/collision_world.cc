#include "planning/collision_world.h"

#include <fcl/fcl.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "common/profile.h"
#include "common/rng.h"

namespace pomona {
namespace {

using Geometry = std::shared_ptr<fcl::CollisionGeometryd>;

constexpr double kMaxSelfPadding = 0.01;  // m between the robot's own parts

Geometry MakeGeometry(const CollisionShape& s, double pad) {
  switch (s.type) {
    case CollisionShape::Type::kBox:
      return std::make_shared<fcl::Boxd>(s.size.x() + 2 * pad, s.size.y() + 2 * pad,
                                         s.size.z() + 2 * pad);
    case CollisionShape::Type::kCylinder:
      return std::make_shared<fcl::Cylinderd>(s.size.x() + pad, s.size.y() + 2 * pad);
    case CollisionShape::Type::kSphere:
      return std::make_shared<fcl::Sphered>(s.size.x() + pad);
    case CollisionShape::Type::kMesh:
      return nullptr;  // planning uses the primitive collision shapes only
  }
  return nullptr;
}

double PointSegmentDistance(const Eigen::Vector3d& p, const AllowedRegion& r) {
  const Eigen::Vector3d d = r.p1 - r.p0;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - r.p0).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (r.p0 + t * d - p).norm();
}

}  // namespace

// Occupied voxels as a 3-D summed-area table over their bounding box: whether any voxel falls in
// an axis-aligned box is answered in constant time, so shapes far from every obstacle skip FCL's
// octree traversal.
class VoxelCounts {
 public:
  void Build(const std::vector<Eigen::Vector3d>& centres, double resolution) {
    res_ = resolution;
    if (centres.empty()) {
      n_ = Eigen::Vector3i::Zero();
      return;
    }
    Eigen::Vector3d lo = centres.front(), hi = lo;
    for (const auto& c : centres) {
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    origin_ = lo - Eigen::Vector3d::Constant(0.5 * res_);
    n_ = (((hi - lo) / res_).array().round().cast<int>() + 1).matrix();
    sat_.assign(static_cast<size_t>(n_.x() + 1) * (n_.y() + 1) * (n_.z() + 1), 0);
    for (const auto& c : centres) {
      const Eigen::Vector3i k = ((c - origin_) / res_).array().floor().cast<int>().matrix();
      ++sat_[Index(k.x() + 1, k.y() + 1, k.z() + 1)];
    }
    for (int x = 1; x <= n_.x(); ++x)
      for (int y = 1; y <= n_.y(); ++y)
        for (int z = 1; z <= n_.z(); ++z) {
          sat_[Index(x, y, z)] += sat_[Index(x - 1, y, z)] + sat_[Index(x, y - 1, z)] +
                                  sat_[Index(x, y, z - 1)] - sat_[Index(x - 1, y - 1, z)] -
                                  sat_[Index(x - 1, y, z - 1)] - sat_[Index(x, y - 1, z - 1)] +
                                  sat_[Index(x - 1, y - 1, z - 1)];
        }
  }
  // True when an occupied voxel may overlap the box [lo, hi].
  bool Any(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
    if (n_.x() == 0) return false;
    Eigen::Vector3i a = ((lo - origin_) / res_).array().floor().cast<int>().matrix();
    Eigen::Vector3i b = ((hi - origin_) / res_).array().floor().cast<int>().matrix();
    a = a.cwiseMax(0);
    b = b.cwiseMin(n_ - Eigen::Vector3i::Ones());
    if ((a.array() > b.array()).any()) return false;
    const int x0 = a.x(), y0 = a.y(), z0 = a.z(), x1 = b.x() + 1, y1 = b.y() + 1, z1 = b.z() + 1;
    const long long sum = sat_[Index(x1, y1, z1)] - sat_[Index(x0, y1, z1)] - sat_[Index(x1, y0, z1)] -
                          sat_[Index(x1, y1, z0)] + sat_[Index(x0, y0, z1)] + sat_[Index(x0, y1, z0)] +
                          sat_[Index(x1, y0, z0)] - sat_[Index(x0, y0, z0)];
    return sum > 0;
  }

 private:
  size_t Index(int x, int y, int z) const {
    return (static_cast<size_t>(x) * (n_.y() + 1) + y) * (n_.z() + 1) + z;
  }
  double res_ = 1.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i n_ = Eigen::Vector3i::Zero();
  std::vector<int> sat_;
};

struct CollisionWorld::Impl {
  struct Part {
    std::string link;
    int pose = -1;  // index into the arm chain's link poses, -1 = the base
    Eigen::Isometry3d X_PL = Eigen::Isometry3d::Identity();
    std::vector<std::pair<Geometry, Eigen::Isometry3d>> shapes;  // geometry, pose in the link
    std::vector<std::pair<Geometry, Eigen::Isometry3d>> self_shapes;  // padded by self_padding
    // As cameras see it: the visual shapes, a mesh by its bounding box, unpadded.
    std::vector<std::pair<Geometry, Eigen::Isometry3d>> seen_shapes;
  };
  using Shapes = std::vector<std::pair<Geometry, Eigen::Isometry3d>> Part::*;
  KinematicChain arm;
  std::vector<Part> parts;
  std::vector<Part> seen_only;  // links with visual shapes and no collision shapes
  std::vector<std::pair<int, int>> self_pairs;  // checked
  std::vector<std::pair<int, int>> excluded;
  std::shared_ptr<octomap::OcTree> octree;
  std::optional<fcl::CollisionObjectd> tree;  // the octree as FCL sees it, when it holds a voxel
  VoxelCounts voxels;
  std::vector<fcl::CollisionObjectd> boxes;  // the fixed obstacles, placed once
  Part attached;
  double padding = 0.0, self_padding = 0.0;

  // World-frame collision objects of every part at q (`self`: the shapes for self-collision).
  std::vector<std::vector<fcl::CollisionObjectd>> Objects(const Vector6d& q, bool self = false) const {
    return Objects(q, self ? &Part::self_shapes : &Part::shapes, false);
  }
  // The objects of each part's `which` shapes at q, those of the links without collision shapes
  // too when `seen_only_parts`.
  std::vector<std::vector<fcl::CollisionObjectd>> Objects(const Vector6d& q, Shapes which, bool seen_only_parts) const {
    const std::vector<Eigen::Isometry3d> poses = RobotModel::LinkPoses(arm, q);
    std::vector<std::vector<fcl::CollisionObjectd>> out;
    auto place = [&](const Part& p) {
      std::vector<fcl::CollisionObjectd> objs;
      const Eigen::Isometry3d X_BL =
          (p.pose < 0 ? Eigen::Isometry3d::Identity() : poses[p.pose]) * p.X_PL;
      for (const auto& [geometry, X_LS] : p.*which) {
        objs.emplace_back(geometry, fcl::Transform3d((X_BL * X_LS).matrix()));
      }
      return objs;
    };
    for (const Part& p : parts) out.push_back(place(p));
    if (seen_only_parts) {
      for (const Part& p : seen_only) out.push_back(place(p));
    }
    if (!attached.shapes.empty()) out.push_back(place(attached));
    return out;
  }

  // For each point, whether it lies within `margin` of one of `objects`.
  std::vector<bool> Near(std::vector<std::vector<fcl::CollisionObjectd>> objects,
                         const std::vector<Eigen::Vector3d>& points, double margin) const {
    std::vector<fcl::CollisionObjectd> shapes;
    for (auto& part : objects) {
      for (fcl::CollisionObjectd& o : part) {
        o.computeAABB();
        shapes.push_back(std::move(o));
      }
    }
    const Geometry probe = std::make_shared<fcl::Sphered>(margin);
    std::vector<bool> out(points.size(), false);
    for (size_t k = 0; k < points.size(); ++k) {
      const Eigen::Vector3d& p = points[k];
      for (const fcl::CollisionObjectd& o : shapes) {
        const fcl::AABBd& box = o.getAABB();
        if ((p.array() < box.min_.array() - margin).any() || (p.array() > box.max_.array() + margin).any()) continue;
        fcl::Transform3d X = fcl::Transform3d::Identity();
        X.translation() = p;
        if (Collide(fcl::CollisionObjectd(probe, X), o)) {
          out[k] = true;
          break;
        }
      }
    }
    return out;
  }

  // FCL goes straight to the narrow phase for two primitives; shapes whose bounds are apart
  // (most pairs in any configuration) cannot touch, so the bounds are compared first.
  bool Collide(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) const {
    if (!a.getAABB().overlap(b.getAABB())) return false;
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(&a, &b, request, result);
    return result.isCollision();
  }

  bool HitsObstacles(const std::vector<fcl::CollisionObjectd>& objs) const {
    for (const fcl::CollisionObjectd& o : objs) {
      if (tree) {
        const fcl::AABBd& box = o.getAABB();
        if (voxels.Any(box.min_, box.max_) && Collide(o, *tree)) return true;
      }
      for (const fcl::CollisionObjectd& b : boxes) {
        if (Collide(o, b)) return true;
      }
    }
    return false;
  }

  bool PartsCollide(const std::vector<fcl::CollisionObjectd>& a,
                    const std::vector<fcl::CollisionObjectd>& b) const {
    for (const auto& x : a) {
      for (const auto& y : b) {
        if (Collide(x, y)) return true;
      }
    }
    return false;
  }
};

CollisionWorld::CollisionWorld(const RobotModel& model, double padding,
                               const std::string& arm_tip, double gripper_open)
    : impl_(new Impl) {
  Impl& m = *impl_;
  m.padding = padding;
  // The robot knows its own shapes: the padding against an uncertain world is not needed between
  // its parts (at 1.5 cm the shoulder met the base in every configuration and nothing planned).
  m.self_padding = std::min(padding, kMaxSelfPadding);
  const std::string root = model.root();
  m.arm = model.Chain(root, arm_tip);
  if (m.arm.dof() != 6) throw std::invalid_argument("CollisionWorld: the arm needs 6 joints");
  for (int k = 0; k < 6; ++k) {
    lower_[k] = m.arm.joints[m.arm.moving[k]]->lower;
    upper_[k] = m.arm.joints[m.arm.moving[k]]->upper;
  }
  // Which arm-chain entry each link hangs from, and its fixed offset from there (gripper joints
  // at their open angle).
  std::map<std::string, int> on_arm;  // link -> index into the arm chain's link poses
  for (size_t i = 0; i < m.arm.joints.size(); ++i) on_arm[m.arm.joints[i]->child] = static_cast<int>(i);
  for (const auto& [name, link] : model.links()) {
    if (link.collisions.empty() && link.visuals.empty()) continue;
    Impl::Part part;
    part.link = name;
    if (name != root) {
      const KinematicChain c = model.Chain(root, name);
      int from = -1;
      size_t start = 0;
      for (size_t i = 0; i < c.joints.size(); ++i) {
        const auto it = on_arm.find(c.joints[i]->child);
        if (it != on_arm.end() && c.joints[i] == m.arm.joints[it->second]) {
          from = it->second;
          start = i + 1;
        }
      }
      for (size_t i = start; i < c.joints.size(); ++i) {
        const RobotJoint& j = *c.joints[i];
        double q = 0.0;
        if (j.type != RobotJoint::Type::kFixed && j.name.find("proximal") != std::string::npos) {
          q = gripper_open;
        }
        Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
        if (j.type != RobotJoint::Type::kFixed) motion.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
        part.X_PL = part.X_PL * j.X_PJ * motion;
      }
      part.pose = from;
    }
    for (const CollisionShape& s : link.collisions) {
      if (Geometry g = MakeGeometry(s, padding)) part.shapes.emplace_back(g, s.X_LS);
      if (Geometry g = MakeGeometry(s, m.self_padding)) part.self_shapes.emplace_back(g, s.X_LS);
    }
    for (const VisualShape& v : link.visuals) {
      const CollisionShape& g = v.geometry;
      if (g.type != CollisionShape::Type::kMesh) {
        if (Geometry geometry = MakeGeometry(g, 0.0)) part.seen_shapes.emplace_back(geometry, g.X_LS);
      } else if (!g.mesh_bounds.isEmpty()) {
        part.seen_shapes.emplace_back(std::make_shared<fcl::Boxd>(g.mesh_bounds.sizes()),
                                      g.X_LS * Eigen::Translation3d(g.mesh_bounds.center()));
      }
    }
    if (!part.shapes.empty()) {
      m.parts.push_back(part);
    } else if (!part.seen_shapes.empty()) {
      m.seen_only.push_back(part);
    }
  }

  // Self-collision pairs: skip parts that move together or are joined by a joint, and parts in
  // contact in every sampled configuration.
  std::set<std::pair<std::string, std::string>> joined;
  for (const RobotJoint& j : model.joints()) {
    joined.insert({j.parent, j.child});
    joined.insert({j.child, j.parent});
  }
  Rng rng(12345, "self_collision");
  std::vector<Vector6d> samples;
  for (int n = 0; n < 200; ++n) {
    Vector6d q;
    for (int k = 0; k < 6; ++k) q[k] = rng.Uniform(std::max(lower_[k], -M_PI), std::min(upper_[k], M_PI));
    samples.push_back(q);
  }
  std::vector<std::vector<std::vector<fcl::CollisionObjectd>>> placed;
  for (const Vector6d& q : samples) placed.push_back(m.Objects(q, true));
  for (size_t a = 0; a < m.parts.size(); ++a) {
    for (size_t b = a + 1; b < m.parts.size(); ++b) {
      const Impl::Part &pa = m.parts[a], &pb = m.parts[b];
      bool skip = pa.pose == pb.pose || joined.count({pa.link, pb.link}) > 0;
      if (!skip) {
        int hits = 0;
        for (const auto& objs : placed) hits += m.PartsCollide(objs[a], objs[b]);
        skip = hits == static_cast<int>(placed.size());
      }
      (skip ? m.excluded : m.self_pairs).push_back({static_cast<int>(a), static_cast<int>(b)});
    }
  }
}

CollisionWorld::~CollisionWorld() = default;

void CollisionWorld::SetObstaclePoints(const std::vector<Eigen::Vector3d>& points,
                                       double resolution,
                                       const std::vector<AllowedRegion>& allowed,
                                       const std::vector<Eigen::Vector3d>& always) {
  auto tree = std::make_shared<octomap::OcTree>(resolution);
  for (const Eigen::Vector3d& p : points) {
    bool skip = false;
    for (const AllowedRegion& r : allowed) skip = skip || PointSegmentDistance(p, r) <= r.radius;
    if (!skip) tree->updateNode(octomap::point3d(p.x(), p.y(), p.z()), true, true);
  }
  for (const Eigen::Vector3d& p : always) tree->updateNode(octomap::point3d(p.x(), p.y(), p.z()), true, true);
  tree->updateInnerOccupancy();
  // Leaf centres at the finest resolution (a pruned leaf stands for a cube of them).
  std::vector<Eigen::Vector3d> centres;
  for (auto it = tree->begin_leafs(); it != tree->end_leafs(); ++it) {
    if (!tree->isNodeOccupied(*it)) continue;
    const int n = std::max(1, static_cast<int>(std::lround(it.getSize() / resolution)));
    const Eigen::Vector3d corner =
        Eigen::Vector3d(it.getX(), it.getY(), it.getZ()) - Eigen::Vector3d::Constant(0.5 * it.getSize());
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        for (int c = 0; c < n; ++c) {
          centres.push_back(corner + resolution * Eigen::Vector3d(a + 0.5, b + 0.5, c + 0.5));
        }
  }
  impl_->voxels.Build(centres, resolution);
  impl_->octree = tree;
  impl_->tree.reset();
  if (tree->size() > 0) impl_->tree.emplace(std::make_shared<fcl::OcTreed>(tree), fcl::Transform3d::Identity());
}

void CollisionWorld::AddShape(const CollisionShape& shape) {
  if (Geometry g = MakeGeometry(shape, 0.0)) impl_->boxes.emplace_back(g, fcl::Transform3d(shape.X_LS.matrix()));
}

void CollisionWorld::AddRobotSurroundings(const RobotBase& base, double arm_height) {
  for (const CollisionShape& shape : base.shapes) AddShape(shape);
  CollisionShape ground;
  ground.X_LS = Eigen::Isometry3d(Eigen::Translation3d(0, 0, -arm_height - 0.05));
  ground.size = Eigen::Vector3d(20, 20, 0.1);
  AddShape(ground);
}

void CollisionWorld::AttachSphere(double radius, const Eigen::Vector3d& offset) {
  Impl& m = *impl_;
  m.attached = {};
  if (radius <= 0.0) return;
  m.attached.link = "attached";
  m.attached.pose = static_cast<int>(m.arm.joints.size()) - 1;
  m.attached.shapes.emplace_back(std::make_shared<fcl::Sphered>(radius),
                                 Eigen::Isometry3d(Eigen::Translation3d(offset)));
}

bool CollisionWorld::IsValid(const Vector6d& q) const {
  const ScopedStage stage(Stage::kCollision);
  for (int k = 0; k < 6; ++k) {
    if (q[k] < lower_[k] || q[k] > upper_[k]) return false;
  }
  const Impl& m = *impl_;
  const auto objs = m.Objects(q);
  for (const auto& o : objs) {
    if (m.HitsObstacles(o)) return false;
  }
  std::vector<std::vector<fcl::CollisionObjectd>> own;
  const auto& self = m.self_padding == m.padding ? objs : (own = m.Objects(q, true));
  for (const auto& [a, b] : m.self_pairs) {
    if (m.PartsCollide(self[a], self[b])) return false;
  }
  return true;
}

std::string CollisionWorld::Explain(const Vector6d& q) const {
  for (int k = 0; k < 6; ++k) {
    if (q[k] < lower_[k] || q[k] > upper_[k]) return "joint " + std::to_string(k + 1) + " limit";
  }
  const Impl& m = *impl_;
  const auto objs = m.Objects(q);
  for (size_t i = 0; i < objs.size(); ++i) {
    if (m.HitsObstacles(objs[i])) {
      return (i < m.parts.size() ? m.parts[i].link : std::string("attached")) + " - obstacles";
    }
  }
  std::vector<std::vector<fcl::CollisionObjectd>> own;
  const auto& self = m.self_padding == m.padding ? objs : (own = m.Objects(q, true));
  for (const auto& [a, b] : m.self_pairs) {
    if (m.PartsCollide(self[a], self[b])) return m.parts[a].link + " - " + m.parts[b].link;
  }
  return "";
}

double CollisionWorld::Clearance(const Vector6d& q) const {
  const Impl& m = *impl_;
  double best = 1e9;
  for (const auto& part : m.Objects(q)) {
    for (const fcl::CollisionObjectd& o : part) {
      auto measure = [&](const fcl::CollisionObjectd& other) {
        fcl::DistanceRequestd request;
        fcl::DistanceResultd result;
        fcl::distance(&o, &other, request, result);
        best = std::min(best, std::max(0.0, result.min_distance));
      };
      if (m.tree) measure(*m.tree);
      for (const fcl::CollisionObjectd& b : m.boxes) measure(b);
    }
  }
  return best;
}

std::vector<Eigen::Vector3d> CollisionWorld::RemoveRobotPoints(const Vector6d& q,
                                                              const std::vector<Eigen::Vector3d>& points,
                                                              double margin) const {
  const std::vector<bool> near = impl_->Near(impl_->Objects(q), points, margin);
  std::vector<Eigen::Vector3d> out;
  for (size_t k = 0; k < points.size(); ++k) {
    if (!near[k]) out.push_back(points[k]);
  }
  return out;
}

std::vector<bool> CollisionWorld::OnSeenRobot(const Vector6d& q, const std::vector<Eigen::Vector3d>& points,
                                              double margin) const {
  const Impl& m = *impl_;
  std::vector<std::vector<fcl::CollisionObjectd>> objects = m.Objects(q, &Impl::Part::seen_shapes, true);
  for (auto& part : m.Objects(q)) objects.push_back(std::move(part));
  return m.Near(std::move(objects), points, margin);
}

std::vector<std::pair<std::string, std::string>> CollisionWorld::excluded_pairs() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [a, b] : impl_->excluded) out.push_back({impl_->parts[a].link, impl_->parts[b].link});
  return out;
}

size_t CollisionWorld::occupied_voxels() const {
  if (!impl_->octree) return 0;
  size_t n = 0;
  for (auto it = impl_->octree->begin_leafs(); it != impl_->octree->end_leafs(); ++it) {
    n += impl_->octree->isNodeOccupied(*it);
  }
  return n;
}

}  // namespace pomona
