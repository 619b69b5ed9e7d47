#include "common/assets.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace pomona {
namespace fs = std::filesystem;

std::string AssetDir() {
  const char* env = std::getenv("POMONA_ASSET_DIR");
  if (env && *env) {
    if (!fs::is_directory(env)) {
      throw std::runtime_error(std::string("POMONA_ASSET_DIR=") + env + " is not a folder");
    }
    return env;
  }
  // The file that holds this code: libpomona_common.so, or the program itself when linked
  // statically. A multiarch libdir (lib/x86_64-linux-gnu) sits one level deeper than lib/.
  Dl_info info{};
  std::string looked;
  if (dladdr(reinterpret_cast<void*>(&AssetDir), &info) && info.dli_fname) {
    const fs::path dir = fs::weakly_canonical(fs::path(info.dli_fname)).parent_path();
    for (const char* up : {"..", "../.."}) {
      const fs::path candidate = (dir / up / "share/pomona/assets").lexically_normal();
      if (fs::is_directory(candidate)) return candidate.string();
      looked += (looked.empty() ? "" : ", ") + candidate.string();
    }
  }
  throw std::runtime_error("Pomona's assets were not found (looked in " + looked +
                           "): set POMONA_ASSET_DIR to the assets folder");
}

std::string AssetPath(const std::string& relative) { return AssetDir() + "/" + relative; }

}  // namespace pomona
