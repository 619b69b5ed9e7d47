#pragma once

// Ground-truth labels of the fruit in one rendered frame, and the ground-truth grasp.
//
// Ground-truth grasp: the approach direction a (unit, pointing from the gripper towards the
// fruit) among directions within 45 deg of the camera's line of sight to the fruit that gives a
// gripper-sized cylinder (radius 45 mm, from 20 mm outside the fruit to 0.3 m from its centre)
// the most clearance from branches, spurs, posts and wires (leaves and other fruit do not count:
// they give way). 241 directions are tried (the line of sight and a Fibonacci spiral over the
// 45 deg cone). Clearance beyond a safe 30 mm counts as equal, so: the target is the best
// clearance found, capped at 30 mm, and among the directions within 1 mm of it the one closest to
// the line of sight wins (a free straight approach stays straight); that target is then sought
// in the whole cone, not only among the 241 (RefinedApproach), so the label does not jump in the
// candidates' 5 - 6 deg steps. In the camera frame it is also given as the paper's Euler angles:
// a_C = Rx(alpha) Ry(beta) z, i.e. beta = asin(a_x), alpha = atan2(-a_y, a_z), gamma = 0 (a soft
// gripper is symmetric about its approach), each clamped to [-pi/4, pi/4].

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "common/grasp_geometry.h"
#include "common/rgbd_frame.h"
#include "sim/orchard.h"

namespace pomona {

struct GraspLabel {
  Eigen::Vector3d approach_W = Eigen::Vector3d::UnitY();
  Eigen::Vector3d approach_C = Eigen::Vector3d::UnitZ();
  std::array<double, 3> euler{0.0, 0.0, 0.0};  // alpha, beta, gamma, rad
  double clearance_m = 0.0;                    // of the chosen direction, at most 0.1 (negative: blocked)
};

struct FruitLabel {
  int id = 0;
  int visible_pixels = 0;
  int unoccluded_pixels = 0;        // pixels the fruit would cover in this image if nothing hid it
  double visible_fraction = 0.0;    // visible / unoccluded pixels, in [0, 1]
  std::array<int, 4> bbox{0, 0, 0, 0};  // amodal box x, y, w, h in px, clipped to the image
  bool truncated = false;           // the amodal box crosses the image border
  Eigen::Vector3d centre_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
  double distance_m = 0.0;          // camera origin to fruit centre
  GraspLabel grasp;
};

// The grasp label of a fruit centred at p_WF with radius r, seen from a camera at p_WC: the
// RefinedApproach of the rule above.
GraspLabel GroundTruthGrasp(const Orchard& orchard, const Eigen::Vector3d& p_WF, double radius,
                            const Eigen::Isometry3d& X_WC);
// The same rule's pick among ApproachCandidates(sight, samples, phase) alone, unrefined: it only
// measures how much a label owes to the candidates (pomona_label_resolution).
GraspLabel CandidateGrasp(const Orchard& orchard, const Eigen::Vector3d& p_WF, double radius,
                          const Eigen::Isometry3d& X_WC, int samples, double phase);

// Labels of every fruit with at least one visible pixel, ordered by id. `centres_W[i]` is fruit
// i's current centre (Orchard::fruits order); empty means the rest poses.
std::vector<FruitLabel> LabelFrame(const RgbdFrame& frame, const Orchard& orchard,
                                   const std::vector<Eigen::Vector3d>& centres_W = {});

}  // namespace pomona

#include <nlohmann/json.hpp>

namespace pomona {

// {"id", "visible_pixels", "unoccluded_pixels", "visible_fraction", "bbox", "truncated",
//  "centre_camera", "centre_world", "distance_m", "approach_camera", "approach_world", "euler",
//  "grasp_clearance_m"}
nlohmann::json ToJson(const FruitLabel& label);
// {"name", "fx", "fy", "cx", "cy", "width", "height", "X_WC": 4 x 4 row-major}
nlohmann::json CameraToJson(const RgbdFrame& frame);

}  // namespace pomona
