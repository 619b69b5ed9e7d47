#pragma once

// Where Pomona's assets (robot description, meshes, model weights) are found at run time:
// POMONA_ASSET_DIR from the environment if set, else share/pomona/assets beside the installed or
// built library (lib/ and share/ are siblings in the build tree as in an install prefix).

#include <string>

namespace pomona {

// The asset folder. Throws std::runtime_error naming where it looked when none exists.
std::string AssetDir();

// A file under the asset folder (it need not exist; readers name it when it does not).
std::string AssetPath(const std::string& relative);

}  // namespace pomona
