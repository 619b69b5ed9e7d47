#pragma once

// What every fuzz target holds a reader to: it returns, or throws std::invalid_argument or
// std::runtime_error with a message (what the CLI turns into exit 2 or 1 with that message).
// Anything else (another exception, a crash, a sanitizer report, a hang, memory beyond
// libFuzzer's limit) is a finding.

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include <unistd.h>

namespace pomona::fuzz {

template <class F>
void ExpectClearError(F&& read) {
  try {
    read();
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).empty()) std::abort();
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).empty()) std::abort();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: a reader threw %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
}

// A folder of this process's own for the files a reader takes by path, emptied on each call.
inline std::filesystem::path FreshScratch() {
  static const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pomona-fuzz-" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::error_code ec;  // a name the input makes both a file and a folder: the reader sees what is there
  std::filesystem::create_directories(path.parent_path(), ec);
  std::ofstream(path, std::ios::binary) << bytes;
}

// The part of `text` before the first line that is exactly `marker`, and the rest after it.
inline std::pair<std::string, std::string> SplitAt(const std::string& text, const std::string& marker) {
  const std::string m = "\n" + marker + "\n";
  const size_t p = text.find(m);
  if (p == std::string::npos) return {text, ""};
  return {text.substr(0, p), text.substr(p + m.size())};
}

// Writes a folder's files from `text`: each file begins at a line "--file RELATIVE/PATH--"; the
// text before the first such line is `first`. Paths that climb out of `dir` are skipped.
inline void WriteFolder(const std::filesystem::path& dir, const std::string& text, const std::string& first) {
  auto write = [&](const std::string& name, const std::string& bytes) {
    if (!name.empty() && name[0] != '/' && name.find("..") == std::string::npos) WriteBytes(dir / name, bytes);
  };
  std::string name = first, rest = text;
  while (true) {
    const size_t p = rest.find("\n--file ");
    const size_t end = p == std::string::npos ? std::string::npos : rest.find("--\n", p + 9);
    if (end == std::string::npos) break;
    write(name, rest.substr(0, p));
    name = rest.substr(p + 9, end - p - 9);
    rest = rest.substr(end + 3);
  }
  write(name, rest);
}

}  // namespace pomona::fuzz
