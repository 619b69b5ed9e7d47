#include "episode/episode.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include "common/grasp_geometry.h"
#include "common/rng.h"
#include "episode/json_read.h"
#include "episode/judge.h"
#include "episode/make_perception.h"
#include "episode/pick_logger.h"
#include "episode/reachability.h"
#include "episode/recorder.h"
#include "episode/scene.h"
#include "episode/sim_harvest_robot.h"
#include "harvest/harvest_loop.h"
#include "planning/motion_planner.h"
#include "sim/camera_rig.h"
#include "sim/labels.h"
#include "sim/orchard_generator.h"
#include "sim/renderer.h"

namespace pomona {
namespace {

// The fruit as the episode starts: where each hangs once settled, how the base camera sees it,
// and (for reporting only) whether its true grasp is reachable.
struct StartView {
  std::vector<Eigen::Vector3d> p_WF;              // every fruit's centre, by index
  std::map<int, double> visible_fraction;         // in the base camera's view, the fruit it shows
  std::map<int, Reachability::Result> reachable;  // the judged fruit
};

StartView LookAtStart(Scene& scene, const Scenario& s, const std::vector<int>& judged) {
  StartView v;
  for (size_t i = 0; i < scene.orchard.fruits.size(); ++i) v.p_WF.push_back(scene.world.FruitPosition(static_cast<int>(i)));
  for (const FruitLabel& l : LabelFrame(scene.robot.Capture("base"), scene.orchard, v.p_WF)) {
    v.visible_fraction[l.id - 1] = l.visible_fraction;
  }
  Reachability check(scene.model, scene.orchard, scene.X_WB, scene.base, s.map.resolution, s.planner.padding_m,
                     s.gripper.open_angle_rad);
  const Eigen::Isometry3d X_BW = scene.X_WB.inverse();
  const Vector6d home = HomeConfiguration(scene.ik);
  for (int i : judged) {
    const Fruit& f = scene.orchard.fruits[i];
    const GraspLabel g = GroundTruthGrasp(scene.orchard, v.p_WF[i], f.radius, BaseCameraPose(s));
    v.reachable[i] = check.Check(X_BW * v.p_WF[i], X_BW.linear() * g.approach_W, f.radius, home);
  }
  return v;
}

// Each estimate to the fruit it was of (the nearest within kMatchDistance at the start); the
// nearest view's estimate is a fruit's best.
struct Matches {
  std::map<int, GraspEstimate> best;
  int false_positives = 0;
  std::vector<bool> timed_out;  // by fruit index
};

Matches MatchEstimates(const HarvestLoop& loop, const std::vector<Eigen::Vector3d>& p_WF) {
  Matches m;
  for (const auto& [track, e] : loop.seen()) {
    int match = -1;
    double match_d = kMatchDistance;
    for (size_t i = 0; i < p_WF.size(); ++i) {
      const double d = (p_WF[i] - e.centre_W).norm();
      if (d < match_d) match = static_cast<int>(i), match_d = d;
    }
    if (match < 0) {
      ++m.false_positives;
    } else if (!m.best.count(match) || e.view_distance_m < m.best[match].view_distance_m) {
      m.best[match] = e;
    }
  }
  m.timed_out.assign(p_WF.size(), false);
  for (const GraspEstimate& e : loop.timed_out()) {
    for (size_t i = 0; i < p_WF.size(); ++i) {
      if ((p_WF[i] - e.centre_W).norm() < kMatchDistance) m.timed_out[i] = true;
    }
  }
  return m;
}

// Fruit i's record: the judge's outcome and what perception made of it.
// `ids`: the orchard's fruit ids by index.
FruitRecord RecordFruit(int i, int episode, const Scene& scene, const Scenario& s, const StartView& start,
                        const Matches& m, const PickLog& log, const std::vector<int>& ids) {
  const Fruit& f = scene.orchard.fruits[i];
  FruitRecord r;
  r.id = f.id;
  r.episode = episode;
  r.reachable = start.reachable.at(i).grasp;
  r.pre_grasp_reachable = start.reachable.at(i).pre_grasp;
  r.distance_m = (start.p_WF[i] - BaseCameraPose(s).translation()).norm();
  r.height_m = start.p_WF[i].z();
  if (start.visible_fraction.count(i)) r.hidden_fraction = 1.0 - start.visible_fraction.at(i);
  const auto best = m.best.find(i);
  if (best != m.best.end()) {
    const GraspEstimate& e = best->second;
    r.detected = true;
    r.centre_error_cm = 100.0 * (e.centre_W - start.p_WF[i]).norm();
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    X_WC.translation() = e.camera_W;
    r.orientation_error_deg =
        ApproachAngleDeg(e.approach_W, GroundTruthGrasp(scene.orchard, start.p_WF[i], f.radius, X_WC).approach_W);
  }
  FruitEnd end;
  end.position_W = scene.world.FruitPosition(i);
  end.in_bin = scene.robot.bin().contains(end.position_W);
  end.attached = scene.world.IsAttached(i);
  end.stem_peak = scene.world.stem_peak(i);
  r.in_bin = end.in_bin;
  r.detached = !end.attached;
  for (const Detachment& d : scene.world.detachments()) {
    if (d.fruit == i) r.detach_cause = d.cause;
  }
  const Judgement j = JudgeFruit(i, end, r.detected, m.timed_out[i], log, scene.world.detachments(), ids, s.orchard.stem);
  r.outcome = j.outcome;
  r.detail = j.detail;
  r.cycle_time_s = j.cycle_time_s;
  return r;
}

}  // namespace

EpisodeResult RunEpisode(const Scenario& s, int index, std::unique_ptr<Renderer>& renderer,
                         const EpisodeOptions& options) {
  Orchard orchard = GenerateOrchard(s.orchard, EpisodeSeed(s.seed, index));
  if (!renderer) renderer = std::make_unique<Renderer>();
  return RunEpisodeOn(s, index, std::move(orchard), *renderer, options);
}

EpisodeResult RunEpisodeOn(const Scenario& s, int index, Orchard orchard, Renderer& renderer,
                           const EpisodeOptions& options, PickLog* log_out) {
  const auto wall0 = std::chrono::steady_clock::now();
  const StageTimes stages0 = ThreadStageTimes();
  EpisodeResult out;
  out.episode = index;
  out.seed = EpisodeSeed(s.seed, index);
  // The planners' random numbers from the episode's own seed, not from where the episodes before
  // it left them: an episode gives what it gives alone (pomona run --seed SEED --episodes 1).
  MotionPlanner::Seed(out.seed);
  Scene scene(s, std::move(orchard), renderer);
  std::vector<int> judged = options.fruit;
  if (judged.empty()) judged = FruitIndicesWithinReach(scene.orchard, s);
  const StartView start = LookAtStart(scene, s, judged);

  Perception perception = MakePerception(s.perception, Rng(out.seed, "perception").NextU64());
  SimHarvestRobot port(scene.robot, scene.world, scene.orchard, s, out.seed);
  HarvestSetup setup{scene.X_WB, scene.base, {}};
  if (s.map.known_wires) {
    for (const Segment& w : scene.orchard.wires) setup.known_lines.push_back({w.p0, w.p1});
  }
  HarvestLoop loop(port, *perception.detector, *perception.estimator, scene.model, scene.ik, s, setup);
  std::unique_ptr<Recorder> recorder;
  if (!options.record_dir.empty()) {
    recorder = std::make_unique<Recorder>(options.record_dir, index, scene.robot, scene.ik, scene.X_WB);
    const int every = std::max(1, static_cast<int>(std::lround(s.physics.rate_hz / 10.0)));
    scene.world.SetStepObserver([&recorder, every, n = 0](double) mutable {
      if (n++ % every == 0) recorder->Frame();
    });
  }
  PickLogger logger(scene, loop, index, options.status, recorder.get());
  HarvestLoop::Callbacks callbacks = logger.Callbacks();
  if (!options.fruit.empty()) {
    callbacks.pick_only = [&](const GraspEstimate& e) {
      for (int i : options.fruit) {
        if ((start.p_WF[i] - e.centre_W).norm() < kMatchDistance) return true;
      }
      return false;
    };
  }
  // A policy's decisions: the latest frames kept for it, and the tallies over the section.
  std::optional<RgbdFrame> last_base, last_wrist;
  auto decision = [&] {
    PickDecision d;
    d.base = last_base ? &*last_base : nullptr;
    d.wrist = last_wrist ? &*last_wrist : nullptr;
    d.sim_time_s = scene.world.time();
    for (int i = 0; i < scene.world.fruit_count(); ++i) {
      const bool in_bin = scene.robot.bin().contains(scene.world.FruitPosition(i));
      d.in_bin += in_bin;
      d.dropped += !in_bin && !scene.world.IsAttached(i);
    }
    d.branch_collisions = logger.branch_collisions();
    d.attempts = &logger.attempts();
    return d;
  };
  if (options.choose) {
    callbacks.frame = [&, log_frame = callbacks.frame](const RgbdFrame& f) {
      if (log_frame) log_frame(f);
      (f.camera == "base" ? last_base : last_wrist) = f;
    };
    callbacks.choose = [&](const std::vector<PickCandidate>& open, size_t suggested) {
      PickDecision d = decision();
      for (const PickCandidate& c : open) {
        const GraspEstimate& b = c.fruit->best;
        d.open.push_back({c.fruit->id, b.centre_W, b.approach_W, b.radius, b.score, c.attempts});
      }
      d.suggested = suggested;
      const PickOrder order = options.choose(d);
      return PickChoice{order.track, Eigen::Vector2d(order.offset_rad[0], order.offset_rad[1])};
    };
  }
  if (options.status) options.status("episode " + std::to_string(index) + ": scanning");
  loop.Run(callbacks);
  logger.Finish();
  if (options.ended) options.ended(decision());
  scene.world.SetStepObserver({});

  const Matches matches = MatchEstimates(loop, start.p_WF);
  std::vector<int> ids;
  for (const Fruit& f : scene.orchard.fruits) ids.push_back(f.id);
  for (int i : judged) out.fruits.push_back(RecordFruit(i, index, scene, s, start, matches, logger.log(), ids));
  out.false_positives = matches.false_positives;
  out.branch_collisions = logger.branch_collisions();
  out.leaf_contacts = logger.leaf_contacts();
  out.attempts = logger.attempts();
  out.hit_time_limit = !loop.timed_out().empty();
  if (recorder) {
    recorder->Finish();
    loop.map().Write(recorder->Name("_map", ".bt"));
  }
  out.sim_time_s = scene.world.time();
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  for (size_t k = 0; k < kStages; ++k) out.wall_stage_s[k] = ThreadStageTimes()[k] - stages0[k];
  if (log_out) *log_out = logger.log();
  return out;
}

std::uint64_t EpisodeSeed(std::uint64_t seed, int index) {
  return index == 0 ? seed : Rng(seed, "episode_" + std::to_string(index)).NextU64();
}

EpisodeRunner::EpisodeRunner(Scenario scenario) : scenario_(std::move(scenario)) {}
EpisodeRunner::~EpisodeRunner() = default;

EpisodeResult EpisodeRunner::Run(int index, const EpisodeOptions& options) {
  return RunEpisode(scenario_, index, renderer_, options);
}

nlohmann::json FruitRecord::ToJson() const {
  return {{"id", id},
          {"episode", episode},
          {"outcome", ToString(outcome)},
          {"detail", detail},
          {"reachable", reachable},
          {"pre_grasp_reachable", pre_grasp_reachable},
          {"detected", detected},
          {"in_bin", in_bin},
          {"centre_error_cm", centre_error_cm},
          {"orientation_error_deg", orientation_error_deg},
          {"distance_m", distance_m},
          {"height_m", height_m},
          {"occlusion", hidden_fraction},
          {"cycle_time_s", cycle_time_s}};
}

namespace {

template <typename E>
E GetEnum(const nlohmann::json& j, const char* key) {
  const std::string name = JsonGet<std::string>(j, key);
  E e{};
  if (!ParseEnum(name, e)) throw std::invalid_argument(std::string("key '") + key + "': unknown value '" + name + "'");
  return e;
}

}  // namespace

FruitRecord FruitRecord::FromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("a fruit is not a JSON object");
  FruitRecord r;
  r.id = JsonGet<int>(j, "id");
  r.episode = JsonGet<int>(j, "episode");
  r.outcome = GetEnum<FruitOutcome>(j, "outcome");
  r.detail = JsonGet<std::string>(j, "detail");
  r.reachable = JsonGet<bool>(j, "reachable");
  r.pre_grasp_reachable = JsonGet<bool>(j, "pre_grasp_reachable");
  r.detected = JsonGet<bool>(j, "detected");
  r.in_bin = JsonGet<bool>(j, "in_bin");
  r.centre_error_cm = JsonGet<double>(j, "centre_error_cm");
  r.orientation_error_deg = JsonGet<double>(j, "orientation_error_deg");
  r.distance_m = JsonGet<double>(j, "distance_m");
  r.height_m = JsonGet<double>(j, "height_m");
  r.hidden_fraction = JsonGet<double>(j, "occlusion");
  r.cycle_time_s = JsonGet<double>(j, "cycle_time_s");
  return r;
}

