// URDF loading with meshes: LoadUrdfString as a scenario's robot.urdf is read. The text after a
// line "--mesh--" is written as mesh.obj, mesh.stl, mesh.dae and mesh.ply beside the URDF, for
// its <mesh filename="..."/> to name.

#include <string>

#include "fuzz/fuzz_common.h"
#include "planning/urdf_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::pair<std::string, std::string> parts = pomona::fuzz::SplitAt(std::string(reinterpret_cast<const char*>(data), size), "--mesh--");
  const std::filesystem::path dir = pomona::fuzz::FreshScratch();
  for (const char* ext : {"obj", "stl", "dae", "ply"}) pomona::fuzz::WriteBytes(dir / (std::string("mesh.") + ext), parts.second);
  pomona::fuzz::ExpectClearError([&] { pomona::LoadUrdfString(parts.first, "fuzz.urdf", dir.string()); });
  return 0;
}
