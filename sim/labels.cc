#include "sim/labels.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "common/grasp_geometry.h"

namespace pomona {

namespace {

// m: clearances are exact up to this and reported as it beyond; the rule looks no farther than
// kSafeClearance.
constexpr double kClearanceCap = 0.1;

// The clearance (m) of the gripper cylinder along approach d to a fruit at p_WF, radius r, from
// the branches, posts and wires (negative: blocked), capped at kClearanceCap.
class Clearance {
 public:
  Clearance(const Orchard& o, const Eigen::Vector3d& p_WF, double radius) : p_(p_WF), radius_(radius) {
    // Obstacles that a gripper cylinder from this fruit could come within kClearanceCap of.
    const double reach = kGripperFar + kGripperRadius + kClearanceCap;
    for (const auto* list : {&o.branches, &o.posts, &o.wires}) {
      for (const Segment& s : *list) {
        const double gap = DistanceToAxis(s, p_WF) - s.max_radius();
        if (gap < reach) near_.emplace_back(gap, &s);
      }
    }
    std::sort(near_.begin(), near_.end());  // the nearest first: they block soonest
  }
  // Stops under `below` as soon as one segment brings it there.
  double operator()(const Eigen::Vector3d& d, double below = -1e9) const {
    const Eigen::Vector3d q0 = p_ - d * (radius_ + kGripperNear), q1 = p_ - d * kGripperFar;
    double c = kClearanceCap;
    for (const auto& [gap, s] : near_) {
      c = std::min(c, SegmentDistance(q0, q1, s->p0, s->p1) - s->max_radius() - kGripperRadius);
      if (c < below) break;
    }
    return c;
  }

 private:
  Eigen::Vector3d p_;
  double radius_;
  std::vector<std::pair<double, const Segment*>> near_;  // gap to the fruit centre, segment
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
  const Clearance clearance(o, p_WF, radius);
  double c = 0.0;
  const Eigen::Vector3d a = RefinedApproach((p_WF - X_WC.translation()).normalized(), clearance, &c);
  return Label(a, c, X_WC);
}

GraspLabel CandidateGrasp(const Orchard& o, const Eigen::Vector3d& p_WF, double radius,
                          const Eigen::Isometry3d& X_WC, int samples, double phase) {
  const Clearance clearance(o, p_WF, radius);
  const std::vector<Eigen::Vector3d> dirs =
      ApproachCandidates((p_WF - X_WC.translation()).normalized(), samples, phase);
  std::vector<double> c(dirs.size());
  for (size_t i = 0; i < dirs.size(); ++i) c[i] = clearance(dirs[i]);
  const size_t pick = ChooseApproach(c);
  return Label(dirs[pick], c[pick], X_WC);
}

std::vector<FruitLabel> LabelFrame(const RgbdFrame& frame, const Orchard& orchard,
                                   const std::vector<Eigen::Vector3d>& centres_W) {
  const CameraIntrinsics& k = frame.intrinsics;
  std::map<int, int> visible;  // fruit id -> pixels
  for (std::uint16_t id : frame.instances.data) {
    if (id >= 1 && id <= instance::kMaxFruit) ++visible[id];
  }
  const Eigen::Isometry3d X_CW = frame.X_WC.inverse();
  std::vector<FruitLabel> out;
  for (const auto& [id, pixels] : visible) {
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
    // Pixels whose ray meets the sphere, counted inside the image.
    int unoccluded = 0;
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector3d ray = Eigen::Vector3d((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0).normalized();
        unoccluded += c.cross(ray).norm() <= f.radius;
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
