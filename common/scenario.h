#pragma once

// The scenario: everything one run needs, as plain structs with defaults. Units are SI
// (metres, seconds, kilograms, newtons, radians unless a key says _deg). Defaults come from
// ../shared/FACTS.md where a figure exists there; figures marked "unconfirmed" are defaults only.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/config.h"

namespace pomona {

struct TreeConfig {
  Interval height_m{3.0, 3.5};           // tall spindle 3 - 3.7 m (FACTS: orchards)
  double trunk_radius_m = 0.035;         // leader radius at the ground
  double tip_radius_m = 0.008;           // leader radius at the top
  double first_lateral_height_m = 0.6;   // lowest lateral (fruit at least 0.6 m up, FACTS)
  int laterals_min = 14;
  int laterals_max = 20;
  Interval lateral_length_m{0.25, 0.45};  // spindle laterals are short (canopy ~0.9 m deep)
  double lateral_radius_ratio = 0.45;     // lateral base radius / leader radius at its height
  double lateral_taper = 0.35;            // lateral tip radius / base radius
  Interval lateral_droop_deg{-10.0, 25.0};  // downward pitch of laterals
  double segment_length_m = 0.15;         // capsule length used to discretise branches
  double crookedness_deg = 6.0;           // random bend between consecutive segments

  template <class V>
  void Visit(V& v) {
    v.Field("height_m", height_m, Range{0.5, 8.0});
    v.Field("trunk_radius_m", trunk_radius_m, Range{0.005, 0.3});
    v.Field("tip_radius_m", tip_radius_m, Range{0.002, 0.3});
    v.Field("first_lateral_height_m", first_lateral_height_m, Range{0.1, 5.0});
    v.Field("laterals_min", laterals_min, Range{0, 200});
    v.Field("laterals_max", laterals_max, Range{0, 200});
    v.Field("lateral_length_m", lateral_length_m, Range{0.05, 3.0});
    v.Field("lateral_radius_ratio", lateral_radius_ratio, Range{0.05, 1.0});
    v.Field("lateral_taper", lateral_taper, Range{0.05, 1.0});
    v.Field("lateral_droop_deg", lateral_droop_deg, Range{-60.0, 80.0});
    v.Field("segment_length_m", segment_length_m, Range{0.02, 1.0});
    v.Field("crookedness_deg", crookedness_deg, Range{0.0, 45.0});
  }
};

struct TrellisConfig {
  double post_spacing_m = 4.0;           // a post every 3 - 4 trees
  double post_radius_m = 0.05;
  double post_height_m = 3.3;
  std::vector<double> wire_heights_m{0.8, 1.5, 2.2, 2.9};  // 3 - 4 wires (FACTS: orchards)
  double wire_radius_m = 0.0015;
  double v_angle_deg = 15.0;             // v_trellis: lean of each side from vertical

  template <class V>
  void Visit(V& v) {
    v.Field("post_spacing_m", post_spacing_m, Range{0.5, 30.0});
    v.Field("post_radius_m", post_radius_m, Range{0.01, 0.3});
    v.Field("post_height_m", post_height_m, Range{0.5, 8.0});
    v.Field("wire_heights_m", wire_heights_m, Range{0.1, 8.0});
    v.Field("wire_radius_m", wire_radius_m, Range{0.0005, 0.02});
    v.Field("v_angle_deg", v_angle_deg, Range{0.0, 40.0});
  }
};

struct FruitConfig {
  int per_tree = 40;
  Interval diameter_m{0.065, 0.085};     // 60 - 90 mm (FACTS: apples)
  double density_kg_m3 = 830.0;          // mass from size; gives ~130 - 300 g (unconfirmed)
  double clustering = 0.3;               // probability that a fruit joins the previous spur
  int max_cluster = 3;                   // fruit per spur at most
  double red = 0.6;                      // colour mix, normalised: red, bicolour, green
  double bicolour = 0.3;
  double green = 0.1;
  double clearance_m = 0.005;            // free gap to wood, wire and other fruit at rest

