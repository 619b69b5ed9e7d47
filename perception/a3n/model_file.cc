#include "perception/a3n/model_file.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <deque>
#include <fstream>
#include <iterator>
#include <mutex>
#include <string_view>
#include <vector>

namespace pomona::a3n {

namespace detail {

namespace {

void PutSize(std::string& out, std::uint64_t n) { out.append(reinterpret_cast<const char*>(&n), sizeof n); }

std::uint64_t TakeSize(const std::string& in, size_t& at) {
  std::uint64_t n = 0;
  if (in.size() - at < sizeof n) throw std::runtime_error("the checking child's answer is cut short");
  std::memcpy(&n, in.data() + at, sizeof n);
  at += sizeof n;
  if (n > in.size() - at) throw std::runtime_error("the checking child's answer is cut short");
  return n;
}

// Parameters, then buffers, each with its name.
std::vector<std::pair<std::string, torch::Tensor>> Weights(torch::nn::Module& net) {
  std::vector<std::pair<std::string, torch::Tensor>> out;
  for (const auto& p : net.named_parameters(true)) out.emplace_back(p.key(), p.value());
  for (const auto& b : net.named_buffers(true)) out.emplace_back(b.key(), b.value());
  return out;
}

}  // namespace

std::string PackWeights(torch::nn::Module& net, const std::string& config_json) {
  std::string out;
  PutSize(out, config_json.size());
  out += config_json;
  for (const auto& [name, tensor] : Weights(net)) {
    const torch::Tensor t = tensor.contiguous();
    PutSize(out, name.size());
    out += name;
    PutSize(out, t.nbytes());
    out.append(static_cast<const char*>(t.data_ptr()), t.nbytes());
  }
  return out;
}

std::string PackedConfig(const std::string& packed) {
  size_t at = 0;
  const std::uint64_t n = TakeSize(packed, at);
  return packed.substr(at, n);
}

void UnpackWeights(const std::string& packed, torch::nn::Module& net) {
  size_t at = 0;
  at += TakeSize(packed, at);  // the config
  torch::NoGradGuard no_grad;
  for (const auto& [name, tensor] : Weights(net)) {
    const std::uint64_t name_size = TakeSize(packed, at);
    const bool same_name = packed.compare(at, name_size, name) == 0 && name_size == name.size();
    at += name_size;
    const std::uint64_t bytes = TakeSize(packed, at);
    if (!same_name || bytes != tensor.nbytes() || !tensor.is_contiguous()) {
      throw std::runtime_error("the checking child's answer does not fit the net at " + name);
    }
    std::memcpy(tensor.data_ptr(), packed.data() + at, bytes);
    at += bytes;
  }
  if (at != packed.size()) throw std::runtime_error("the checking child's answer holds more than the net");
}

namespace {

constexpr size_t kRecalledFiles = 4;

struct Recalled {
  std::mutex mutex;
  std::deque<std::pair<FileStamp, std::string>> packs;  // the newest last
};

Recalled& Recall() {
  static Recalled r;
  return r;
}

}  // namespace

FileStamp StampOf(const std::string& path) {
  FileStamp s;
  s.path = path;
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  s.read = in.is_open() && !in.bad();
  s.size = bytes.size();
  s.hash = std::hash<std::string_view>()(bytes);
  return s;
}

std::optional<std::string> RecalledPack(const FileStamp& stamp) {
  Recalled& r = Recall();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& [s, packed] : r.packs) {
    if (s == stamp) return packed;
  }
  return std::nullopt;
}

void RememberPack(const FileStamp& stamp, const std::string& packed) {
  Recalled& r = Recall();
  const std::lock_guard<std::mutex> lock(r.mutex);
  for (auto it = r.packs.begin(); it != r.packs.end();) {
    it = it->first.path == stamp.path ? r.packs.erase(it) : it + 1;
  }
  r.packs.emplace_back(stamp, packed);
  if (r.packs.size() > kRecalledFiles) r.packs.pop_front();
}

std::string WhyUnusable() {
  try {
    throw;
  } catch (const c10::Error& e) {
    return e.what_without_backtrace();
  } catch (const std::bad_alloc&) {
    return "it asks for more memory than there is (a damaged archive)";
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an error that is not an exception";
  }
}

namespace {

// Set in sanitized builds (weak: absent elsewhere): what runs as a sanitizer ends the process.
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));

// A child that a sanitizer ended for a memory error the reader made exits with this.
constexpr int kMemoryErrorExit = 86;

// The answer's first byte says what follows: what read() returned, or what it threw.
constexpr char kReturned = 'R';
constexpr char kThrown = 'T';

bool WriteAll(int fd, const std::string& bytes) {
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

[[noreturn]] void AnswerAndExit(int fd, const std::function<std::string()>& read) {
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
  // A damaged archive can make the reader read past a buffer without crashing; a sanitizer that
  // catches it ends this child alone, as a crash would, not what forked it (a fuzzing run).
  if (__sanitizer_set_death_callback) __sanitizer_set_death_callback([] { ::_exit(kMemoryErrorExit); });
  // One thread: GNU OpenMP's pool does not survive fork(), and a child that handed work to it
  // (building a net fills its weights in parallel) would wait for threads it does not have.
  torch::set_num_threads(1);
  std::string answer;
  try {
    answer = kReturned + read();
  } catch (...) {
    answer = kThrown + WhyUnusable();
  }
  ::_exit(WriteAll(fd, answer) ? 0 : 4);
}

}  // namespace

ChildRead ReadInAChild(const std::function<std::string()>& read, int limit_ms) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return {};
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return {};
  }
  if (pid == 0) {
    ::close(fds[0]);
    AnswerAndExit(fds[1], read);
  }
  ::close(fds[1]);
  // The answer is drained as it comes (it is larger than a pipe holds) until the child closes
  // its end, by exiting or by crashing.
  std::string answer;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(limit_ms);
  bool ended = false;
  while (!ended) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
    if (ready < 0 && errno != EINTR) break;
    if (ready <= 0) continue;
    char chunk[1 << 16];
    const ssize_t n = ::read(fds[0], chunk, sizeof chunk);
    if (n > 0) {
      answer.append(chunk, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      ended = true;
    }
  }
  ::close(fds[0]);
  if (!ended) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!ended) return {};
  if (WIFSIGNALED(status)) {
    return {ChildRead::Outcome::kCrashed, std::string("reading it crashed the reader (") + ::strsignal(WTERMSIG(status)) + ")"};
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == kMemoryErrorExit) {
    return {ChildRead::Outcome::kCrashed, "reading it crashed the reader (a memory error)"};
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || answer.empty()) {
    return {ChildRead::Outcome::kCrashed, "reading it failed (exit " + std::to_string(WEXITSTATUS(status)) + ")"};
  }
  const bool returned = answer[0] == kReturned;
  answer.erase(0, 1);
  return {returned ? ChildRead::Outcome::kRead : ChildRead::Outcome::kThrew, std::move(answer)};
}

}  // namespace detail
}  // namespace pomona::a3n
