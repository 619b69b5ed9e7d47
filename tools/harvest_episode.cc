#include "tools/harvest_episode.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "common/grasp_geometry.h"
#include "common/rng.h"
#include "perception/perception.h"
#include "planning/harvest_loop.h"
#include "planning/motion_planner.h"
#include "planning/pick_geometry.h"
#include "planning/urdf_loader.h"
#include "sim/camera_rig.h"
#include "sim/d435_noise.h"
#include "sim/image_io.h"
#include "sim/labels.h"
#include "sim/orchard_generator.h"
#include "sim/renderer.h"
#include "tools/oracle_pick.h"
#include "tools/reachability.h"

namespace pomona {
namespace {

constexpr double kMatchDistance = 0.05;  // m, an estimate this close to a fruit's centre is it

// The simulated robot as the harvest loop sees it: frames get D435 noise and, for oracle
// perception, the ground truth of the fruit they show.
class SimHarvestRobot : public Robot {
 public:
  SimHarvestRobot(SimRobot& robot, const World& world, const Orchard& orchard, const Scenario& s,
                  std::uint64_t seed)
      : robot_(robot), world_(world), orchard_(orchard), s_(s), noise_(seed, "harvest_sensor") {}
  Eigen::VectorXd JointPositions() const override { return robot_.JointPositions(); }
  void Execute(const JointTrajectory& t) override { robot_.Execute(t); }
  bool ExecuteGuarded(const JointTrajectory& t, double force_n) override { return robot_.ExecuteGuarded(t, force_n); }
  void SetGripper(GripperCommand command, double settle_s) override { robot_.SetGripper(command, settle_s); }
  GraspState grasp_state() const override { return robot_.grasp_state(); }
  RgbdFrame Capture(const std::string& camera) override {
    RgbdFrame frame = robot_.Capture(camera);
    if (s_.perception.kind == "oracle") {
      std::vector<Eigen::Vector3d> centres;
      for (int i = 0; i < world_.fruit_count(); ++i) centres.push_back(world_.FruitPosition(i));
      for (const FruitLabel& l : LabelFrame(frame, orchard_, centres)) {
        frame.truth.push_back({l.id, l.centre_world, orchard_.fruits[l.id - 1].radius, l.grasp.approach_world});
      }
    }
    frame.depth = ApplyD435Noise(frame, s_.sensor, noise_);
    return frame;
  }