  template <class V>
  void Visit(V& v) {
    v.Field("per_tree", per_tree, Range{0, 1000});
    v.Field("diameter_m", diameter_m, Range{0.02, 0.15});
    v.Field("density_kg_m3", density_kg_m3, Range{100.0, 2000.0});
    v.Field("clustering", clustering, Range{0.0, 1.0});
    v.Field("max_cluster", max_cluster, Range{1, 10});
    v.Field("red", red, Range{0.0, 1.0});
    v.Field("bicolour", bicolour, Range{0.0, 1.0});
    v.Field("green", green, Range{0.0, 1.0});
    v.Field("clearance_m", clearance_m, Range{0.0, 0.1});
  }
};

struct StemConfig {
  Interval length_m{0.015, 0.040};       // FACTS: apples
  Interval diameter_m{0.002, 0.003};
  Interval pull_threshold_n{28.0, 47.0};  // straight pull (FACTS: MSU thesis 2022)
  Interval twist_threshold_nm{0.05, 0.26};
  // Bending moment at the abscission layer that detaches a fruit on its own; a lift bends the
  // stem there, which is why lift-and-twist needs less force than a straight pull (unconfirmed).
  Interval bend_threshold_nm{0.3, 0.6};
  // The stem is a hinge at the abscission point: a fruit pushed sideways swings on it against a
  // weak spring (and gravity) until the stem lies bent over at bend_limit_deg; only a push
  // beyond that stop loads the abscission layer in bending (unconfirmed).
  double bend_limit_deg = 45.0;
  double bend_stiffness_nm_per_rad = 0.05;
  // Torsional stiffness: the twist threshold is reached after twist_threshold / this radians
  // (a brushed fruit turns a little on its stem instead of snapping off at the first touch).
  double twist_stiffness_nm_per_rad = 0.5;

  template <class V>
  void Visit(V& v) {
    v.Field("length_m", length_m, Range{0.002, 0.2});
    v.Field("diameter_m", diameter_m, Range{0.0005, 0.02});
    v.Field("pull_threshold_n", pull_threshold_n, Range{0.1, 500.0});
    v.Field("twist_threshold_nm", twist_threshold_nm, Range{0.001, 50.0});
    v.Field("bend_threshold_nm", bend_threshold_nm, Range{0.001, 50.0});
    v.Field("bend_limit_deg", bend_limit_deg, Range{0.0, 85.0});
    v.Field("bend_stiffness_nm_per_rad", bend_stiffness_nm_per_rad, Range{0.0, 100.0});
    v.Field("twist_stiffness_nm_per_rad", twist_stiffness_nm_per_rad, Range{0.0, 100.0});
  }
};

struct LeafConfig {
  // Leaves per metre of modelled branch; they stand for the leaves of the shoots and spurs that
  // are not modelled as wood, so they spread up to petiole_m.hi from the axis (unconfirmed).
  double per_metre = 120.0;
  Interval length_m{0.05, 0.10};         // FACTS: apples (unconfirmed)
  double width_ratio = 0.45;             // leaf width / length
  double thickness_m = 0.001;            // collider thickness
  Interval petiole_m{0.01, 0.12};        // distance of a leaf's base from the branch surface
  // One-sided leaf area per metre of row, m^2 (0: per_metre alone decides); when set, per_metre
  // is scaled to give it. Spindle and V-trellis orchards of WA 38 were managed to a leaf area
  // index of 1.2 - 2.0 (Agronomy 2020, 10(5), 689; not in FACTS: unconfirmed), 4 - 7 m^2 per
  // metre of a row 3.5 m from the next; paper_fankhauser's 120 leaves per metre give 1.4 - 2.0.
  double area_per_metre_m2 = 0.0;
  // Leaves per cluster: 1 scatters them one by one along the wood; more grows rosettes of about
  // that many (a third either way) at the tips of spurs and short shoots, as fruiting wood carries
  // them (rosettes of 5 - 8 on spurs: unconfirmed). The leaf count per metre is the same.
  int cluster_leaves = 1;

