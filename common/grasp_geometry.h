#pragma once

// What the ground-truth grasp (sim/labels.h) and the perception's grasp estimators share: the
// approach directions tried, the gripper's swept cylinder, the rule that picks a direction from
// their clearances, and the paper's Euler angles of an approach.

#include <Eigen/Core>
#include <array>
#include <functional>
#include <vector>

namespace pomona {

constexpr double kGripperRadius = 0.045;     // m, the swept cylinder of the open gripper
constexpr double kGripperNear = 0.02;        // m beyond the fruit surface, where it starts
constexpr double kGripperFar = 0.30;         // m from the fruit centre, where it ends
constexpr double kApproachCone = M_PI / 4.0; // rad, largest angle to the line of sight
constexpr double kSafeClearance = 0.03;      // m; more clearance than this buys nothing

constexpr int kApproachSamples = 240;

// Unit directions within kApproachCone of the unit `sight` (camera to fruit): `sight` itself,
// then `samples` on a Fibonacci spiral turned by `phase` (rad) about it, ordered by their angle
// to it. Other samples or phases than the defaults only measure how much a label owes to them.
std::vector<Eigen::Vector3d> ApproachCandidates(const Eigen::Vector3d& sight, int samples = kApproachSamples,
                                                double phase = 0.0);

// Index of the chosen candidate given each one's clearance (m): the best clearance, capped at
// kSafeClearance, and among those within 1 mm of it the first (closest to the line of sight).
size_t ChooseApproach(const std::vector<double>& clearance);

// The chosen approach found in the whole cone, not only among the candidates: with the wanted
// clearance as ChooseApproach's (the candidates' best, capped at kSafeClearance, less 1 mm), the
// direction nearest the unit `sight` that has it. Rays at kRefineAzimuths azimuths about `sight`
// are walked out in steps of kRefineStep from it, each to no farther than the nearest found so
// far, and the first step to reach the wanted clearance is bisected to 0.01 deg; the candidate
// ChooseApproach picks stands when no ray does better. So the answer moves smoothly with the
// obstacles instead of in the candidates' 5 - 6 deg steps. `clearance(d, below)` (m) of a
// direction d; it may stop at any value under `below` once the clearance is known to be under
// it (most rays are blocked near the line of sight). `chosen_clearance`, if given, gets the
// answer's. `lipschitz` (m/rad), when positive, bounds how fast the clearance can change as the
// direction turns (the gripper's far end: kGripperFar for a clearance measured from the
// cylinder's axis): a blocked ray's clearance then proves the next steps blocked too, and they
// are not measured; the answer is the same.
constexpr int kRefineAzimuths = 90;
constexpr double kRefineStep = M_PI / 180.0;
// clearance(d, below, above) is exact where it lies in [below, above); elsewhere it may be any
// value under `below`, or any value of at least `above` (so a measure can stop early).
using ClearanceFn = std::function<double(const Eigen::Vector3d& d, double below, double above)>;
Eigen::Vector3d RefinedApproach(const Eigen::Vector3d& sight, const ClearanceFn& clearance,
                                double* chosen_clearance = nullptr, double lipschitz = 0.0);

// The paper's Euler angles of an approach a_C in the camera frame: a_C = Rx(alpha) Ry(beta) z,
// beta = asin(a_x), alpha = atan2(-a_y, a_z), gamma = 0, each clamped to [-pi/4, pi/4]. Rad.
std::array<double, 3> ApproachEuler(const Eigen::Vector3d& a_C);

// The angle (deg) between two approaches (any length): an estimate's orientation error.
double ApproachAngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// The unit approach `a` turned by `offset` (rad): offset[0] about e1 = a x z (x where a is
// vertical), which turns it upwards for offset[0] > 0, and offset[1] about a x e1, which turns it
// towards e1; as one rotation of angle |offset|, capped at kApproachCone.
Eigen::Vector3d TurnApproach(const Eigen::Vector3d& a, const Eigen::Vector2d& offset);

}  // namespace pomona