 private:
  SimRobot& robot_;
  const World& world_;
  const Orchard& orchard_;
  const Scenario& s_;
  Rng noise_;
};

// What happened to the fruit a pick aimed at.
struct PickInfo {
  bool executed = false;
  bool collided = false;
  std::string collision;           // what struck what, when collided
  bool held = false;               // the loop reported it picked (held over the bin)
  std::string planning_failure;    // last planning status when not executed
};

// Overview video with the planned tool path drawn, wrist views of each pick.
class Recorder {
 public:
  Recorder(const std::string& dir, int episode, SimRobot& robot, const Ur5Ik& ik, const Eigen::Isometry3d& X_WB)
      : dir_(dir), episode_(episode), robot_(robot), ik_(ik), X_WB_(X_WB) {
    std::filesystem::create_directories(dir_);
  }
  // The overview camera's view with the planned tool path drawn (yellow), BGR.
  cv::Mat Overview() {
    const RgbdFrame f = robot_.Capture("overview");
    cv::Mat bgr;
    cv::cvtColor(cv::Mat(f.rgb.height, f.rgb.width, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data.data())), bgr,
                 cv::COLOR_RGB2BGR);
    const Eigen::Isometry3d X_CW = f.X_WC.inverse();
    std::vector<cv::Point> line;
    for (const Vector6d& q : path_) {
      const Eigen::Vector3d p_C = X_CW * (X_WB_ * ik_.Forward(q).translation());
      if (p_C.z() <= 0.05) continue;
      const Eigen::Vector2d uv = f.intrinsics.Project(p_C);
      line.emplace_back(static_cast<int>(uv.x()), static_cast<int>(uv.y()));
    }
    if (line.size() > 1) cv::polylines(bgr, line, false, cv::Scalar(40, 220, 255), 2, cv::LINE_AA);
    return bgr;
  }
  void Frame() {
    const cv::Mat bgr = Overview();
    if (!video_.isOpened()) {
      const std::string path = Name("", ".mp4");
      video_.open(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 10.0, bgr.size());
      if (!video_.isOpened()) throw std::runtime_error("--record: cannot write the video " + path);
    }
    video_.write(bgr);
  }
  // The overview with the path as a PNG at the start of a pick, the wrist camera's at the fruit.
  void PickStart(int pick) {
    cv::Mat rgb;
    cv::cvtColor(Overview(), rgb, cv::COLOR_BGR2RGB);
    Image<std::uint8_t> image(rgb.cols, rgb.rows, 3);
    std::copy(rgb.data, rgb.data + image.data.size(), image.data.begin());
    WriteRgbPng(Name(PickName(pick) + "_overview", ".png"), image);
  }
  void Grasping(int pick) { Still("wrist", PickName(pick) + "_wrist"); }
  static std::string PickName(int pick) {
    char what[32];
    std::snprintf(what, sizeof(what), "_pick_%02d", pick);
    return what;
  }
  void Path(const std::vector<Vector6d>& path) { path_ = path; }
  // A camera's view as a PNG named episode_<e><what>.png.
  void Still(const std::string& camera, const std::string& what) { WriteRgbPng(Name(what, ".png"), robot_.Capture(camera).rgb); }
  std::string Name(const std::string& what, const std::string& ext) const {
    return (std::filesystem::path(dir_) / ("episode_" + std::to_string(episode_) + what + ext)).string();
  }

 private:
  std::string dir_;
  int episode_;
  SimRobot& robot_;
  const Ur5Ik& ik_;
  Eigen::Isometry3d X_WB_;
  cv::VideoWriter video_;
  std::vector<Vector6d> path_;
};

}  // namespace

std::uint64_t EpisodeSeed(std::uint64_t seed, int index) {
  return index == 0 ? seed : Rng(seed, "episode_" + std::to_string(index)).NextU64();
}

nlohmann::json FruitRecord::ToJson() const {
  return {{"id", id},
          {"episode", episode},
          {"outcome", outcome},
          {"detail", detail},
          {"reachable", reachable},
          {"pre_grasp_reachable", pre_grasp_reachable},
          {"detected", detected},
          {"in_bin", in_bin},
          {"centre_error_cm", centre_error_cm},
          {"orientation_error_deg", orientation_error_deg},
          {"distance_m", distance_m},
          {"occlusion", occlusion},
          {"cycle_time_s", cycle_time_s}};
}

nlohmann::json EpisodeResult::ToJson() const {
  nlohmann::json fruit = nlohmann::json::array();
  for (const FruitRecord& f : fruits) fruit.push_back(f.ToJson());
  return {{"episode", episode},         {"seed", seed},
          {"fruits", fruit},            {"false_positives", false_positives},
          {"branch_collisions", branch_collisions}, {"leaf_contacts", leaf_contacts},
          {"sim_time_s", sim_time_s},   {"wall_time_s", wall_time_s},
          {"hit_time_limit", hit_time_limit}, {"attempts", attempts}};
}