  template <class V>
  void Visit(V& v) {
    v.Field("per_metre", per_metre, Range{0.0, 500.0});
    v.Field("cluster_leaves", cluster_leaves, Range{1, 20});
    v.Field("length_m", length_m, Range{0.005, 0.5});
    v.Field("width_ratio", width_ratio, Range{0.05, 2.0});
    v.Field("thickness_m", thickness_m, Range{0.0001, 0.01});
    v.Field("petiole_m", petiole_m, Range{0.0, 0.2});
    v.Field("area_per_metre_m2", area_per_metre_m2, Range{0.0, 50.0});
  }
};

struct OrchardConfig {
  std::string architecture = "tall_spindle";  // tall_spindle | planar_wall | v_trellis
  int trees = 1;
  double spacing_m = 1.0;                // in-row spacing 0.9 - 1.2 m (FACTS: orchards)
  double canopy_depth_m = 0.9;           // across the row
  TreeConfig tree;
  TrellisConfig trellis;
  FruitConfig fruit;
  StemConfig stem;
  LeafConfig leaves;

  template <class V>
  void Visit(V& v) {
    v.Field("architecture", architecture, {"tall_spindle", "planar_wall", "v_trellis"});
    v.Field("trees", trees, Range{1, 200});
    v.Field("spacing_m", spacing_m, Range{0.2, 10.0});
    v.Field("canopy_depth_m", canopy_depth_m, Range{0.1, 5.0});
    v.Section("tree", tree);
    v.Section("trellis", trellis);
    v.Section("fruit", fruit);
    v.Section("stem", stem);
    v.Section("leaves", leaves);
  }
};

// Robot placement. The row runs along x with its trunks on y = 0; the robot stands on the -y side
// facing +y.
struct RobotConfig {
  double x_m = 0.0;                      // position along the row
  double row_distance_m = 1.0;           // arm base to the row's near face (ArmDistanceFromTrunks)
  double arm_height_m = 1.3;             // arm base (shoulder axis foot) above the ground
  double reach_m = 0.85;                 // UR5 reach (FACTS: UR5)

  template <class V>
  void Visit(V& v) {
    v.Field("x_m", x_m, Range{-100.0, 100.0});
    v.Field("row_distance_m", row_distance_m, Range{0.2, 5.0});
    v.Field("arm_height_m", arm_height_m, Range{0.0, 4.0});
    v.Field("reach_m", reach_m, Range{0.1, 3.0});
  }
};

// The soft gripper (unconfirmed defaults: a silicone pad on apple skin, a small pneumatic grip).
struct GripperConfig {
  double pad_friction = 1.0;   // friction coefficient of the finger pads on fruit
  double grip_force_n = 15.0;  // force each finger pushes with before its motor stalls
  // Proximal finger angle when open (negative: outwards), rad; the fingertips then stand about
  // 40 + 100 sin(-angle) mm from the gripper's axis.
  double open_angle_rad = -0.2;
  // Proximal finger angle at a release: the fingers' full range. At open_angle_rad the largest
  // fruit (radius 40 mm and more) stay wedged between two fingers over the bin.
  double release_angle_rad = -0.35;

