#include "sim/labels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "common/grasp_geometry.h"

namespace pomona {

namespace {

// m: clearances are exact up to this and reported as it beyond; the rule looks no farther than
// kSafeClearance.
constexpr double kClearanceCap = 0.1;

// A lower bound on the distance from a point x to the sector {p - d s: angle(d, sight) <= the
// cone, s0 <= s <= s1}, given w = p - x and the unit `sight`: the distance to the cone's surface
// outside it, to the shell inside it.
double SectorDistance(const Eigen::Vector3d& w, const Eigen::Vector3d& sight, double s0, double s1) {
  const double rho = w.norm();
  if (rho < 1e-12) return s0;
  const double outside = std::acos(std::clamp(w.dot(sight) / rho, -1.0, 1.0)) - kApproachCone;
  if (outside <= 0.0) return std::max({0.0, s0 - rho, rho - s1});
  return outside >= 0.5 * M_PI ? rho : rho * std::sin(outside);
}

// The clearance (m) of the gripper cylinder along approach d to a fruit at p_WF, radius r, from
// the branches, posts and wires (negative: blocked), capped at kClearanceCap.
class Clearance {
 public:
  // For approaches within kApproachCone of `sight` only.
  Clearance(const Orchard& o, const Eigen::Vector3d& p_WF, double radius, const Eigen::Vector3d& sight)
      : p_(p_WF), radius_(radius) {
    // Obstacles that a gripper cylinder from this fruit could come within kClearanceCap of: the
    // axes p - d s (s from radius + kGripperNear to kGripperFar) of every approach d in the cone
    // fill a sector of a spherical shell, and a segment whose bounding sphere stays farther than
    // that from it cannot lower the clearance below the cap.
    const double reach = kGripperFar + kGripperRadius + kClearanceCap;
    const double s0 = radius + kGripperNear, s1 = kGripperFar;
    for (const auto* list : {&o.branches, &o.posts, &o.wires}) {
      for (const Segment& s : *list) {
        const double gap = DistanceToAxis(s, p_WF) - s.max_radius();
        if (gap >= reach) continue;
        const Eigen::Vector3d mid = 0.5 * (s.p0 + s.p1);
        const double grown = 0.5 * (s.p1 - s.p0).norm() + s.max_radius() + kGripperRadius;
        const double sector = SectorDistance(p_WF - mid, sight, s0, s1);
        if (sector >= grown + kClearanceCap + 1e-9) continue;
        const Eigen::Vector3d d2 = s.p1 - s.p0;
        near_[0].push_back({gap, &s, mid, grown, d2, d2.squaredNorm(), s.max_radius()});
        if (sector < grown + kSafeClearance + 1e-9) near_[1].push_back(near_[0].back());
      }
    }
    for (std::vector<Near>& list : near_) {
      std::sort(list.begin(), list.end(),
                [](const Near& a, const Near& b) { return a.gap < b.gap || (a.gap == b.gap && a.s < b.s); });
    }
  }
  // Starts from `above` (capped at kClearanceCap), so a clearance of at least that comes back as
  // that, and the segments that cannot bring it lower are skipped sooner. Stops under `below` as
  // soon as one segment brings it there. It tries first the segment that
  // was nearest last time (neighbouring rays meet the same twig), so that a blocked ray stops at
  // once and a free one's clearance drops early, which lets it skip more of the rest. Where it
  // stops only changes a value under `below`, which callers read as "under below" alone; a full
  // answer is the minimum over every segment, in any order. A segment whose bounding sphere
  // keeps it farther from the cylinder's axis than the clearance so far (by 1 nm, past any
  // rounding) cannot lower it and is not measured: the answer is the same.
  double operator()(const Eigen::Vector3d& d, double below = -1e9, double above = kClearanceCap) const {
    const Eigen::Vector3d q0 = p_ - d * (radius_ + kGripperNear), q1 = p_ - d * kGripperFar;
    const Eigen::Vector3d mid = 0.5 * (q0 + q1), d1 = q1 - q0;
    const double a = d1.squaredNorm();
    const double half = 0.5 * (kGripperFar - radius_ - kGripperNear);
    double c = std::min(kClearanceCap, above);
    // Asked no further than kSafeClearance, the segments that cannot come that close do not count.
    const int which = above <= kSafeClearance ? 1 : 0;
    const std::vector<Near>& near = near_[which];
    size_t& nearest = nearest_[which];
    const size_t first = nearest;
    auto blocked = [&](size_t k) {  // measures segment k; true once under `below`
      const Near& n = near[k];
      const double bound = c + 1e-9 + n.reach + half;  // squared distances: no root for most
      if (bound < 0.0 || (n.mid - mid).squaredNorm() >= bound * bound) return false;
      // Every point of the segment lies within half its length of its middle: the distance from
      // the middle to the axis, less the grown reach, bounds the clearance from below.
      const Eigen::Vector3d w = n.mid - q0;
      const double t = std::clamp(w.dot(d1) / a, 0.0, 1.0);
      if ((w - t * d1).norm() - n.reach >= c + 1e-9) return false;
      const double ck = SegmentDistance(q0, d1, a, n.s->p0, n.d2, n.e) - n.radius - kGripperRadius;
      if (ck < c) c = ck, nearest = k;
      return c < below;
    };
    if (first < near.size() && blocked(first)) return c;
    for (size_t k = 0; k < near.size(); ++k) {
      if (k != first && blocked(k)) return c;
    }
    return c;
  }

