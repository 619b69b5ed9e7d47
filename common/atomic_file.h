#pragma once

#include <functional>
#include <string>

namespace pomona {

// Writes `content` to `path` atomically: the bytes go to a temporary file in the same folder,
// which is then renamed over `path`, so readers never see a half-written file and an existing
// file is kept intact if writing fails. Throws std::runtime_error naming the path on failure.
void WriteFileAtomic(const std::string& path, const std::string& content);

// Lets `write(tmp_dir, name)` produce one or more files named `name` (plus side files such as an
// OBJ's .mtl) in a fresh temporary folder beside `path`; then moves every produced file into
// place (side files first, the main file last) and removes the folder. `name` is path's file name.
void WriteFilesAtomic(const std::string& path,
                      const std::function<void(const std::string& tmp_dir,
                                               const std::string& name)>& write);

// Removes from `dir` (not its subfolders) the temporary files WriteFileAtomic leaves when its
// process is killed mid-write, of the files whose names begin with `prefix` (all: ""), for a
// writer that owns those files (no other process writes them now). Returns how many it removed.
int RemoveTemporaries(const std::string& dir, const std::string& prefix = "");

}  // namespace pomona