EpisodeResult RunEpisode(const Scenario& s, int index, std::unique_ptr<Renderer>& renderer,
                         const EpisodeOptions& options) {
  const auto wall0 = std::chrono::steady_clock::now();
  auto status = [&](const std::string& line) {
    if (options.status) options.status(line);
  };
  EpisodeResult out;
  out.episode = index;
  out.seed = EpisodeSeed(s.seed, index);
  // The planners' random numbers from the episode's own seed, not from where the episodes before
  // it left them: an episode gives what it gives alone (pomona run --seed SEED --episodes 1).
  MotionPlanner::Seed(out.seed);
  const Orchard orchard = GenerateOrchard(s.orchard, out.seed);
  World world(orchard, s.physics);
  const RobotModel model = LoadUrdfFile(Ur5UrdfPath());
  const Ur5Ik ik;
  const Eigen::Isometry3d X_WB = ArmBasePose(s);
  SimRobot robot(world, model, X_WB, s.gripper, HomeConfiguration(ik), MastMount(s));
  world.Step(static_cast<int>(0.5 * s.physics.rate_hz));
  if (!renderer) renderer = std::make_unique<Renderer>();
  SetScenarioCameras(robot, *renderer, orchard, s);

  // The fruit in the workspace, where they hang now, and how the base camera sees them.
  const std::vector<int> workspace = FruitIndicesWithinReach(orchard, s.robot);
  std::vector<Eigen::Vector3d> start(orchard.fruits.size());
  for (size_t i = 0; i < orchard.fruits.size(); ++i) start[i] = world.FruitPosition(static_cast<int>(i));
  std::map<int, FruitLabel> base_view;
  for (const FruitLabel& l : LabelFrame(robot.Capture("base"), orchard, start)) base_view[l.id - 1] = l;

  // Reachability, for reporting only: the true grasp of each fruit in reach.
  const RobotBase base = RobotBaseShapes(X_WB.translation().z(), MastMount(s));
  std::map<int, Reachability::Result> reachable;
  {
    Reachability check(model, orchard, X_WB, base, s.map.resolution, s.planner.padding_m, s.gripper.open_angle_rad);
    const Eigen::Isometry3d X_BW = X_WB.inverse();
    const Vector6d home = HomeConfiguration(ik);
    for (int i : workspace) {
      const Fruit& f = orchard.fruits[i];
      const GraspLabel g = GroundTruthGrasp(orchard, start[i], f.radius, BaseCameraPose(s));
      reachable[i] = check.Check(X_BW * start[i], X_BW.linear() * g.approach_world, f.radius, home);
    }
  }

  Perception perception = MakePerception(s.perception, Rng(out.seed, "perception").NextU64());
  SimHarvestRobot port(robot, world, orchard, s, out.seed);
  HarvestLoop loop(port, *perception.detector, *perception.estimator, model, ik, s, HarvestSetup{X_WB, base});
  std::unique_ptr<Recorder> recorder;
  if (!options.record_dir.empty()) {
    recorder = std::make_unique<Recorder>(options.record_dir, index, robot, ik, X_WB);
    const int every = std::max(1, static_cast<int>(std::lround(s.physics.rate_hz / 10.0)));
    world.SetStepObserver([&recorder, every, n = 0](double) mutable {
      if (n++ % every == 0) recorder->Frame();
    });
  }

  std::map<int, PickInfo> picks;  // by fruit index
  std::map<int, double> cycle_end;
  int target = -1, pick_count = 0;
  struct Interval {
    double start, end;
    int fruit;  // the pick's target (index), -1 if none
  };
  std::vector<Interval> pick_times;
  double last_end = world.time();
  auto nearest_attached = [&](const Eigen::Vector3d& c) {
    int best = -1;
    double best_d = kMatchDistance;
    for (int i = 0; i < world.fruit_count(); ++i) {
      const double d = (world.FruitPosition(i) - c).norm();
      if (world.IsAttached(i) && d < best_d) best = i, best_d = d;
    }
    return best;
  };
  // Counts the contacts since the last call and returns them.
  auto tally_contacts = [&] {
    const RobotContacts c = robot.contacts();
    out.leaf_contacts += c.leaf_steps;
    out.branch_collisions += c.max_wood_impulse > kCollisionImpulse;
    robot.ResetContacts();
    return c;
  };
  double grasp_time = 0.0;  // of the pick under way
  HarvestLoop::Callbacks cb;
  cb.clock = [&] { return world.time(); };
  int base_frames = 0;
  cb.frame = [&](const RgbdFrame& f) {
    if (f.camera != "base" || !recorder) return;
    // The scan's, then each rescan's (episode_<e>_base_view_2.png, ...).
    ++base_frames;
    recorder->Still("base", "_base_view" + (base_frames > 1 ? "_" + std::to_string(base_frames) : std::string()));
  };
  cb.pick_start = [&](const PickAttempt& a) {
    tally_contacts();  // the moves before this pick
    target = nearest_attached(a.estimate.centre_W);
    pick_times.push_back({world.time(), 1e18, target});
    grasp_time = 1e18;
    ++pick_count;
    status("episode " + std::to_string(index) + ": pick " + std::to_string(pick_count) +
           (target >= 0 ? " (fruit " + std::to_string(orchard.fruits[target].id) + ")" : " (no fruit there)"));
    if (recorder) {
      recorder->Path(a.path);
      recorder->PickStart(pick_count);
    }
  };
  cb.rescan = [&] { status("episode " + std::to_string(index) + ": looking again for fruit no view found"); };
  cb.grasping = [&] {
    grasp_time = world.time();
    if (recorder) recorder->Grasping(pick_count);
  };
  cb.pick_end = [&](const PickAttempt& a) {
    const int aimed = a.status == "picked" || a.status == "not_held" ? target : nearest_attached(a.estimate.centre_W);
    out.attempts.push_back({{"fruit", aimed >= 0 ? orchard.fruits[aimed].id : 0},
                            {"attempt", a.attempt},
                            {"status", a.status},
                            {"detail", a.detail},
                            {"time_s", world.time()},
                            {"phase_s", a.phase_s}});
    // A pick that gave up after a protective stop moved too: what it struck is its own.
    const bool closed = a.status == "picked" || a.status == "not_held";
    if (closed || (target >= 0 && a.phase_s.count("back_out"))) {
      pick_times.back().end = world.time();
      const RobotContacts c = tally_contacts();
      if (target >= 0) {
        PickInfo& p = picks[target];
        const bool collided = c.max_wood_impulse > kCollisionImpulse;
        p.executed = p.executed || closed || collided;
        if (!closed) p.planning_failure = a.status;
        if (collided && !p.collided) {
          p.collided = true;
          char what[320];
          // Whether the planner knew of what was struck: the nearest occupied leaf of the map.
          double known = std::numeric_limits<double>::infinity();
          for (const Eigen::Vector3d& o : loop.map().OccupiedCentres()) known = std::min(known, (o - c.worst_point).norm());
          const char* phase = c.worst_time_s < grasp_time ? "on the way in" : "after closing (pull, carry or release)";
          std::snprintf(what, sizeof what,
                        "%s struck %s %s (%.2f N s) at (%.2f, %.2f, %.2f) m, %.0f mm from the fruit centre, %.0f mm from "
                        "the nearest map obstacle, in %s space",
                        c.worst_part.c_str(), c.worst_struck.c_str(), phase, c.max_wood_impulse, c.worst_point.x(),
                        c.worst_point.y(), c.worst_point.z(), 1000.0 * (c.worst_point - a.estimate.centre_W).norm(),
                        1000.0 * known, loop.map().Observed(c.worst_point) ? "observed" : "unseen");
          p.collision = what;
        }
        p.held = p.held || a.status == "picked";
        cycle_end[target] = world.time() - last_end;
      }
      last_end = world.time();
      target = -1;
    } else {
      const int i = nearest_attached(a.estimate.centre_W);
      if (i >= 0) picks[i].planning_failure = a.status == "lost" ? "not_detected" : a.status;
    }
  };
  status("episode " + std::to_string(index) + ": scanning");
  loop.Run(cb);
  tally_contacts();
  world.SetStepObserver({});
  out.hit_time_limit = !loop.timed_out().empty();

  // Each estimate to the fruit it was of (the nearest within kMatchDistance at the start).
  std::map<int, GraspEstimate> best;
  for (const auto& [track, e] : loop.seen()) {
    int match = -1;
    double match_d = kMatchDistance;
    for (size_t i = 0; i < start.size(); ++i) {
      const double d = (start[i] - e.centre_W).norm();
      if (d < match_d) match = static_cast<int>(i), match_d = d;
    }
    if (match < 0) {
      ++out.false_positives;
    } else if (!best.count(match) || e.view_distance_m < best[match].view_distance_m) {
      best[match] = e;
    }
  }
  std::vector<bool> timed_out(orchard.fruits.size(), false);
  for (const GraspEstimate& e : loop.timed_out()) {
    for (size_t i = 0; i < start.size(); ++i) {
      if ((start[i] - e.centre_W).norm() < kMatchDistance) timed_out[i] = true;
    }
  }

  for (int i : workspace) {
    const Fruit& f = orchard.fruits[i];
    FruitRecord r;
    r.id = f.id;
    r.episode = index;
    r.reachable = reachable[i].grasp;
    r.pre_grasp_reachable = reachable[i].pre_grasp;
    r.distance_m = (start[i] - BaseCameraPose(s).translation()).norm();
    if (base_view.count(i)) r.occlusion = 1.0 - base_view[i].occlusion;
    if (best.count(i)) {
      const GraspEstimate& e = best[i];
      r.detected = true;
      r.centre_error_cm = 100.0 * (e.centre_W - start[i]).norm();
      Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
      X_WC.translation() = e.camera_W;
      r.orientation_error_deg = ApproachAngleDeg(e.approach_W, GroundTruthGrasp(orchard, start[i], f.radius, X_WC).approach_world);
    }
    const bool in_bin = robot.bin().contains(world.FruitPosition(i));
    r.in_bin = in_bin;
    const bool detached = !world.IsAttached(i);
    const auto p = picks.find(i);
    const bool executed = p != picks.end() && p->second.executed;
    if (executed && p->second.collided) {
      r.outcome = "collision";
      r.detail = p->second.collision;
    } else if (in_bin && executed) {
      r.outcome = "harvested";
      r.cycle_time_s = cycle_end[i];
    } else if (executed && detached) {
      r.outcome = p->second.held ? "dropped" : "slip";
      const Eigen::Vector3d at = world.FruitPosition(i);
      char where[96];
      std::snprintf(where, sizeof where, " (it lies at (%.2f, %.2f, %.2f) m)", at.x(), at.y(), at.z());
      r.detail = std::string(p->second.held ? "held over the bin, not in it at the end"
                                            : "came off the stem but not with the gripper") + where;
    } else if (executed) {
      r.outcome = StillAttachedOutcome(world.stem_peak(i), s.orchard.stem);
    } else if (detached) {
      r.outcome = "dropped";
      r.detail = "fell while the arm moved between picks";
      for (const Detachment& d : world.detachments()) {
        if (d.fruit != i) continue;
        for (const Interval& t : pick_times) {
          if (d.time_s >= t.start && d.time_s <= t.end) {
            r.detail = t.fruit >= 0 ? "knocked off during the pick of fruit " + std::to_string(orchard.fruits[t.fruit].id)
                                    : "knocked off during a pick";
          }
        }
        char load[96];
        std::snprintf(load, sizeof load, " (%s: %.1f N pull, %.3f N m twist, %.3f N m bend)", d.cause.c_str(),
                      d.load.tension_n, d.load.twist_nm, d.load.bend_nm);
        r.detail += load;
      }
    } else if (!r.detected) {
      r.outcome = "not_detected";
    } else if (timed_out[i]) {
      r.outcome = "timeout";
    } else if (p != picks.end() && !p->second.planning_failure.empty()) {
      r.outcome = p->second.planning_failure;
    } else {
      r.outcome = "no_ik";  // detected, but its estimate lies beyond the arm's reach
    }
    out.fruits.push_back(r);
  }
  if (recorder) loop.map().Write(recorder->Name("_map", ".bt"));
  out.sim_time_s = world.time();
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace pomona
