#include "perception/a3n/training.h"

#include "common/atomic_file.h"
#include "perception/a3n/model_file.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace pomona::a3n {

namespace fs = std::filesystem;

std::string CheckpointDir(const std::string& model_path) {
  return (fs::path(model_path).replace_extension("").string()) + ".ckpt";
}
std::string LossesCsv(const std::string& model_path) {
  return (fs::path(model_path).replace_extension("").string()) + ".losses.csv";
}

std::vector<size_t> EpochOrder(size_t n, std::uint64_t seed, int epoch, std::string_view stream) {
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  Rng rng(seed ^ (0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(epoch + 1)), stream);
  for (size_t i = n; i > 1; --i) std::swap(order[i - 1], order[static_cast<size_t>(rng.UniformInt(0, static_cast<int>(i) - 1))]);
  return order;
}

Rng StepRng(std::uint64_t seed, int epoch, int64_t step, std::string_view stream) {
  return Rng(seed + 1000003ULL * static_cast<std::uint64_t>(epoch) + static_cast<std::uint64_t>(step), stream);
}

namespace {

struct Row {
  int epoch = 0;
  int64_t step = 0, iteration = 0;
  std::string split;
  std::vector<double> values;
};

std::string CsvText(const std::vector<std::string>& names, const std::vector<Row>& rows) {
  std::ostringstream s;
  s << "epoch,step,iteration,split";
  for (const auto& n : names) s << ',' << n;
  s << '\n';
  for (const Row& r : rows) {
    s << r.epoch << ',' << r.step << ',' << r.iteration << ',' << r.split;
    for (double v : r.values) s << ',' << v;
    s << '\n';
  }
  return s.str();
}

void ReadCsv(const std::string& path, std::vector<std::string>& names, std::vector<Row>& rows) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read " + path);
  std::string line;
  std::getline(in, line);
  std::stringstream header(line);
  std::string cell;
  for (int i = 0; std::getline(header, cell, ','); ++i) {
    if (i >= 4) names.push_back(cell);
  }
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ls(line);
    Row r;
    std::getline(ls, cell, ',');
    r.epoch = std::stoi(cell);
    std::getline(ls, cell, ',');
    r.step = std::stoll(cell);
    std::getline(ls, cell, ',');
    r.iteration = std::stoll(cell);
    std::getline(ls, r.split, ',');
    while (std::getline(ls, cell, ',')) r.values.push_back(std::stod(cell));
    rows.push_back(r);
  }
}

void DrawLosses(const std::vector<std::string>& names, const std::vector<Row>& rows, const std::string& png_path);

void SaveModule(torch::nn::Module& m, const std::string& path) {
  torch::serialize::OutputArchive a;
  m.save(a);
  SaveFileAtomic(path, [&](std::ostream& out) { a.save_to(out); });
}

}  // namespace

double ScheduledLr(const TrainOptions& o, int epoch, int64_t step, int64_t steps) {
  const double done = epoch * static_cast<double>(steps) + step;  // steps of the run before this one
  const double warm = done < o.warmup_steps ? 0.01 + 0.99 * done / o.warmup_steps : 1.0;
  if (o.lr_schedule == "constant") return warm * o.lr;
  if (o.lr_schedule != "cosine") throw std::invalid_argument("training: unknown lr schedule '" + o.lr_schedule + "'");
  const double t = done / std::max<double>(1.0, o.epochs * static_cast<double>(steps));
  const double lo = o.lr / 100.0;
  return warm * (lo + 0.5 * (o.lr - lo) * (1.0 + std::cos(M_PI * std::min(1.0, t))));
}

