#include "perception/a3n/model_file.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>

namespace pomona::a3n {

std::string ModelArchiveBytes(torch::nn::Module& net, const std::string& config_json) {
  torch::serialize::OutputArchive archive;
  net.save(archive);
  archive.write("a3n_config", c10::IValue(config_json));
  std::ostringstream bytes;
  archive.save_to(bytes);
  return bytes.str();
}

namespace detail {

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
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || answer.empty()) {
    return {ChildRead::Outcome::kCrashed, "reading it failed (exit " + std::to_string(WEXITSTATUS(status)) + ")"};
  }
  const bool returned = answer[0] == kReturned;
  answer.erase(0, 1);
  return {returned ? ChildRead::Outcome::kRead : ChildRead::Outcome::kThrew, std::move(answer)};
}

}  // namespace detail
}  // namespace pomona::a3n
