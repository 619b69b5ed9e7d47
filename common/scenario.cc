#include "common/scenario.h"

#include <cmath>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace pomona {
namespace {

void Check(bool ok, const std::string& source, const std::string& what) {
  if (!ok) throw ConfigError(source + ": " + what);
}

// Rules that span several keys.
void CheckConsistency(const Scenario& s, const std::string& source) {
  const TreeConfig& t = s.orchard.tree;
  Check(t.laterals_min <= t.laterals_max, source,
        "orchard.tree.laterals_min (" + std::to_string(t.laterals_min) +
            ") exceeds orchard.tree.laterals_max (" + std::to_string(t.laterals_max) + ")");
  Check(t.tip_radius_m <= t.trunk_radius_m, source,
        "orchard.tree.tip_radius_m exceeds orchard.tree.trunk_radius_m");
  Check(t.first_lateral_height_m < t.height_m.lo, source,
        "orchard.tree.first_lateral_height_m must lie below orchard.tree.height_m");
  for (const auto* cam : {&s.cameras.base, &s.cameras.wrist}) {
    Check(cam->mount_xyz_m.size() == 3, source, "cameras.*.mount_xyz_m must hold 3 numbers");
  }
  const FruitConfig& f = s.orchard.fruit;
  Check(f.red + f.bicolour + f.green > 0.0, source,
        "orchard.fruit: red + bicolour + green must be positive");
}

}  // namespace

Scenario ParseScenario(const std::string& yaml, const std::string& source,
                       const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": not valid YAML: " + e.what());
  }
  std::map<std::string, std::string> origins;
  for (const auto& o : overrides) {
    ApplyOverride(root, o);
    origins[o.substr(0, o.find('='))] = "--set " + o;
  }
  Scenario s;
  ConfigReader(source, origins).Read(root, s);
  CheckConsistency(s, source);
  return s;
}

Scenario LoadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  if (!std::filesystem::is_regular_file(path)) {
    throw ConfigError(path + ": scenario file not found");
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw ConfigError(path + ": cannot read scenario file");
  Scenario s = ParseScenario(text.str(), path, overrides);
  if (s.name == "unnamed") s.name = std::filesystem::path(path).stem().string();
  return s;
}

std::string DumpScenario(Scenario scenario) {
  YAML::Emitter out;
  out << ConfigWriter().Write(scenario);
  return out.c_str();
}

double ArmDistanceFromTrunks(const Scenario& s) {
  const double lean = s.orchard.architecture == "v_trellis" ? std::tan(s.orchard.trellis.v_angle_deg * M_PI / 180.0) : 0.0;
  return s.robot.row_distance_m + lean * s.robot.arm_height_m;
}

}  // namespace pomona