void RunTraining(TrainingTask& task, const TrainOptions& o, const std::function<void(const TrainProgress&)>& progress) {
  if (o.out.empty()) throw std::invalid_argument("training: no output model path");
  const fs::path ckpt = CheckpointDir(o.out);
  const fs::path state_path = ckpt / "state.json";
  const std::string csv = LossesCsv(o.out);
  const std::string png = (fs::path(o.out).replace_extension("").string()) + ".losses.png";
  torch::optim::Adam optim(task.Model().parameters(), torch::optim::AdamOptions(o.lr));
  int epoch = 0;
  int64_t step = 0;
  std::vector<std::string> names;
  std::vector<Row> rows;
  if (fs::exists(state_path) && !o.resume) {
    throw std::invalid_argument("a checkpoint of an earlier run is in " + ckpt.string() +
                                ": pass --resume to continue it, or remove it to start over");
  }
  if (o.resume && fs::exists(state_path)) {
    try {
      std::ifstream in(state_path);
      const auto j = nlohmann::json::parse(in);
      epoch = j.at("epoch").get<int>();
      step = j.at("step").get<int64_t>();
      torch::serialize::InputArchive a;
      a.load_from((ckpt / j.value("model", "model.pt")).string());
      task.Model().load(a);
      torch::load(optim, (ckpt / j.value("optim", "optim.pt")).string());
      if (fs::exists(csv)) ReadCsv(csv, names, rows);
    } catch (const std::exception& e) {
      throw std::invalid_argument("checkpoint " + ckpt.string() + " is unusable: " + e.what());
    }
    // Rows written after the checkpoint (an interrupted interval) are dropped.
    rows.erase(std::remove_if(rows.begin(), rows.end(),
                              [&](const Row& r) { return r.epoch > epoch || (r.epoch == epoch && r.step > step); }),
               rows.end());
  }
  fs::create_directories(ckpt);
  // What a run of this model killed mid-write left (the folder may hold other models' files).
  RemoveTemporaries(ckpt.string());
  const fs::path folder = fs::path(o.out).parent_path();
  RemoveTemporaries(folder.empty() ? "." : folder.string(), fs::path(o.out).stem().string() + ".");
  const int64_t steps = task.StepsPerEpoch();
  if (steps <= 0) throw std::invalid_argument("training: no training data");

  std::vector<double> sums;
  int64_t counted = 0;
  // Saves everything needed to continue at (next_epoch, next_step); `extra` rows follow the
  // interval's train row.
  auto checkpoint = [&](int next_epoch, int64_t next_step, const std::vector<Row>& extra) {
    if (counted > 0) {
      Row r{epoch, step, epoch * steps + step, "train", {}};
      for (double s : sums) r.values.push_back(s / counted);
      rows.push_back(r);
    }
    rows.insert(rows.end(), extra.begin(), extra.end());
    // The weights and the optimiser under names of their own, then state.json naming them: a
    // process killed before that rename resumes from the previous checkpoint, whose files are
    // removed only after it.
    const std::string n = std::to_string(next_epoch * steps + next_step);
    const std::string model = "model-" + n + ".pt", optimiser = "optim-" + n + ".pt";
    SaveModule(task.Model(), (ckpt / model).string());
    SaveFileAtomic((ckpt / optimiser).string(), [&](std::ostream& out) { torch::save(optim, out); });
    WriteFileAtomic(csv, CsvText(names, rows));
    WriteFileAtomic(state_path.string(), nlohmann::json{{"epoch", next_epoch},
                                                        {"step", next_step},
                                                        {"model", model},
                                                        {"optim", optimiser}}
                                                 .dump() +
                                             "\n");
    for (const auto& entry : fs::directory_iterator(ckpt)) {
      const std::string name = entry.path().filename().string();
      const bool weights = name.rfind("model", 0) == 0 || name.rfind("optim", 0) == 0;
      if (weights && name != model && name != optimiser) fs::remove(entry.path());
    }
    if (rows.size() >= 2) DrawLosses(names, rows, png);
    sums.assign(sums.size(), 0.0);
    counted = 0;
  };

  for (; epoch < o.epochs; ++epoch, step = 0) {
    task.Model().train();
    while (step < steps) {
      auto [loss, terms] = task.Step(epoch, step);
      const double lr = ScheduledLr(o, epoch, step, steps);
      for (auto& group : optim.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
      optim.zero_grad();
      loss.backward();
      optim.step();
      ++step;
      if (names.empty())
        for (const auto& t : terms) names.push_back(t.first);
      if (sums.size() != terms.size()) sums.assign(terms.size(), 0.0);
      for (size_t i = 0; i < terms.size(); ++i) sums[i] += terms[i].second;
      ++counted;
      if (progress) {
        TrainProgress p{epoch, o.epochs, step, steps, {}, lr};
        for (size_t i = 0; i < terms.size(); ++i) p.running.push_back({names[i], sums[i] / counted});
        progress(p);
      }
      if (step % o.checkpoint_every == 0 && step < steps) checkpoint(epoch, step, {});
    }
    // End of the epoch: validation, the model file, a checkpoint at the next epoch's start.
    task.Model().eval();
    std::vector<Row> extra;
    const LossTerms val = task.Validate();
    if (!val.empty()) {
      Row r{epoch + 1, 0, (epoch + 1) * steps, "val", {}};
      for (const auto& t : val) r.values.push_back(t.second);
      extra.push_back(r);
    }
    task.SaveModel(o.out);
    checkpoint(epoch + 1, 0, extra);
  }
}

namespace {

void DrawLosses(const std::vector<std::string>& names, const std::vector<Row>& rows, const std::string& png_path) {
  const int pw = 420, ph = 260, cols = 2;
  const int panels = static_cast<int>(names.size());
  const int rows_n = (panels + cols - 1) / cols;
  cv::Mat img(std::max(1, rows_n) * ph, cols * pw, CV_8UC3, cv::Scalar(255, 255, 255));
  int64_t max_it = 1;
  for (const Row& r : rows) max_it = std::max(max_it, r.iteration);
  for (int p = 0; p < panels; ++p) {
    const int ox = (p % cols) * pw, oy = (p / cols) * ph;
    const int l = ox + 55, r = ox + pw - 15, t = oy + 28, b = oy + ph - 35;
    double lo = 1e300, hi = -1e300;
    for (const Row& row : rows) {
      const double v = row.values[static_cast<size_t>(p)];
      if (v > 0) lo = std::min(lo, std::log10(v)), hi = std::max(hi, std::log10(v));
    }
    if (lo > hi) lo = -1, hi = 0;
    if (hi - lo < 0.1) lo -= 0.05, hi += 0.05;
    cv::rectangle(img, {l, t}, {r, b}, cv::Scalar(180, 180, 180));
    cv::putText(img, names[static_cast<size_t>(p)] + " (log scale)", {l, oy + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g", std::pow(10.0, hi));
    cv::putText(img, buf, {ox + 2, t + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    std::snprintf(buf, sizeof buf, "%.3g", std::pow(10.0, lo));
    cv::putText(img, buf, {ox + 2, b}, cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    std::snprintf(buf, sizeof buf, "iteration (0 - %lld)", static_cast<long long>(max_it));
    cv::putText(img, buf, {l, b + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (const char* split : {"train", "val"}) {
      const cv::Scalar colour = std::string(split) == "train" ? cv::Scalar(200, 90, 20) : cv::Scalar(30, 30, 210);
      cv::Point prev(-1, -1);
      for (const Row& row : rows) {
        const double v = row.values[static_cast<size_t>(p)];
        if (row.split != split || v <= 0) continue;
        const cv::Point q(l + static_cast<int>((r - l) * static_cast<double>(row.iteration) / max_it),
                          b - static_cast<int>((b - t) * (std::log10(v) - lo) / (hi - lo)));
        if (prev.x >= 0) cv::line(img, prev, q, colour, 2, cv::LINE_AA);
        cv::circle(img, q, 2, colour, cv::FILLED);
        prev = q;
      }
    }
    cv::putText(img, "train", {r - 80, t + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(200, 90, 20), 1, cv::LINE_AA);
    cv::putText(img, "val", {r - 35, t + 15}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(30, 30, 210), 1, cv::LINE_AA);
  }
  std::vector<uchar> png;
  if (!cv::imencode(".png", img, png)) throw std::runtime_error("cannot encode " + png_path);
  WriteFileAtomic(png_path, std::string(png.begin(), png.end()));
}

}  // namespace

void PlotLosses(const std::string& csv_path, const std::string& png_path) {
  std::vector<std::string> names;
  std::vector<Row> rows;
  ReadCsv(csv_path, names, rows);
  DrawLosses(names, rows, png_path);
}

}  // namespace pomona::a3n