  template <class V>
  void Visit(V& v) {
    v.Field("pad_friction", pad_friction, Range{0.0, 3.0});
    v.Field("grip_force_n", grip_force_n, Range{0.1, 200.0});
    v.Field("open_angle_rad", open_angle_rad, Range{-0.35, 0.0});
    v.Field("release_angle_rad", release_angle_rad, Range{-0.35, 0.0});
  }
};

struct CameraConfig {
  int width = 640;
  int height = 480;
  double hfov_deg = 69.0;                // D435 colour FOV about 69 x 42 deg (FACTS: D435)
  // Base camera: position in the robot base frame (x along the row, y towards the trees, z up)
  // and downward tilt; it looks towards the row. (The wrist camera's mount is on the flange.)
  // Beside the arm (on the bin's side): the shoulder, in front of a camera behind it, hid the
  // middle of the canopy.
  std::vector<double> mount_xyz_m{-0.35, -0.35, 1.45};
  double tilt_deg = 5.0;

  template <class V>
  void Visit(V& v) {
    v.Field("width", width, Range{16, 4096});
    v.Field("height", height, Range{16, 4096});
    v.Field("hfov_deg", hfov_deg, Range{10.0, 170.0});
    v.Field("mount_xyz_m", mount_xyz_m, Range{-5.0, 5.0});
    v.Field("tilt_deg", tilt_deg, Range{-89.0, 89.0});
  }
};

// The colour sensor after the D435's RGB camera (sim/colour_camera.h), applied to the render's
// linear light. Off: the render's own sRGB image at render.exposure, as a fixed-exposure camera
// would give. On: the camera meters the whole frame, so a bright sky or sunlit leaves darken the
// canopy as in the field (FACTS: field photographs). Figures marked unconfirmed are defaults only.
struct ColourSensorConfig {
  bool enabled = false;
  // Auto-exposure: exposure time then analogue gain bring the frame's mean linear luminance to
  // ae_target; past max_exposure_s x max_gain the frame stays dark (dusk).
  // Set so that field-condition frames of paper_fankhauser (seed 2024) have the luminance of the
  // field photographs in FACTS (a figure for the D435's own set point is not known: unconfirmed).
  double ae_target = 0.1;
  double min_exposure_s = 0.0001;
  double max_exposure_s = 0.0333;        // one frame at 30 fps
  double max_gain = 8.0;                 // unconfirmed
  double base_exposure_s = 0.004;        // exposure time at which the render's light is 1x
  double awb_strength = 0.8;             // grey-world white balance, 0 = none, 1 = full
  double full_well_e = 4000.0;           // electrons at a linear value of 1 at base gain (unconfirmed)
  double read_noise_e = 4.0;             // unconfirmed
  bool noise = true;                     // shot and read noise
  double vignetting = 0.3;               // relative fall-off at the image corners
  double focus_m = 0.8;                  // fixed focus distance
  double defocus_px = 1.5;               // blur radius, px, per dioptre from the focus (unconfirmed)
  bool motion_blur = true;               // from the camera's speed during the exposure
  int jpeg_quality = 90;                 // 0 = no compression

  template <class V>
  void Visit(V& v) {
    v.Field("enabled", enabled);
    v.Field("ae_target", ae_target, Range{0.005, 1.0});
    v.Field("min_exposure_s", min_exposure_s, Range{1e-6, 1.0});
    v.Field("max_exposure_s", max_exposure_s, Range{1e-6, 1.0});
    v.Field("max_gain", max_gain, Range{1.0, 256.0});
    v.Field("base_exposure_s", base_exposure_s, Range{1e-6, 1.0});
    v.Field("awb_strength", awb_strength, Range{0.0, 1.0});
    v.Field("full_well_e", full_well_e, Range{10.0, 1e6});
    v.Field("read_noise_e", read_noise_e, Range{0.0, 1000.0});
    v.Field("noise", noise);
    v.Field("vignetting", vignetting, Range{0.0, 1.0});
    v.Field("focus_m", focus_m, Range{0.05, 100.0});
    v.Field("defocus_px", defocus_px, Range{0.0, 50.0});
    v.Field("motion_blur", motion_blur);
    v.Field("jpeg_quality", jpeg_quality, Range{0, 100});
  }
};

struct CamerasConfig {
  CameraConfig base;
  CameraConfig wrist;
  ColourSensorConfig colour;

