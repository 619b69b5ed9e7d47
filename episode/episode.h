#pragma once

// One seeded harvest episode in the simulator, judged from what the simulation did: a new
// orchard section (seed derived from the scenario's seed and the episode index), the robot,
// the cameras with D435 noise, the perception named by perception.kind, the harvest loop
// (harvest/harvest_loop.h), and an outcome for every fruit in the arm's workspace.
//
// Fruit counted (fruits_total): every fruit whose centre is within robot.reach_m of the arm's
// shoulder, each with one outcome (episode/judge.h says which). Detected fruit carry the centre
// error of their best estimate and the angle between its approach and the ground-truth approach
// seen from the same camera position.

#include <functional>
#include <Eigen/Core>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/outcome.h"
#include "common/profile.h"
#include "common/scenario.h"

namespace pomona {

class Renderer;
struct Orchard;
struct PickLog;
struct RgbdFrame;

struct FruitRecord {
  int id = 0;
  int episode = 0;
  FruitOutcome outcome = FruitOutcome::kNotDetected;
  std::string detail;               // more on a collision, a dropped or a slipped fruit
  // A collision-free IK solution of its true grasp (Reachability): of the pre-grasp pose
  // against the true obstacles as the planner's map would hold them, and of the grasp pose, the
  // open gripper round the fruit, against the true wood.
  bool reachable = false;
  bool pre_grasp_reachable = false;  // the first half alone
  bool detected = false;
  bool in_bin = false;              // where it lay when the episode ended
  double centre_error_cm = -1.0;    // -1 when not detected
  double orientation_error_deg = -1.0;
  double distance_m = 0.0;          // base camera to fruit centre
  double height_m = 0.0;            // its centre above the ground at the start
  double hidden_fraction = 1.0;     // of it in the base camera's view (1: not seen); "occlusion" in JSON
  double cycle_time_s = 0.0;        // harvested: simulated time of its cycle
  // Not in its JSON (the report's schema): whether its stem broke, and what broke it (pull,
  // twist or bend; "" when attached).
  bool detached = false;
  std::string detach_cause;
  nlohmann::json ToJson() const;
  // Reads ToJson's object back; throws std::invalid_argument naming a missing or mistyped key.
  static FruitRecord FromJson(const nlohmann::json& j);
};

struct EpisodeResult {
  int episode = 0;
  std::uint64_t seed = 0;           // the orchard's seed
  EpisodeStatus status = EpisodeStatus::kOk;
  std::string reason;               // why it did not end kOk
  std::vector<FruitRecord> fruits;  // the fruit within reach
  int false_positives = 0;          // estimates matching no fruit
  int branch_collisions = 0;        // picks or moves that struck wood above kCollisionImpulse
  int leaf_contacts = 0;            // physics steps with any robot-leaf contact
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  StageTimes wall_stage_s{};        // the profile: wall time by stage (common/profile.h)
  bool hit_time_limit = false;
  nlohmann::json attempts = nlohmann::json::array();  // each try: fruit, status, detail, time
  nlohmann::json ToJson() const;
  // Reads ToJson's object back (an episodes.jsonl row); throws std::invalid_argument naming a
  // missing or mistyped key.
  static EpisodeResult FromJson(const nlohmann::json& j);
};

// The profile as JSON: seconds by stage name (common/profile.h), and "other", what the wall time
// holds beyond them (the scene's building, the tracker, the loop's own work). Collision checks are
// counted within planning and the pick's own checks, so they are not taken from "other" again.
nlohmann::json StagesToJson(const StageTimes& t, double wall_time_s);
// Reads StagesToJson's object back; throws std::invalid_argument naming a missing stage.
StageTimes StagesFromJson(const nlohmann::json& j);

// Where a policy chooses the next pick in the harvest loop's place (EpisodeOptions::choose): the
// open targets, the harvest loop's own choice, the latest frames and the tallies so far.
struct PickDecision {
  struct Target {
    int track = 0;  // the tracker's id
    Eigen::Vector3d centre_W = Eigen::Vector3d::Zero(), approach_W = Eigen::Vector3d::UnitY();
    double radius = 0.0, score = 0.0;  // m; the detection's confidence
    int attempts = 0;                  // picks tried on it so far
  };
  std::vector<Target> open;  // by track id; empty once the episode has ended
  size_t suggested = 0;      // the harvest loop's own choice, an index into open
  // The last frame each camera took, as the loop saw it (null: none yet); valid during the call.
  const RgbdFrame* base = nullptr;
  const RgbdFrame* wrist = nullptr;
  double sim_time_s = 0.0;
  // So far, over every fruit of the section: in the bin, off their stems and not in the bin, and
  // the moves that struck wood.
  int in_bin = 0, dropped = 0, branch_collisions = 0;
  const nlohmann::json* attempts = nullptr;  // every pick attempt so far, as EpisodeResult::attempts
};

// The choice: a track of `open` and a turn of its approach (harvest/harvest_loop.h, PickChoice).
struct PickOrder {
  int track = 0;
  double offset_rad[2] = {0.0, 0.0};
};

struct EpisodeOptions {
  std::string record_dir;  // non-empty: overview video, wrist views, octree of the episode here
  // Called with a short line of what is happening (progress output).
  std::function<void(const std::string&)> status;
  // The fruit (indices into Orchard::fruits) to pick, and to judge in this order; empty: every
  // fruit within reach. With a choice the loop still scans as always but picks only the
  // estimates within kMatchDistance of a chosen fruit.
  std::vector<int> fruit;
  // A policy in the harvest loop's place: called before each pick; its PickOrder is taken (an
  // exception it throws ends the episode and reaches the caller). `ended` is called once when
  // the loop has ended, before judging, with no open targets.
  std::function<PickOrder(const PickDecision&)> choose;
  std::function<void(const PickDecision&)> ended;
};

// Runs episode `index` of scenario `s`, every random draw (orchard, sensor noise, perception,
// OMPL's planners) from EpisodeSeed(s.seed, index): the same index gives the same episode
// whatever ran before it. The renderer is created on first use and reused by later episodes.
EpisodeResult RunEpisode(const Scenario& s, int index, std::unique_ptr<Renderer>& renderer,
                         const EpisodeOptions& options = {});

// The same on a given orchard (episode `index` seeds the rest); `log`, when given, receives what
// each fruit's picks did (episode/judge.h).
EpisodeResult RunEpisodeOn(const Scenario& s, int index, Orchard orchard, Renderer& renderer,
                           const EpisodeOptions& options = {}, PickLog* log = nullptr);

// The orchard seed of episode `index`.
std::uint64_t EpisodeSeed(std::uint64_t seed, int index);

// A scenario's episodes run one at a time with one renderer (one EGL context) for them all: the
// simplest way to harvest from code. Each Run(index) gives what RunEpisode gives.
class EpisodeRunner {
 public:
  explicit EpisodeRunner(Scenario scenario);
  ~EpisodeRunner();
  EpisodeRunner(const EpisodeRunner&) = delete;
  EpisodeRunner& operator=(const EpisodeRunner&) = delete;

  EpisodeResult Run(int index, const EpisodeOptions& options = {});
  const Scenario& scenario() const { return scenario_; }

 private:
  Scenario scenario_;
  std::unique_ptr<Renderer> renderer_;
};

}  // namespace pomona
