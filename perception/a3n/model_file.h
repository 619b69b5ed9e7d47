#pragma once

// A3N model files: one torch archive with the weights and the architecture (config JSON under
// "a3n_config"), written atomically.

#include <torch/torch.h>

#include "common/atomic_file.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <fstream>
#include <functional>
#include <new>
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

namespace detail {

// libtorch's archive reader trusts the bytes it reads: a damaged or crafted file can crash it
// (seen by the model_file fuzz target). So a file is first read in a child process, and one that
// ends that process is named as unusable instead of ending this one. Returns what ended the
// child, or "" when it read the file or threw (the read that follows throws the same), or when
// the child was given up on after `limit_ms` (then `gave_up` is set, where given).
inline std::string ReadInAChild(const std::function<void()>& read, int limit_ms = 60000, bool* gave_up = nullptr) {
  if (gave_up) *gave_up = false;
  const pid_t pid = ::fork();
  if (pid < 0) return "";  // no child to be had: the file is read here alone
  if (pid == 0) {
    for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
    // One thread: GNU OpenMP's pool does not survive fork(), and a child that handed work to it
    // (building a net fills its weights in parallel) would wait for threads it does not have.
    torch::set_num_threads(1);
    try {
      read();
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  int status = 0;
  // A child stuck on a lock that another thread of this process held at the fork is given up
  // on, and the file is read here.
  for (int waited_ms = 0; ::waitpid(pid, &status, WNOHANG) == 0; waited_ms += 5) {
    if (waited_ms > limit_ms) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      if (gave_up) *gave_up = true;
      return "";
    }
    ::usleep(5000);
  }
  if (WIFSIGNALED(status)) return std::string("reading it crashed the reader (") + ::strsignal(WTERMSIG(status)) + ")";
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0 && WEXITSTATUS(status) != 3) {
    return "reading it failed (exit " + std::to_string(WEXITSTATUS(status)) + ")";
  }
  return "";
}

}  // namespace detail

// Net is a torch module holder constructible from Config; Config::FromJson rejects another
// kind's config. Throws std::runtime_error naming the file and `what` (e.g. "RPN").
template <class Net, class Config>
Net LoadModelFile(const std::string& path, const std::string& what) {
  if (!std::ifstream(path).good()) throw std::runtime_error("model file not found: " + path);
  const std::string fail = "model file " + path + " is not a usable A3N " + what + " model: ";
  auto read = [&] {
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
  };
  if (const std::string why = detail::ReadInAChild([&] { read(); }); !why.empty()) throw std::runtime_error(fail + why);
  try {
    return read();
  } catch (const c10::Error& e) {
    throw std::runtime_error(fail + e.what_without_backtrace());
  } catch (const std::bad_alloc&) {
    throw std::runtime_error(fail + "it asks for more memory than there is (a damaged archive)");
  } catch (const std::exception& e) {
    throw std::runtime_error(fail + e.what());
  }
}

}  // namespace pomona::a3n