  template <class V>
  void Visit(V& v) {
    v.Section("base", base);
    v.Section("wrist", wrist);
    v.Section("colour", colour);
  }
};

// RealSense D435-style depth noise (defaults from FACTS: D435 unless marked unconfirmed).
struct SensorConfig {
  bool noise = true;                     // false: depth is the ideal render
  double baseline_m = 0.05;
  double subpixel = 0.08;                // disparity noise, px (sigma_z = Z^2 subpixel / (f B))
  double lateral_px = 0.4;               // std dev of lateral jitter, px (unconfirmed)
  double disparity_search_px = 126.0;    // MinZ = f B / 126
  double max_range_m = 6.0;              // (unconfirmed)
  double quantisation_m = 0.001;         // 1 mm depth unit
  bool stereo_occlusion = true;          // shadows left of foreground objects, left-edge band
  double edge_threshold = 0.03;          // relative depth jump that makes a discontinuity
  double edge_holes = 0.35;              // chance of no depth at a discontinuity (unconfirmed)
  double flying_pixels = 0.25;           // chance of a mixed depth there (unconfirmed)
  double thin_dropout = 0.5;             // chance of no depth on leaf edges and twigs (unconfirmed)
  double dropout_patches = 2.0;          // mean random dropout patches per frame (unconfirmed)
  double sunlight = 0.0;                 // 0 - 1: bright sun raises dropouts (unconfirmed)

  template <class V>
  void Visit(V& v) {
    v.Field("noise", noise);
    v.Field("baseline_m", baseline_m, Range{0.001, 1.0});
    v.Field("subpixel", subpixel, Range{0.0, 2.0});
    v.Field("lateral_px", lateral_px, Range{0.0, 10.0});
    v.Field("disparity_search_px", disparity_search_px, Range{1.0, 1024.0});
    v.Field("max_range_m", max_range_m, Range{0.1, 100.0});
    v.Field("quantisation_m", quantisation_m, Range{0.0, 0.1});
    v.Field("stereo_occlusion", stereo_occlusion);
    v.Field("edge_threshold", edge_threshold, Range{0.0, 1.0});
    v.Field("edge_holes", edge_holes, Range{0.0, 1.0});
    v.Field("flying_pixels", flying_pixels, Range{0.0, 1.0});
    v.Field("thin_dropout", thin_dropout, Range{0.0, 1.0});
    v.Field("dropout_patches", dropout_patches, Range{0.0, 100.0});
    v.Field("sunlight", sunlight, Range{0.0, 1.0});
  }
};

// Lighting and per-frame domain randomisation of the renderer.
//
// `preset` picks the light of a field condition (sim/renderer.h, MakeLighting): "nominal" is the
// sun_* and ambient keys below under a flat sky; "front_lit" (sun behind the robot), "backlit"
// (sun behind the row, in the camera's view), "overcast", "low_sun" and "dusk" replace them with
// the condition's own, under a CIE standard sky. `field_scene` adds what a field photograph has
// around the row (sim/backdrop.h): neighbouring rows, a tree line beyond, ground cover, ambient
// occlusion inside the canopies, apples of varied shape and skin.
struct RenderConfig {
  std::string preset = "nominal";
  double sun_elevation_deg = 50.0;
  double sun_azimuth_deg = -70.0;        // from +x towards +y; -90 = behind the robot
  double sun_intensity = 0.85;
  double ambient = 0.4;
  double exposure = 1.0;
  bool shadows = true;
  bool randomise = false;                // jitter sun, light, exposure and colour per frame
  double exposure_jitter = 0.25;         // relative, when randomising
  double colour_jitter = 0.06;           // per-channel gain std dev, when randomising
  bool field_scene = false;
  double row_spacing_m = 3.5;            // rows 3.4 - 3.7 m apart (FACTS: orchards)
  int neighbour_rows = 1;                // field_scene: rows drawn on each side
  bool ambient_occlusion = true;         // field_scene: the canopies shade the sky light
  // field_scene ground cover: grass, soil, mulch (reflective), mown (grass strips on soil), or
  // random (one of them per frame when randomising, else grass).
  std::string ground = "random";

