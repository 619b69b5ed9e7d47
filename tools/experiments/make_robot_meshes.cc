// Writes the UR5 visual meshes (OBJ with a material colour per part) from simple solids in each
// link's frame (link i = DH frame i-1 turned by q_i, as in ur5.urdf): joint housings as
// cylinders along the joint axes, tubes between them.
//
//   build/bin/pomona_make_robot_meshes [OUT_DIR]   (default: assets/robots/ur5/meshes)

#include <cstdio>
#include <filesystem>
#include <string>

#include "sim/mesh_builder.h"
#include "sim/orchard_export.h"

namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;
using pomona::Segment;
using pomona::TriangleMesh;

const Vector3f kGrey(0.72f, 0.74f, 0.77f), kBlue(0.16f, 0.38f, 0.68f), kDark(0.15f, 0.15f, 0.17f);

void Tube(TriangleMesh& m, const Vector3d& a, const Vector3d& b, double r, const Vector3f& c) {
  pomona::AppendTube(m, Segment{a, b, r, r, -1}, 24, c);
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path out =
      argc > 1 ? argv[1] : std::filesystem::path(POMONA_SOURCE_DIR) / "assets/robots/ur5/meshes";
  std::filesystem::create_directories(out);
  struct Part {
    const char* file;
    TriangleMesh mesh;  // vertex colours: one material per colour in the file
  };
  std::vector<Part> parts;
  auto add = [&](const char* file) -> TriangleMesh& {
    parts.push_back({file, {}});
    return parts.back().mesh;
  };
  {  // base: a flat drum under joint 1
    TriangleMesh& m = add("base.obj");
    Tube(m, {0, 0, 0}, {0, 0, 0.06}, 0.075, kDark);
  }
  {  // shoulder: joint 1 housing up to joint 2, whose housing runs along -y
    TriangleMesh& m = add("link1.obj");
    Tube(m, {0, 0, 0.0}, {0, 0, 0.12}, 0.06, kGrey);
    Tube(m, {0, 0.06, 0.089}, {0, -0.19, 0.089}, 0.062, kBlue);
  }
  {  // upper arm along x at the shoulder offset, elbow housing at its end
    TriangleMesh& m = add("link2.obj");
    Tube(m, {-0.03, 0, 0.136}, {-0.395, 0, 0.136}, 0.047, kGrey);
    Tube(m, {-0.425, 0, 0.06}, {-0.425, 0, 0.19}, 0.055, kBlue);
  }
  {  // forearm, wrist 1 housing at its end
    TriangleMesh& m = add("link3.obj");
    Tube(m, {-0.03, 0, 0.0165}, {-0.36, 0, 0.0165}, 0.038, kGrey);
    Tube(m, {-0.392, 0, -0.03}, {-0.392, 0, 0.12}, 0.045, kBlue);
  }
  {  // wrist 1 up to wrist 2, whose housing runs along -y
    TriangleMesh& m = add("link4.obj");
    Tube(m, {0, 0, 0.03}, {0, 0, 0.109}, 0.042, kGrey);
    Tube(m, {0, 0.045, 0.109}, {0, -0.06, 0.109}, 0.045, kBlue);
  }
  {  // wrist 2 up to wrist 3, whose housing runs along +y
    TriangleMesh& m = add("link5.obj");
    Tube(m, {0, 0, 0.03}, {0, 0, 0.0947}, 0.042, kGrey);
    Tube(m, {0, -0.045, 0.0947}, {0, 0.05, 0.0947}, 0.045, kBlue);
  }
  {  // wrist 3 and the tool flange
    TriangleMesh& m = add("link6.obj");
    Tube(m, {0, 0, 0.03}, {0, 0, 0.0823}, 0.04, kDark);
  }
  for (const Part& p : parts) {
    const std::string path = (out / p.file).string();
    // Split by colour: OBJ keeps colours as materials, not per vertex.
    std::vector<TriangleMesh> by_colour;
    std::vector<Vector3f> colours;
    for (size_t t = 0; t < p.mesh.indices.size(); t += 3) {
      const Vector3f c = p.mesh.colours[p.mesh.indices[t]];
      size_t k = 0;
      while (k < colours.size() && colours[k] != c) ++k;
      if (k == colours.size()) {
        colours.push_back(c);
        by_colour.emplace_back();
      }
      TriangleMesh& m = by_colour[k];
      for (int j = 0; j < 3; ++j) {
        const std::uint32_t v = p.mesh.indices[t + j];
        m.positions.push_back(p.mesh.positions[v]);
        m.normals.push_back(p.mesh.normals[v]);
        m.colours.push_back(c);
        m.indices.push_back(static_cast<std::uint32_t>(m.positions.size() - 1));
      }
    }
    std::vector<pomona::NamedMesh> named;
    std::vector<std::string> names;
    for (size_t k = 0; k < by_colour.size(); ++k) names.push_back("part" + std::to_string(k));
    for (size_t k = 0; k < by_colour.size(); ++k) named.push_back({&by_colour[k], names[k].c_str(), colours[k]});
    pomona::WriteMeshes(named, path);
    std::printf("wrote %s (%zu triangles)\n", path.c_str(), p.mesh.triangle_count());
  }
  return 0;
}