nlohmann::json StagesToJson(const StageTimes& t, double wall_time_s) {
  nlohmann::json j = nlohmann::json::object();
  double counted = 0.0;
  for (Stage s : EnumValues<Stage>()) {
    j[ToString(s)] = t[static_cast<size_t>(s)];
    if (s != Stage::kCollision) counted += t[static_cast<size_t>(s)];  // collision checks lie within others
  }
  j["other"] = std::max(0.0, wall_time_s - counted);
  return j;
}

StageTimes StagesFromJson(const nlohmann::json& j) {
  StageTimes t{};
  for (Stage s : EnumValues<Stage>()) t[static_cast<size_t>(s)] = JsonGet<double>(j, ToString(s));
  return t;
}

nlohmann::json EpisodeResult::ToJson() const {
  nlohmann::json fruit = nlohmann::json::array();
  for (const FruitRecord& f : fruits) fruit.push_back(f.ToJson());
  return {{"episode", episode},         {"seed", seed},
          {"status", ToString(status)},   {"reason", reason},
          {"fruits", fruit},            {"false_positives", false_positives},
          {"branch_collisions", branch_collisions}, {"leaf_contacts", leaf_contacts},
          {"sim_time_s", sim_time_s},   {"wall_time_s", wall_time_s},
          {"wall_stage_s", StagesToJson(wall_stage_s, wall_time_s)},
          {"hit_time_limit", hit_time_limit}, {"attempts", attempts}};
}

EpisodeResult EpisodeResult::FromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("an episode is not a JSON object");
  EpisodeResult r;
  r.episode = JsonGet<int>(j, "episode");
  r.seed = JsonGet<std::uint64_t>(j, "seed");
  r.status = GetEnum<EpisodeStatus>(j, "status");
  r.reason = JsonGet<std::string>(j, "reason");
  for (const nlohmann::json& f : JsonGet<nlohmann::json>(j, "fruits")) r.fruits.push_back(FruitRecord::FromJson(f));
  r.false_positives = JsonGet<int>(j, "false_positives");
  r.branch_collisions = JsonGet<int>(j, "branch_collisions");
  r.leaf_contacts = JsonGet<int>(j, "leaf_contacts");
  r.sim_time_s = JsonGet<double>(j, "sim_time_s");
  r.wall_time_s = JsonGet<double>(j, "wall_time_s");
  // Rows written before the profile existed have none.
  if (j.contains("wall_stage_s")) r.wall_stage_s = StagesFromJson(JsonGet<nlohmann::json>(j, "wall_stage_s"));
  r.hit_time_limit = JsonGet<bool>(j, "hit_time_limit");
  r.attempts = JsonGet<nlohmann::json>(j, "attempts");
  return r;
}

}  // namespace pomona