  template <class V>
  void Visit(V& v) {
    v.Field("preset", preset, {"nominal", "front_lit", "backlit", "overcast", "low_sun", "dusk"});
    v.Field("sun_elevation_deg", sun_elevation_deg, Range{5.0, 90.0});
    v.Field("sun_azimuth_deg", sun_azimuth_deg, Range{-360.0, 360.0});
    v.Field("sun_intensity", sun_intensity, Range{0.0, 5.0});
    v.Field("ambient", ambient, Range{0.0, 5.0});
    v.Field("exposure", exposure, Range{0.05, 10.0});
    v.Field("shadows", shadows);
    v.Field("randomise", randomise);
    v.Field("exposure_jitter", exposure_jitter, Range{0.0, 1.0});
    v.Field("colour_jitter", colour_jitter, Range{0.0, 0.5});
    v.Field("field_scene", field_scene);
    v.Field("row_spacing_m", row_spacing_m, Range{1.5, 10.0});
    v.Field("neighbour_rows", neighbour_rows, Range{0, 3});
    v.Field("ambient_occlusion", ambient_occlusion);
    v.Field("ground", ground, {"random", "grass", "soil", "mulch", "mown"});
  }
};

// Which detector and grasp estimator see the fruit: ground truth, colour and depth rules, or the
// A3N networks (the committed weights unless perception.a3n_*_model name others).
enum class PerceptionKind { kOracle, kClassical, kA3n };
template <>
struct EnumNames<PerceptionKind> {
  static constexpr std::pair<PerceptionKind, const char*> kNames[] = {
      {PerceptionKind::kOracle, "oracle"}, {PerceptionKind::kClassical, "classical"}, {PerceptionKind::kA3n, "a3n"}};
};

struct PerceptionConfig {
  PerceptionKind kind = PerceptionKind::kA3n;
  int min_pixels = 40;                   // smallest fruit blob that counts as a detection
  double oracle_centre_noise_m = 0.0;    // oracle: std dev added to each centre coordinate
  double oracle_angle_noise_deg = 0.0;   // oracle: std dev of the approach's tilt
  std::string a3n_rpn_model;             // a3n: region proposal weights ("" = assets/models/a3n_rpn.pt)
  std::string a3n_grasp_model;           // a3n: grasp weights ("" = assets/models/a3n_grasp.pt)
  double a3n_score_threshold = 0.5;      // a3n: lowest detection confidence kept
  int a3n_refine_px = 12;                // a3n: guided-filter radius fitting masks to colour edges (0 = off)

  template <class V>
  void Visit(V& v) {
    v.Field("kind", kind);
    v.Field("min_pixels", min_pixels, Range{1, 100000});
    v.Field("oracle_centre_noise_m", oracle_centre_noise_m, Range{0.0, 0.5});
    v.Field("oracle_angle_noise_deg", oracle_angle_noise_deg, Range{0.0, 90.0});
    v.Field("a3n_rpn_model", a3n_rpn_model);
    v.Field("a3n_grasp_model", a3n_grasp_model);
    v.Field("a3n_score_threshold", a3n_score_threshold, Range{0.01, 0.99});
    v.Field("a3n_refine_px", a3n_refine_px, Range{0, 64});
  }
};

struct PlannerConfig {
  std::string name = "RRTConnect";
  double time_limit_s = 1.0;
  double range = 0.0;          // rad, the planner's extension step ("range"); 0 = OMPL's default
  int max_iterations = 0;      // per query; 0 = only the time limit
  double padding_m = 0.01;     // safety margin around every robot shape

