#include "common/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace pomona {
namespace fs = std::filesystem;

namespace {

fs::path ParentOf(const fs::path& path) {
  fs::path parent = path.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

constexpr const char* kTmp = ".tmp.";
std::string UniqueSuffix() { return kTmp + std::to_string(::getpid()); }

}  // namespace

void WriteFileAtomic(const std::string& path, const std::string& content) {
  const fs::path target(path);
  if (!fs::is_directory(ParentOf(target))) {
    throw std::runtime_error("cannot write '" + path + "': folder '" +
                             ParentOf(target).string() + "' does not exist");
  }
  const fs::path tmp = target.string() + UniqueSuffix();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  int err = 0;
  for (size_t done = 0; done < content.size();) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      err = errno;
      break;
    }
    done += static_cast<size_t>(n);
  }
  // On disk before the rename: after a power loss the path holds the old content or the new,
  // never an empty file. A full disk can show first at fsync or close.
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  std::error_code ec;
  if (err != 0) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(err));
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot move '" + tmp.string() + "' to '" + path + "': " +
                             ec.message());
  }
}

void WriteFilesAtomic(const std::string& path,
                      const std::function<void(const std::string&, const std::string&)>& write) {
  const fs::path target(path);
  const fs::path parent = ParentOf(target);
  if (!fs::is_directory(parent)) {
    throw std::runtime_error("cannot write '" + path + "': folder '" + parent.string() +
                             "' does not exist");
  }
  const fs::path tmp_dir = parent / ("." + target.filename().string() + UniqueSuffix());
  std::error_code ec;
  fs::remove_all(tmp_dir, ec);
  fs::create_directory(tmp_dir);
  try {
    write(tmp_dir.string(), target.filename().string());
    const fs::path main_file = tmp_dir / target.filename();
    if (!fs::exists(main_file)) throw std::runtime_error("cannot write '" + path + "'");
    for (const auto& entry : fs::directory_iterator(tmp_dir)) {
      if (entry.path() != main_file) fs::rename(entry.path(), parent / entry.path().filename());
    }
    fs::rename(main_file, target);
  } catch (...) {
    fs::remove_all(tmp_dir, ec);
    throw;
  }
  fs::remove_all(tmp_dir, ec);
}

int RemoveTemporaries(const std::string& dir, const std::string& prefix) {
  int removed = 0;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const size_t at = name.rfind(kTmp);
    if (at == std::string::npos || name.rfind(prefix, 0) != 0 || !e.is_regular_file()) continue;
    const std::string pid = name.substr(at + std::string(kTmp).size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    removed += fs::remove(e.path(), ec) ? 1 : 0;
  }
  return removed;
}

}  // namespace pomona
