#pragma once

// Writing a generated orchard for other programs. Every writer is atomic (temporary name, then
// rename) and throws std::runtime_error naming the path when it cannot write.

#include <nlohmann/json.hpp>
#include <string>

#include "common/scenario.h"
#include "sim/orchard.h"

namespace pomona {

// {"seed", "architecture", "trees", "branches", "posts", "wires", "leaves", "fruits": [...]},
// world frame, SI units (docs/formats.md).
nlohmann::json OrchardToJson(const Orchard& orchard);
void WriteOrchardJson(const Orchard& orchard, const std::string& path);

struct TriangleMesh;
// Named triangle meshes written through assimp, one material each; the format follows the
// extension (.obj with .mtl, .ply ASCII with vertex colours, .stl binary, .glb). Atomic.
struct NamedMesh {
  const TriangleMesh* mesh;
  const char* name;
  Eigen::Vector3f colour;  // material colour for viewers that ignore vertex colours
};
void WriteMeshes(const std::vector<NamedMesh>& parts, const std::string& path);

// Geometry for mesh viewers through assimp; the format follows the extension:
// .obj (with .mtl), .ply (ASCII, vertex colours), .stl (binary), .glb. Throws
// std::invalid_argument for any other extension.
void WriteOrchardMesh(const Orchard& orchard, const std::string& path);

// The same section as a MuJoCo MJCF model: wood, posts and wires as static geoms, leaves as
// static geoms that take part in no contact (as in Pomona, they push nothing), each fruit a free
// body held to the world by a weld equality at its rest pose; per-fruit thresholds as <custom>
// numerics (MuJoCo has no breakable constraint).
std::string OrchardToMjcf(const Orchard& orchard, const PhysicsConfig& physics);
void WriteOrchardMjcf(const Orchard& orchard, const PhysicsConfig& physics,
                      const std::string& path);

}  // namespace pomona
