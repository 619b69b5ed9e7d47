// pomona._core: the Python face of Pomona's C++ layers (pybind11). Scenarios, orchards as numpy
// arrays, rendered RGB-D frames as numpy arrays, and harvest episodes with their report.
// Long calls release the GIL; C++ errors become Python exceptions with the same message
// (std::invalid_argument: ValueError; std::runtime_error: RuntimeError).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <memory>

#include "common/rng.h"
#include "common/scenario.h"
#include "episode/episode.h"
#include "episode/report.h"
#include "episode/stepped_episode.h"
#include "sim/camera_rig.h"
#include "sim/dataset_writer.h"
#include "sim/d435_noise.h"
#include "sim/labels.h"
#include "sim/orchard_generator.h"
#include "sim/renderer.h"

namespace py = pybind11;

namespace pomona {
namespace {

py::object FromJson(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// A YAML node as Python values: maps as dicts, sequences as lists, scalars as bool, int, float
// or str, whichever reads.
py::object FromYaml(const YAML::Node& n) {
  if (n.IsMap()) {
    py::dict d;
    for (const auto& kv : n) d[py::str(kv.first.as<std::string>())] = FromYaml(kv.second);
    return std::move(d);
  }
  if (n.IsSequence()) {
    py::list l;
    for (const auto& v : n) l.append(FromYaml(v));
    return std::move(l);
  }
  if (!n.IsScalar()) return py::none();
  const std::string text = n.Scalar();
  if (text == "true" || text == "false") return py::bool_(text == "true");
  try {
    size_t used = 0;
    const long long i = std::stoll(text, &used);
    if (used == text.size()) return py::int_(i);
    const double d = std::stod(text, &used);
    if (used == text.size()) return py::float_(d);
  } catch (const std::exception&) {
  }
  return py::str(text);
}

// Overrides as "key=value" strings, from a list of them or a dict (values as Python writes them,
// lists as YAML flow sequences).
std::vector<std::string> Overrides(const py::object& overrides) {
  std::vector<std::string> out;
  if (overrides.is_none()) return out;
  if (py::isinstance<py::dict>(overrides)) {
    for (const auto& kv : overrides.cast<py::dict>()) {
      std::string value;
      if (py::isinstance<py::bool_>(kv.second)) {
        value = kv.second.cast<bool>() ? "true" : "false";
      } else if (py::isinstance<py::list>(kv.second) || py::isinstance<py::tuple>(kv.second)) {
        value = "[";
        for (const auto& v : kv.second) value += (value.size() > 1 ? "," : "") + py::str(v).cast<std::string>();
        value += "]";
      } else {
        value = py::str(kv.second).cast<std::string>();
      }
      out.push_back(py::str(kv.first).cast<std::string>() + "=" + value);
    }
    return out;
  }
  for (const auto& v : overrides) out.push_back(v.cast<std::string>());
  return out;
}

Scenario Load(const std::string& path, const py::object& overrides, const py::object& seed) {
  if (!std::filesystem::exists(path)) {
    PyErr_SetString(PyExc_FileNotFoundError, ("scenario file not found: " + path).c_str());
    throw py::error_already_set();
  }
  std::vector<std::string> sets = Overrides(overrides);
  if (!seed.is_none()) sets.push_back("seed=" + std::to_string(seed.cast<std::uint64_t>()));
  return LoadScenario(path, sets);
}

template <typename T>
py::array_t<T> ImageArray(const Image<T>& image) {
  std::vector<py::ssize_t> shape = {image.height, image.width};
  if (image.channels > 1) shape.push_back(image.channels);
  py::array_t<T> a(shape);
  std::copy(image.data.begin(), image.data.end(), a.mutable_data());
  return a;
}

Eigen::Matrix4d Matrix(const Eigen::Isometry3d& X) { return X.matrix(); }

struct PyOrchard {
  Orchard orchard;
};

py::dict FrameDict(const RgbdFrame* f) {
  py::dict d;
  if (!f) return d;
  d["rgb"] = ImageArray(f->rgb);
  d["depth"] = ImageArray(f->depth);
  d["X_WC"] = Matrix(f->X_WC);
  return d;
}

// A pick decision as arrays: one row a target, by track id.
py::dict DecisionDict(const PickDecision& d) {
  const auto n = static_cast<py::ssize_t>(d.open.size());
  py::array_t<int> track(n), attempts(n);
  py::array_t<double> centre({n, py::ssize_t{3}}), approach({n, py::ssize_t{3}}), radius(n), score(n);
  for (py::ssize_t k = 0; k < n; ++k) {
    const PickDecision::Target& t = d.open[k];
    track.mutable_at(k) = t.track;
    attempts.mutable_at(k) = t.attempts;
    radius.mutable_at(k) = t.radius;
    score.mutable_at(k) = t.score;
    for (py::ssize_t j = 0; j < 3; ++j) {
      centre.mutable_at(k, j) = t.centre_W[j];
      approach.mutable_at(k, j) = t.approach_W[j];
    }
  }
  py::dict out;
  out["track"] = track;
  out["centre"] = centre;
  out["approach"] = approach;
  out["radius"] = radius;
  out["score"] = score;
  out["attempts"] = attempts;
  out["suggested"] = d.suggested;
  out["base"] = FrameDict(d.base);
  out["wrist"] = FrameDict(d.wrist);
  out["sim_time_s"] = d.sim_time_s;
  out["in_bin"] = d.in_bin;
  out["dropped"] = d.dropped;
  out["branch_collisions"] = d.branch_collisions;
  out["pick_attempts"] = d.attempts ? FromJson(*d.attempts) : py::list();
  return out;
}

}  // namespace
}  // namespace pomona

PYBIND11_MODULE(_core, m) {
  using namespace pomona;
  m.doc() = "Pomona: a physics-based orchard harvesting simulator (C++ core)";
  // Warnings go to stderr, as the CLI's do, so that a script's stdout stays its own.
  if (!spdlog::get("pomona")) spdlog::set_default_logger(spdlog::stderr_color_mt("pomona"));
  spdlog::set_pattern("%^%l%$: %v");

  py::class_<Scenario>(m, "Scenario", "A validated scenario (docs/scenarios.md)")
      .def_static("load", &Load, py::arg("path"), py::arg("overrides") = py::none(), py::arg("seed") = py::none(),
                  "Loads a scenario YAML file; overrides as {'orchard.trees': 1} or ['orchard.trees=1'] "
                  "(like --set), seed replaces the scenario's. Raises FileNotFoundError or ValueError naming "
                  "the key and value.")
      .def_static(
          "from_dict",
          [](const py::dict& d, const py::object& overrides) {
            const std::string yaml = py::module_::import("json").attr("dumps")(d).cast<std::string>();
            return ParseScenario(yaml, "<dict>", Overrides(overrides));
          },
          py::arg("scenario"), py::arg("overrides") = py::none(),
          "A scenario from a dict with the YAML file's keys (missing keys take their defaults)")
      .def("to_dict", [](const Scenario& s) { return FromYaml(YAML::Load(DumpScenario(s))); },
           "The effective scenario, every default filled in")
      .def(py::pickle([](const Scenario& s) { return py::make_tuple(DumpScenario(s)); },
                      [](const py::tuple& t) { return ParseScenario(t[0].cast<std::string>(), "<pickle>"); }))
      .def("with_seed", [](Scenario s, std::uint64_t seed) { s.seed = seed; return s; }, py::arg("seed"),
           "A copy with another seed")
      .def_property_readonly("camera_sizes", [](const Scenario& s) {
        const CameraIntrinsics b = IntrinsicsOf(s.cameras.base), w = IntrinsicsOf(s.cameras.wrist);
        py::dict d;
        d["base"] = py::make_tuple(b.height, b.width);
        d["wrist"] = py::make_tuple(w.height, w.width);
        return d;
      }, "Each camera's (height, width) in px")
      .def_readonly("name", &Scenario::name)
      .def_readonly("seed", &Scenario::seed)
      .def_readonly("episodes", &Scenario::episodes)
      .def("__repr__", [](const Scenario& s) { return "<pomona.Scenario " + s.name + " seed " + std::to_string(s.seed) + ">"; });

  py::class_<PyOrchard>(m, "Orchard", "One generated orchard section; arrays in the world frame, metres")
      .def_property_readonly("architecture", [](const PyOrchard& o) { return o.orchard.architecture; })
      .def_property_readonly("fruit_ids", [](const PyOrchard& o) {
        py::array_t<int> a(static_cast<py::ssize_t>(o.orchard.fruits.size()));
        for (size_t i = 0; i < o.orchard.fruits.size(); ++i) a.mutable_at(i) = o.orchard.fruits[i].id;
        return a;
      })
      .def_property_readonly("fruit_centres", [](const PyOrchard& o) {
        Eigen::MatrixX3d c(o.orchard.fruits.size(), 3);
        for (size_t i = 0; i < o.orchard.fruits.size(); ++i) c.row(i) = o.orchard.fruits[i].centre.transpose();
        return c;
      })
      .def_property_readonly("fruit_radii", [](const PyOrchard& o) {
        Eigen::VectorXd r(o.orchard.fruits.size());
        for (size_t i = 0; i < o.orchard.fruits.size(); ++i) r[i] = o.orchard.fruits[i].radius;
        return r;
      })
      .def_property_readonly("fruit_thresholds", [](const PyOrchard& o) {
        Eigen::MatrixX3d t(o.orchard.fruits.size(), 3);  // pull N, twist N m, bend N m
        for (size_t i = 0; i < o.orchard.fruits.size(); ++i) {
          const Fruit& f = o.orchard.fruits[i];
          t.row(i) << f.pull_threshold_n, f.twist_threshold_nm, f.bend_threshold_nm;
        }
        return t;
      })
      .def_property_readonly("branches", [](const PyOrchard& o) {
        Eigen::MatrixXd b(o.orchard.branches.size(), 8);  // p0 xyz, p1 xyz, r0, r1
        for (size_t i = 0; i < o.orchard.branches.size(); ++i) {
          const Segment& s = o.orchard.branches[i];
          b.row(i) << s.p0.transpose(), s.p1.transpose(), s.r0, s.r1;
        }
        return b;
      })
      .def_property_readonly("leaf_centres", [](const PyOrchard& o) {
        Eigen::MatrixX3d c(o.orchard.leaves.size(), 3);
        for (size_t i = 0; i < o.orchard.leaves.size(); ++i) c.row(i) = o.orchard.leaves[i].X_WL.translation().transpose();
        return c;
      });

  m.def(
      "generate_orchard",
      [](const Scenario& s) {
        PyOrchard o;
        {
          py::gil_scoped_release release;
          o.orchard = GenerateOrchard(s.orchard, s.seed);
        }
        return o;
      },
      py::arg("scenario"), "The scenario's orchard section (its seed), as `pomona orchard` makes it");

  m.def(
      "render",
      [](const Scenario& s, const std::string& camera, const py::object& X_WC_in, bool noise) {
        if (camera != "base" && camera != "wrist") throw std::invalid_argument("camera '" + camera + "': base or wrist");
        const Orchard orchard = GenerateOrchard(s.orchard, s.seed);
        const CameraIntrinsics k = IntrinsicsOf(camera == "base" ? s.cameras.base : s.cameras.wrist);
        Eigen::Isometry3d X_WC = BaseCameraPose(s);
        if (!X_WC_in.is_none()) X_WC.matrix() = X_WC_in.cast<Eigen::Matrix4d>();
        RgbdFrame frame;
        Image<float> depth;
        std::vector<FruitLabel> labels;
        {
          py::gil_scoped_release release;
          Renderer renderer;
          renderer.SetScene(orchard);
          SetScenarioLook(renderer, s, orchard);
          frame = renderer.Render(k, X_WC, camera);
          SensorConfig sensor = s.sensor;
          sensor.noise = noise;
          Rng noise_rng(s.seed, "sensor_noise");
          depth = ApplyD435Noise(frame, sensor, noise_rng);
          labels = LabelFrame(frame, orchard);
        }
        nlohmann::json fruits = nlohmann::json::array();
        for (const FruitLabel& l : labels) fruits.push_back(ToJson(l));
        py::dict out;
        out["rgb"] = ImageArray(frame.rgb);
        out["depth"] = ImageArray(depth);
        out["instances"] = ImageArray(frame.instances);
        out["X_WC"] = Matrix(frame.X_WC);
        out["camera"] = FromJson(CameraToJson(frame));
        out["fruits"] = FromJson(fruits);
        return out;
      },
      py::arg("scenario"), py::arg("camera") = "base", py::arg("X_WC") = py::none(), py::arg("noise") = true,
      "One RGB-D frame as `pomona render` makes it: {'rgb': HxWx3 uint8, 'depth': HxW float32 (m, 0 = "
      "none), 'instances': HxW uint16, 'X_WC': 4x4, 'camera': intrinsics, 'fruits': labels}. X_WC (the "
      "optical frame in the world) defaults to the base camera's pose.");

  m.def(
      "write_dataset",
      [](const Scenario& s, const std::string& out, int frames, const std::string& split, bool resume, bool randomise,
         int frames_per_scene, const std::string& conditions, const py::object& progress) {
        DatasetOptions o;
        o.conditions = conditions;
        o.out = out;
        o.frames = frames;
        o.split = ParseSplit(split);
        o.resume = resume;
        o.randomise = randomise;
        o.frames_per_scene = frames_per_scene;
        std::function<void(int, int)> report;
        if (!progress.is_none()) {
          report = [&progress](int done, int total) {
            py::gil_scoped_acquire gil;
            progress(done, total);
          };
        }
        DatasetResult r;
        {
          py::gil_scoped_release release;
          r = WriteDataset(s, o, report);
        }
        py::dict d;
        d["frames_written"] = r.frames_written;
        d["frames_skipped"] = r.frames_skipped;
        d["annotations"] = r.annotations;
        d["seconds"] = r.seconds;
        return d;
      },
      py::arg("scenario"), py::arg("out"), py::arg("frames"), py::arg("split") = "train:0.8,val:0.2",
      py::arg("resume") = false, py::arg("randomise") = true, py::arg("frames_per_scene") = 8,
      py::arg("conditions") = "nominal", py::arg("progress") = py::none(),
      "Writes a labelled dataset as `pomona dataset` does (docs/formats.md); conditions as its --conditions "
      "(nominal, front_lit, backlit, overcast, low_sun, dusk, field, each); progress(done, total) is called "
      "after each frame. Returns frames_written, frames_skipped, annotations and seconds.");

  py::class_<SteppedEpisode>(m, "SteppedEpisode",
                             "A harvest episode stepped one pick decision at a time (HarvestEnv's engine)")
      .def(py::init<Scenario>(), py::arg("scenario"))
      .def("reset", &SteppedEpisode::Reset, py::arg("seed"), py::arg("index"),
           py::call_guard<py::gil_scoped_release>(),
           "Starts episode `index` with the scenario's seed replaced; returns at its first decision or its end")
      .def(
          "act",
          [](SteppedEpisode& e, int track, double offset_up, double offset_side) {
            PickOrder o;
            o.track = track;
            o.offset_rad[0] = offset_up;
            o.offset_rad[1] = offset_side;
            py::gil_scoped_release release;
            e.Act(o);
          },
          py::arg("track"), py::arg("offset_up") = 0.0, py::arg("offset_side") = 0.0,
          "Picks the open target `track`, its approach turned by the offsets (rad); returns at the next "
          "decision or the end")
      .def_property_readonly("done", &SteppedEpisode::done)
      .def("decision", [](const SteppedEpisode& e) { return DecisionDict(e.decision()); },
           "The pending decision (or the final tallies): targets as arrays, frames, tallies")
      .def("result", [](const SteppedEpisode& e) {
        if (!e.done()) throw std::logic_error("the episode has not ended");
        return FromJson(e.result().ToJson());
      }, "The judged episode, as an episodes.jsonl row");

  m.def(
      "run",
      [](const Scenario& scenario, int episodes) {
        Scenario s = scenario;
        if (episodes > 0) s.episodes = episodes;
        std::vector<EpisodeResult> results;
        double wall = 0.0;
        {
          py::gil_scoped_release release;
          EpisodeRunner runner(s);
          for (int e = 0; e < s.episodes; ++e) {
            results.push_back(runner.Run(e));
            wall += results.back().wall_time_s;
          }
        }
        py::dict out;
        out["report"] = FromJson(HarvestReport(s, results, wall));
        py::list rows;
        for (const EpisodeResult& r : results) rows.append(FromJson(r.ToJson()));
        out["episodes"] = rows;
        return out;
      },
      py::arg("scenario"), py::arg("episodes") = 0,
      "Harvest episodes as `pomona run` does, in this process: {'report': report.json's dict, 'episodes': "
      "episodes.jsonl's rows}");
}