  template <class V>
  void Visit(V& v) {
    v.Field("name", name,
            {"RRTConnect", "RRT", "RRTstar", "BITstar", "PRM", "PRMstar", "LazyPRMstar", "KPIECE1",
             "BKPIECE1", "LBKPIECE1", "EST", "SBL", "InformedRRTstar"});
    v.Field("time_limit_s", time_limit_s, Range{0.001, 600.0});
    v.Field("range", range, Range{0.0, 10.0});
    v.Field("max_iterations", max_iterations, Range{0, 100000000});
    v.Field("padding_m", padding_m, Range{0.0, 0.2});
  }
};

// How the harvest loop looks for fruit (harvest/harvest_loop.h): one base-camera frame, a sweep
// of wrist views, or the base frame refined by a close wrist view before each pick.
enum class StrategyKind { kGlobal, kLocal, kGlobalToLocal };
template <>
struct EnumNames<StrategyKind> {
  static constexpr std::pair<StrategyKind, const char*> kNames[] = {
      {StrategyKind::kGlobal, "global"}, {StrategyKind::kLocal, "local"}, {StrategyKind::kGlobalToLocal, "global_to_local"}};
};

struct StrategyConfig {
  StrategyKind kind = StrategyKind::kGlobalToLocal;
  double view_distance_m = 0.4;          // global_to_local: wrist camera to target (0.3 - 0.5)
  int max_attempts = 2;                  // planning tries per target before it is given up
  double episode_time_limit_s = 600.0;   // simulated; targets not tried by then time out
  // A pick: how long the gripper closes on the fruit, and how far the wrist turns during the
  // pull (the twist breaks the stem that a straight pull would have to tear).
  double grasp_close_s = 0.4;
  double pull_twist_deg = 80.0;
  // With a force > 0 the final approach stops (a protective stop) when wood, a post or a wire
  // pushes on the arm or gripper with more than that, backs out the way it came and tries
  // another approach (at most two more, each over 20 deg from those that touched). Off by
  // default: a fingertip meeting wood at approach speed strikes it over the damage level in
  // its first steps of contact, before any stop can act (docs/harvest.md).
  double guard_force_n = 0.0;
  // global_to_local: once every target is done, look again this many times for fruit no view
  // found (the base camera, then the wrist along the local sweep's lower two rows); a look that
  // finds none ends the episode.
  int rescans = 1;

  template <class V>
  void Visit(V& v) {
    v.Field("kind", kind);
    v.Field("view_distance_m", view_distance_m, Range{0.2, 1.0});
    v.Field("max_attempts", max_attempts, Range{1, 10});
    v.Field("episode_time_limit_s", episode_time_limit_s, Range{1.0, 36000.0});
    v.Field("grasp_close_s", grasp_close_s, Range{0.05, 5.0});
    v.Field("pull_twist_deg", pull_twist_deg, Range{0.0, 180.0});
    v.Field("guard_force_n", guard_force_n, Range{0.0, 1000.0});
    v.Field("rescans", rescans, Range{0, 10});
  }
};

struct MapConfig {
  double resolution = 0.05;              // OctoMap leaf size; the paper used 5 cm
  double max_range_m = 2.0;              // rays longer than this only clear free space
  int min_points = 3;                    // 1 cm points a leaf needs in one frame to be occupied
  // Foliage (leaves give way to the arm) is left out of the obstacle map, as fruit are.
  bool ignore_foliage = true;
  // A leaf with fewer than min_points is occupied too where the 3 x 3 x 3 leaves round it hold
  // this many (0: off): thin wood, whose points run on two or so to a leaf (docs/benchmarks.md:
  // measured at 4, off by default).
  int line_points = 0;
  // The trellis wires are known obstacles from the start, as a surveyed trellis is: at 1.5 mm
  // across they are thinner than a depth pixel at working range, so no camera maps them.
  bool known_wires = true;

