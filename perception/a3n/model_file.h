#pragma once

// A3N model files: one torch archive with the weights and the architecture (config JSON under
// "a3n_config"), written atomically.

#include <torch/torch.h>

#include "common/atomic_file.h"

#include <cstdint>
#include <fstream>
#include <functional>
#include <new>
#include <optional>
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

namespace detail {

// A net as the checking child hands it over: its config JSON, then each parameter's and
// buffer's name and bytes in the module's own order. The other side builds the net from the
// config and copies the bytes in, checking each name and size.
std::string PackWeights(torch::nn::Module& net, const std::string& config_json);
std::string PackedConfig(const std::string& packed);
void UnpackWeights(const std::string& packed, torch::nn::Module& net);

// What the checking child handed over for the file at `path`, kept for the next load of the same
// file in this process (an episode loads its nets afresh): found only while the file holds the
// same bytes (its size and a 64-bit hash of them) as when it was read. Reading and hashing the
// bytes parses nothing. The last few files are kept.
struct FileStamp {
  std::string path;
  std::uint64_t size = 0, hash = 0;
  bool read = false;  // false: the file could not be read, and is never recalled
  bool operator==(const FileStamp& o) const { return read && o.read && path == o.path && size == o.size && hash == o.hash; }
};
FileStamp StampOf(const std::string& path);
std::optional<std::string> RecalledPack(const FileStamp& stamp);
void RememberPack(const FileStamp& stamp, const std::string& packed);

}  // namespace detail

inline void SaveModelFile(torch::nn::Module& net, const std::string& config_json, const std::string& path) {
  torch::serialize::OutputArchive archive;
  net.save(archive);
  archive.write("a3n_config", c10::IValue(config_json));
  SaveFileAtomic(path, [&](std::ostream& out) { archive.save_to(out); });
}

namespace detail {

// What came of running `read` in a child process.
struct ChildRead {
  enum class Outcome {
    kRead,     // `text` is what read() returned
    kThrew,    // `text` is the message of what read() threw
    kCrashed,  // `text` says what ended the child (a signal, an exit status)
    kNoChild,  // no child could be had, or it was given up on after the time limit: read here
  };
  Outcome outcome = Outcome::kNoChild;
  std::string text;
};

// libtorch's archive reader trusts the bytes it reads: a damaged or crafted file can crash it, or
// read memory it does not own and go on (seen by the model_file fuzz target; which of the two
// happens can change from one process to the next). So a file's bytes are parsed only in a child
// process, and the child hands back what `read` returns through a pipe. A child still running
// after `limit_ms` (stuck on a lock another thread of this process held at the fork) is killed.
ChildRead ReadInAChild(const std::function<std::string()>& read, int limit_ms = 60000);

// The message of the exception in flight, for a model file that cannot be used.
std::string WhyUnusable();

}  // namespace detail

// Net is a torch module holder constructible from Config; Config::FromJson rejects another
// kind's config. Throws std::runtime_error naming the file and `what` (e.g. "RPN").
//
// The file is read in a child (detail::ReadInAChild), which sends back the net's config and
// weights (detail::PackWeights); this process never parses the file's bytes. It reads the file
// itself only when no child answers. A file read before, unchanged since, is not read again.
template <class Net, class Config>
Net LoadModelFile(const std::string& path, const std::string& what) {
  if (!std::ifstream(path).good()) throw std::runtime_error("model file not found: " + path);
  const std::string fail = "model file " + path + " is not a usable A3N " + what + " model: ";
  auto load = [&](torch::serialize::InputArchive& archive) {
    c10::IValue config;
    if (!archive.try_read("a3n_config", config) || !config.isString()) {
      throw std::runtime_error("no A3N config inside");
    }
    Net net(Config::FromJson(config.toStringRef()));
    net->load(archive);
    net->eval();
    return net;
  };
  const detail::FileStamp stamp = detail::StampOf(path);
  std::optional<std::string> packed = detail::RecalledPack(stamp);
  if (!packed) {
    detail::ChildRead child = detail::ReadInAChild([&] {
      torch::serialize::InputArchive archive;
      archive.load_from(path);
      Net net = load(archive);
      return detail::PackWeights(*net, net->config().ToJson());
    });
    using Outcome = detail::ChildRead::Outcome;
    if (child.outcome == Outcome::kThrew || child.outcome == Outcome::kCrashed) {
      throw std::runtime_error(fail + child.text);
    }
    if (child.outcome == Outcome::kRead) packed = std::move(child.text);
  }
  try {
    if (!packed) {
      torch::serialize::InputArchive archive;
      archive.load_from(path);
      return load(archive);
    }
    Net net(Config::FromJson(detail::PackedConfig(*packed)));
    detail::UnpackWeights(*packed, *net);
    net->eval();
    detail::RememberPack(stamp, *packed);
    return net;
  } catch (...) {
    throw std::runtime_error(fail + detail::WhyUnusable());
  }
}

}  // namespace pomona::a3n