 private:
  Eigen::Vector3d p_;
  double radius_;
  struct Near {
    double gap;  // to the fruit centre
    const Segment* s;
    Eigen::Vector3d mid;  // its bounding sphere's centre
    double reach;         // and radius, grown by the gripper's
    Eigen::Vector3d d2;   // p1 - p0, its squared length, its largest radius
    double e, radius;
  };
  // The segments within kClearanceCap of the sector, and those within kSafeClearance of it.
  std::array<std::vector<Near>, 2> near_;
  mutable std::array<size_t, 2> nearest_{0, 0};  // index into each of the last call's nearest segment
};

// The grasp label of an approach (world frame) and its clearance.
GraspLabel Label(const Eigen::Vector3d& approach_W, double clearance, const Eigen::Isometry3d& X_WC) {
  GraspLabel l;
  l.approach_W = approach_W;
  l.clearance_m = clearance;
  l.approach_C = X_WC.linear().transpose() * approach_W;
  l.euler = ApproachEuler(l.approach_C);
  return l;
}

}  // namespace

GraspLabel GroundTruthGrasp(const Orchard& o, const Eigen::Vector3d& p_WF, double radius,
                            const Eigen::Isometry3d& X_WC) {
  const Eigen::Vector3d sight = (p_WF - X_WC.translation()).normalized();
  const Clearance clearance(o, p_WF, radius, sight);
  double c = 0.0;
  const Eigen::Vector3d a = RefinedApproach(sight, clearance, &c, kGripperFar);
  return Label(a, c, X_WC);
}

GraspLabel CandidateGrasp(const Orchard& o, const Eigen::Vector3d& p_WF, double radius,
                          const Eigen::Isometry3d& X_WC, int samples, double phase) {
  const Eigen::Vector3d sight = (p_WF - X_WC.translation()).normalized();
  const Clearance clearance(o, p_WF, radius, sight);
  const std::vector<Eigen::Vector3d> dirs = ApproachCandidates(sight, samples, phase);
  std::vector<double> c(dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i) c[i] = clearance(dirs[i]);
  const size_t pick = ChooseApproach(c);
  return Label(dirs[pick], c[pick], X_WC);
}

std::vector<FruitLabel> LabelFrame(const RgbdFrame& frame, const Orchard& orchard,
                                   const std::vector<Eigen::Vector3d>& centres_W) {
  const CameraIntrinsics& k = frame.intrinsics;
  std::vector<int> count(instance::kMaxFruit + 1, 0);  // fruit id -> pixels
  for (std::uint16_t id : frame.instances.data) {
    if (id <= instance::kMaxFruit) ++count[id];
  }
  const Eigen::Isometry3d X_CW = frame.X_WC.inverse();
  // Each column's and row's ray coordinate, for the sphere test below.
  std::vector<double> ray_x(k.width), ray_y(k.height);
  for (int x = 0; x < k.width; ++x) ray_x[x] = (x - k.cx) / k.fx;
  for (int y = 0; y < k.height; ++y) ray_y[y] = (y - k.cy) / k.fy;
  std::vector<FruitLabel> out;
  for (int id = 1; id <= instance::kMaxFruit; ++id) {
    const int pixels = count[id];
    if (pixels == 0) continue;
    const int index = id - 1;
    if (index < 0 || index >= static_cast<int>(orchard.fruits.size())) continue;
    const Fruit& f = orchard.fruits[index];
    FruitLabel l;
    l.id = id;
    l.visible_pixels = pixels;
    l.centre_W = centres_W.empty() ? f.centre : centres_W[index];
    l.centre_C = X_CW * l.centre_W;
    l.distance_m = l.centre_C.norm();
    const Eigen::Vector3d& c = l.centre_C;
    // Amodal box: tangent planes from the camera centre to the sphere, in x-z and y-z.
    auto extent = [&](double lateral, double f_px, double principal, double& lo, double& hi) {
      const double d = std::hypot(lateral, c.z());
      const double mid = std::atan2(lateral, c.z());
      const double half = std::asin(std::min(1.0, f.radius / d));
      lo = f_px * std::tan(std::max(mid - half, -1.5)) + principal;
      hi = f_px * std::tan(std::min(mid + half, 1.5)) + principal;
    };
    double u0, u1, v0, v1;
    extent(c.x(), k.fx, k.cx, u0, u1);
    extent(c.y(), k.fy, k.cy, v0, v1);
    l.truncated = u0 < -0.5 || v0 < -0.5 || u1 > k.width - 0.5 || v1 > k.height - 0.5;
    const int x0 = std::max(0, static_cast<int>(std::floor(u0 + 0.5)));
    const int y0 = std::max(0, static_cast<int>(std::floor(v0 + 0.5)));
    const int x1 = std::min(k.width - 1, static_cast<int>(std::ceil(u1 - 0.5)));
    const int y1 = std::min(k.height - 1, static_cast<int>(std::ceil(v1 - 0.5)));
    l.bbox = {x0, y0, std::max(0, x1 - x0 + 1), std::max(0, y1 - y0 + 1)};
    // Pixels whose ray r meets the sphere (|c x r| <= radius |r|, squared: no roots), counted
    // inside the image.
    int unoccluded = 0;
    const double r2 = f.radius * f.radius;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector3d ray(ray_x[x], ray_y[y], 1.0);
        unoccluded += c.cross(ray).squaredNorm() <= r2 * ray.squaredNorm();
      }
    }
    l.unoccluded_pixels = std::max(unoccluded, pixels);
    l.visible_fraction = static_cast<double>(pixels) / l.unoccluded_pixels;
    l.grasp = GroundTruthGrasp(orchard, l.centre_W, f.radius, frame.X_WC);
    out.push_back(l);
  }
  return out;
}

}  // namespace pomona

namespace pomona {
namespace {
nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

nlohmann::json ToJson(const FruitLabel& l) {
  return {{"id", l.id},
          {"visible_pixels", l.visible_pixels},
          {"unoccluded_pixels", l.unoccluded_pixels},
          {"visible_fraction", l.visible_fraction},
          {"bbox", l.bbox},
          {"truncated", l.truncated},
          {"centre_camera", Vec(l.centre_C)},
          {"centre_world", Vec(l.centre_W)},
          {"distance_m", l.distance_m},
          {"approach_camera", Vec(l.grasp.approach_C)},
          {"approach_world", Vec(l.grasp.approach_W)},
          {"euler", l.grasp.euler},
          {"grasp_clearance_m", l.grasp.clearance_m}};
}

nlohmann::json CameraToJson(const RgbdFrame& f) {
  nlohmann::json pose = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(f.X_WC.matrix()(r, c));
    pose.push_back(row);
  }
  const CameraIntrinsics& k = f.intrinsics;
  return {{"name", f.camera}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy},
          {"width", k.width}, {"height", k.height}, {"X_WC", pose}};
}

}  // namespace pomona