  template <class V>
  void Visit(V& v) {
    v.Field("resolution", resolution, Range{0.005, 0.5});
    v.Field("max_range_m", max_range_m, Range{0.1, 20.0});
    v.Field("min_points", min_points, Range{1, 1000});
    v.Field("line_points", line_points, Range{0, 1000});
    v.Field("ignore_foliage", ignore_foliage);
    v.Field("known_wires", known_wires);
  }
};

// Who steps a fruit hanging free on its stem (attached, pushed by nothing, nothing near it):
// its own pendulum integrator with the stem's springs (sim/stem_pendulum.h), or the engine's
// solver like every other body. Either way it is simulated every step; the solver takes a fruit
// back before anything can touch it.
enum class HangingFruit { kPendulum, kSolver };
template <>
struct EnumNames<HangingFruit> {
  static constexpr std::pair<HangingFruit, const char*> kNames[] = {{HangingFruit::kPendulum, "pendulum"},
                                                                    {HangingFruit::kSolver, "solver"}};
};

struct PhysicsConfig {
  double rate_hz = 240.0;
  // Sequential-impulse iterations per step. Fewer leave the three fingers' contacts and the
  // stems' joints unconverged: fruit slip from the grip and stems hold that should break.
  int solver_iterations = 30;
  double gravity_mps2 = 9.81;
  // Let bodies at rest sleep (Bullet deactivation); contacts and applied forces wake them.
  bool sleeping = true;
  HangingFruit hanging_fruit = HangingFruit::kPendulum;

  template <class V>
  void Visit(V& v) {
    v.Field("rate_hz", rate_hz, Range{30.0, 10000.0});
    v.Field("solver_iterations", solver_iterations, Range{1, 500});
    v.Field("gravity_mps2", gravity_mps2, Range{0.0, 100.0});
    v.Field("sleeping", sleeping);
    v.Field("hanging_fruit", hanging_fruit);
  }
};

struct Scenario {
  std::string name = "unnamed";
  std::uint64_t seed = 1;
  int episodes = 1;
  OrchardConfig orchard;
  RobotConfig robot;
  GripperConfig gripper;
  CamerasConfig cameras;
  SensorConfig sensor;
  RenderConfig render;
  PerceptionConfig perception;
  PlannerConfig planner;
  StrategyConfig strategy;
  MapConfig map;
  PhysicsConfig physics;

  template <class V>
  void Visit(V& v) {
    v.Field("name", name);
    v.Field("seed", seed);
    v.Field("episodes", episodes, Range{1, 100000});
    v.Section("orchard", orchard);
    v.Section("robot", robot);
    v.Section("gripper", gripper);
    v.Section("cameras", cameras);
    v.Section("sensor", sensor);
    v.Section("render", render);
    v.Section("perception", perception);
    v.Section("planner", planner);
    v.Section("strategy", strategy);
    v.Section("map", map);
    v.Section("physics", physics);
  }
};

// Loads a scenario file, applies "key.path=value" overrides, validates every key and the
// cross-field rules. Throws ConfigError naming the file (or the --set), the key and the value.
Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides = {});
// Same, from YAML text; `source` names it in errors.
Scenario ParseScenario(const std::string& yaml, const std::string& source,
                       const std::vector<std::string>& overrides = {});
// The effective scenario as YAML text.
std::string DumpScenario(Scenario scenario);

// Where the arm base stands across the row, m from the trunk line (world y = -this):
// robot.row_distance_m from the row's near face at the arm's height. That is the trunk line
// itself for upright trees (0.8 - 1.2 m in the paper); a V-trellis's near wall leans towards the
// robot by trellis.v_angle_deg, so its face at the arm's height lies tan(v) * arm_height_m
// nearer and the arm stands that much farther back, clear of the wall that leans over it.
double ArmDistanceFromTrunks(const Scenario& scenario);

}  // namespace pomona
