#pragma once

// A uniform grid of ids for the simulator's neighbour searches (sim-internal).

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace pomona {

// Ids listed in every cell of a uniform grid that their bounding box touches, so that a placement
// test looks only at what lies near the spot: generating a row then takes time in proportion to
// its length, not to its square. A query box must hold every item that could fail the test.
class Grid {
 public:
  void Insert(int id, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    ForCells(lo, hi, [&](std::int64_t key) {
      cells_[key].push_back(id);
      return false;
    });
  }
  // True when f(id) is for an id in a cell the box [lo, hi] touches (an id may come twice).
  template <class F>
  bool Any(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, F f) const {
    return ForCells(lo, hi, [&](std::int64_t key) {
      const auto it = cells_.find(key);
      return it != cells_.end() && std::any_of(it->second.begin(), it->second.end(), f);
    });
  }

 private:
  static constexpr double kCell = 0.25;  // metres: a few fruit across, a spur or a short segment
  template <class F>
  static bool ForCells(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, F f) {
    const Eigen::Array3i a = (lo.array() / kCell).floor().cast<int>();
    const Eigen::Array3i b = (hi.array() / kCell).floor().cast<int>();
    for (int x = a.x(); x <= b.x(); ++x) {
      for (int y = a.y(); y <= b.y(); ++y) {
        for (int z = a.z(); z <= b.z(); ++z) {
          // 21 bits a coordinate: +-262 km at this cell size, far beyond any orchard's range.
          const std::int64_t key = (std::int64_t{x} & 0x1FFFFF) | ((std::int64_t{y} & 0x1FFFFF) << 21) |
                                   ((std::int64_t{z} & 0x1FFFFF) << 42);
          if (f(key)) return true;
        }
      }
    }
    return false;
  }
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
};

}  // namespace pomona
