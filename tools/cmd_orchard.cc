#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "sim/orchard_export.h"
#include "sim/orchard_generator.h"
#include "sim/world.h"
#include "tools/commands.h"
#include "tools/scenario_args.h"

namespace pomona {
namespace {

struct OrchardOptions {
  ScenarioArgs scenario;
  std::string out, mesh, mjcf;
  double settle_s = 0.0;
};

void PrintSummary(const Scenario& s, const Orchard& o) {
  double zmin = 1e9, zmax = -1e9, mass = 0.0;
  for (const Fruit& f : o.fruits) {
    zmin = std::min(zmin, f.centre.z());
    zmax = std::max(zmax, f.centre.z());
    mass += f.mass;
  }
  const int n = static_cast<int>(o.fruits.size());
  std::printf("orchard  %s  (%s, seed %llu)\n", s.name.c_str(), o.architecture.c_str(),
              static_cast<unsigned long long>(o.seed));
  std::printf("  %-28s %d\n", "trees", static_cast<int>(o.trees.size()));
  std::printf("  %-28s %d\n", "branch segments", static_cast<int>(o.branches.size()));
  std::printf("  %-28s %d\n", "leaves", static_cast<int>(o.leaves.size()));
  std::printf("  %-28s %d posts, %d wires\n", "trellis", static_cast<int>(o.posts.size()),
              static_cast<int>(o.wires.size()));
  std::printf("  %-28s %d of %d requested\n", "fruit", n, o.fruits_requested);
  if (n > 0) {
    std::printf("  %-28s %.2f - %.2f m\n", "fruit centre height", zmin, zmax);
    std::printf("  %-28s %.0f g\n", "mean fruit mass", 1000.0 * mass / n);
  }
  std::printf("  %-28s %d (reach %.2f m from the shoulder)\n", "fruit within arm reach",
              FruitWithinReach(o, s), s.robot.reach_m);
}

void Settle(const Scenario& s, const Orchard& o, double seconds) {
  World world(o, s.physics);
  const int steps = static_cast<int>(std::lround(seconds * s.physics.rate_hz));
  const auto t0 = std::chrono::steady_clock::now();
  world.Step(steps);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double drift = 0.0;
  for (int i = 0; i < world.fruit_count(); ++i) {
    drift = std::max(drift, (world.FruitPosition(i) - o.fruits[i].centre).norm());
  }
  const ContactCounts c = world.CountContacts();
  std::printf("physics  %.1f s simulated at %.0f Hz in %.3f s wall (%.0fx real time)\n", seconds,
              s.physics.rate_hz, wall, wall > 0 ? seconds / wall : 0.0);
  std::printf("  %-28s %.3f mm\n", "largest fruit drift", 1000.0 * drift);
  std::printf("  %-28s %d\n", "fruit detached", static_cast<int>(world.detachments().size()));
  std::printf("  %-28s wood %d, fruit %d, ground %d\n", "fruit contacts", c.fruit_wood,
              c.fruit_fruit, c.fruit_ground);
}

}  // namespace

void AddOrchardCommand(CLI::App& app, int& code) {
  auto opts = std::make_shared<OrchardOptions>();
  CLI::App* sub = app.add_subcommand(
      "orchard", "Generate a scenario's orchard section, print its summary and export it");
  opts->scenario.AddTo(*sub);
  sub->add_option("--out", opts->out, "write the orchard as JSON (fruit, stems, wood, leaves)")
      ->type_name("FILE.json");
  sub->add_option("--mesh", opts->mesh, "export the geometry as a mesh (.obj, .ply, .stl, .glb)")
      ->type_name("FILE");
  sub->add_option("--mjcf", opts->mjcf, "export the section as a MuJoCo model")
      ->type_name("FILE.xml");
  sub->add_option("--settle", opts->settle_s,
                  "simulate this many seconds of physics and report fruit drift and speed")
      ->check(CLI::Range(0.0, 3600.0));
  sub->callback([opts, &code] {
    const Scenario s = opts->scenario.Load();
    // Check every output path before any work, so a bad one fails early and writes nothing.
    for (const std::string* p : {&opts->out, &opts->mesh, &opts->mjcf}) {
      if (!p->empty()) PrepareOutputPath(*p);
    }
    if (!opts->mesh.empty()) {
      const std::string ext = std::filesystem::path(opts->mesh).extension().string();
      if (ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".glb") {
        throw std::invalid_argument("--mesh " + opts->mesh +
                                    ": unsupported extension (use .obj, .ply, .stl or .glb)");
      }
    }
    const Orchard o = GenerateOrchard(s.orchard, s.seed);
    PrintSummary(s, o);
    if (!opts->out.empty()) {
      WriteOrchardJson(o, opts->out);
      std::printf("wrote    %s\n", opts->out.c_str());
    }
    if (!opts->mesh.empty()) {
      WriteOrchardMesh(o, opts->mesh);
      std::printf("wrote    %s\n", opts->mesh.c_str());
    }
    if (!opts->mjcf.empty()) {
      WriteOrchardMjcf(o, s.physics, opts->mjcf);
      std::printf("wrote    %s\n", opts->mjcf.c_str());
    }
    if (opts->settle_s > 0.0) Settle(s, o, opts->settle_s);
    code = 0;
  });
}

}  // namespace pomona
