#pragma once

// The harvest loop's callbacks as the episode keeps them: which fruit each pick aimed at (the
// attached fruit nearest its estimate), what the robot struck during it, how long it took, the
// attempts as JSON, the progress lines and the recording. Fills the PickLog the judge reads.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "episode/judge.h"
#include "episode/recorder.h"
#include "episode/scene.h"
#include "harvest/harvest_loop.h"

namespace pomona {

class PickLogger {
 public:
  // `status` gets progress lines (may be empty), `recorder` may be null; all outlive it.
  PickLogger(Scene& scene, const HarvestLoop& loop, int episode, std::function<void(const std::string&)> status,
             Recorder* recorder);

  // The callbacks to hand to HarvestLoop::Run.
  HarvestLoop::Callbacks Callbacks();
  // Counts the contacts since the last pick (after the loop has run).
  void Finish() { Tally(); }

  const PickLog& log() const { return log_; }
  const nlohmann::json& attempts() const { return attempts_; }
  int branch_collisions() const { return branch_collisions_; }  // moves that struck wood
  int leaf_contacts() const { return leaf_contacts_; }          // steps with robot-leaf contact

 private:
  int NearestAttached(const Eigen::Vector3d& c_W) const;
  RobotContacts Tally();
  void PickStart(const PickAttempt& a);
  void PickEnd(const PickAttempt& a);
  std::string CollisionDetail(const RobotContacts& c, const PickAttempt& a) const;
  void Status(const std::string& line) const;

  Scene& scene_;
  const HarvestLoop& loop_;
  int episode_;
  std::function<void(const std::string&)> status_;
  Recorder* recorder_;
  PickLog log_;
  nlohmann::json attempts_ = nlohmann::json::array();
  int branch_collisions_ = 0, leaf_contacts_ = 0;
  int target_ = -1;          // the fruit (index) the pick under way aims at
  int pick_count_ = 0;
  int base_frames_ = 0;
  double grasp_time_ = 0.0;  // when the pick under way reached its fruit
  double last_end_ = 0.0;    // when the pick before ended
};

}  // namespace pomona
