#pragma once

// A3N model files: one torch archive with the weights and the architecture (config JSON under
// "a3n_config"), written atomically.

#include <torch/torch.h>

#include "common/atomic_file.h"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace pomona::a3n {

// Writes what save(stream) puts out to `path` atomically (common/atomic_file.h): the archive is
// made in memory, never by libtorch on disk, whose writer aborts the process when a write fails
// (a full disk). Throws std::runtime_error naming `path`.
template <class Save>
void SaveFileAtomic(const std::string& path, Save&& save) {
  std::ostringstream bytes;
  save(bytes);
  WriteFileAtomic(path, bytes.str());
}

inline void SaveModelFile(torch::nn::Module& net, const std::string& config_json, const std::string& path) {
  torch::serialize::OutputArchive archive;
  net.save(archive);
  archive.write("a3n_config", c10::IValue(config_json));
  SaveFileAtomic(path, [&](std::ostream& out) { archive.save_to(out); });
}

// Net is a torch module holder constructible from Config; Config::FromJson rejects another
// kind's config. Throws std::runtime_error naming the file and `what` (e.g. "RPN").
template <class Net, class Config>
Net LoadModelFile(const std::string& path, const std::string& what) {
  if (!std::ifstream(path).good()) throw std::runtime_error("model file not found: " + path);
  const std::string fail = "model file " + path + " is not a usable A3N " + what + " model: ";
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    c10::IValue config;
    if (!archive.try_read("a3n_config", config) || !config.isString()) {
      throw std::runtime_error("no A3N config inside");
    }
    Net net(Config::FromJson(config.toStringRef()));
    net->load(archive);
    net->eval();
    return net;
  } catch (const c10::Error& e) {
    throw std::runtime_error(fail + e.what_without_backtrace());
  } catch (const std::exception& e) {
    throw std::runtime_error(fail + e.what());
  }
}

}  // namespace pomona::a3n
