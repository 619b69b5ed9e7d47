#pragma once

// Point-cloud steps shared by every detector and grasp estimator: back-projection of depth
// pixels with the camera model, the neighbourhood of a fruit, voxel resampling.

#include <Eigen/Core>
#include <vector>

#include "common/rgbd_frame.h"

namespace pomona {

using Points = std::vector<Eigen::Vector3d>;

// World points (m) of the given pixel indices (y * width + x) that have depth; pixels without
// depth are skipped.
Points BackProject(const RgbdFrame& frame, const std::vector<int>& pixels);

// The pixels of `pixels` whose depth at least `min_agreeing` of their 8 neighbours that are also
// in `pixels` share (within `tolerance` times the depth): a surface's pixels, not the flying
// pixels a depth camera leaves between a near edge and what lies behind it, nor those that took
// the depth of another class's surface beside them (a leaf or fruit in front of the wood).
std::vector<int> DepthConsistent(const RgbdFrame& frame, const std::vector<int>& pixels, int min_agreeing = 2,
                                 double tolerance = 0.02);

// The points farther than `margin` from the surface of every sphere (centres, radii; m).
Points OutsideSpheres(const Points& points, const std::vector<Eigen::Vector3d>& centres,
                      const std::vector<double>& radii, double margin);

// The points within `radius` (m) of `centre`.
Points Neighbourhood(const Points& points, const Eigen::Vector3d& centre, double radius);

// One point per occupied voxel of size `voxel` (m): the mean of the points in it, in the order
// the voxels are first met (deterministic).
Points VoxelDownsample(const Points& points, double voxel);

// The points of a surface without the stray points scattered through the space around it: a
// point is kept when the 3 x 3 x 3 cells of size `cell` (m) round its own hold at least
// `fraction` of the points that the point at the upper quartile has round its own, and at
// least `min_count` (itself included). A surface's points crowd their cells, the same number
// of outliers spread over a volume hardly meet, so the test holds however densely the surface
// is sampled (near or far, raw or voxel-resampled); on a thinly sampled surface (far, with
// depth noise) `min_count` is what decides. Order kept; deterministic.
Points WithoutSparseOutliers(const Points& points, double cell = 0.005, double fraction = 0.15, int min_count = 2);

// Whether `frame` shows the place of a fruit (centre c_W, radius r, m, world) empty: most of the
// depth pixels within half its projected radius of the centre lie beyond its far side (a fruit
// knocked off, or never there). One hidden by something nearer, out of the picture, or with no
// depth there is not seen through.
bool SeenThrough(const RgbdFrame& frame, const Eigen::Vector3d& c_W, double r);

}  // namespace pomona
