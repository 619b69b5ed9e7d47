#include "sim/orchard_export.h"

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.h"
#include "sim/mesh_builder.h"

namespace pomona {
namespace {

using nlohmann::json;

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json Vec(const Eigen::Vector3f& v) { return json::array({v.x(), v.y(), v.z()}); }

json SegmentsToJson(const std::vector<Segment>& segments) {
  json out = json::array();
  for (const Segment& s : segments) {
    out.push_back({{"p0", Vec(s.p0)}, {"p1", Vec(s.p1)}, {"r0", s.r0}, {"r1", s.r1},
                   {"tree", s.tree}});
  }
  return out;
}

}  // namespace

json OrchardToJson(const Orchard& o) {
  json trees = json::array();
  for (const Tree& t : o.trees) {
    trees.push_back({{"id", t.id}, {"base", Vec(t.base)}, {"height", t.height}});
  }
  json leaves = json::array();
  for (const Leaf& l : o.leaves) {
    const Eigen::Quaterniond q(l.X_WL.linear());
    leaves.push_back({{"centre", Vec(Eigen::Vector3d(l.X_WL.translation()))},
                      {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                      {"length", l.length},
                      {"width", l.width},
                      {"thickness", l.thickness},
                      {"tree", l.tree}});
  }
  json fruits = json::array();
  for (const Fruit& f : o.fruits) {
    fruits.push_back({{"id", f.id},
                      {"tree", f.tree},
                      {"centre", Vec(f.centre)},
                      {"radius", f.radius},
                      {"mass", f.mass},
                      {"stem_anchor", Vec(f.stem_anchor)},
                      {"stem_length", f.stem_length},
                      {"stem_diameter", f.stem_diameter},
                      {"pull_threshold_n", f.pull_threshold_n},
                      {"twist_threshold_nm", f.twist_threshold_nm},
                      {"bend_threshold_nm", f.bend_threshold_nm},
                      {"bend_limit_rad", f.bend_limit_rad},
                      {"bend_stiffness_nm_per_rad", f.bend_stiffness_nm_per_rad},
                      {"twist_stiffness_nm_per_rad", f.twist_stiffness_nm_per_rad},
                      {"colour_class", ToString(f.colour_class)},
                      {"colour", Vec(f.colour)}});
  }
  return {{"seed", o.seed},
          {"architecture", o.architecture},
          {"trees", trees},
          {"branches", SegmentsToJson(o.branches)},
          {"posts", SegmentsToJson(o.posts)},
          {"wires", SegmentsToJson(o.wires)},
          {"leaves", leaves},
          {"fruits", fruits},
          {"fruits_requested", o.fruits_requested}};
}

void WriteOrchardJson(const Orchard& orchard, const std::string& path) {
  WriteFileAtomic(path, OrchardToJson(orchard).dump(1) + "\n");
}

namespace {

// Moves one TriangleMesh into a new aiMesh (assimp frees it with the scene).
aiMesh* ToAiMesh(const TriangleMesh& m, const char* name, unsigned material) {
  auto* mesh = new aiMesh;
  mesh->mName = name;
  mesh->mMaterialIndex = material;
  mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  mesh->mNumVertices = static_cast<unsigned>(m.positions.size());
  mesh->mVertices = new aiVector3D[mesh->mNumVertices];
  mesh->mNormals = new aiVector3D[mesh->mNumVertices];
  mesh->mColors[0] = new aiColor4D[mesh->mNumVertices];
  for (unsigned i = 0; i < mesh->mNumVertices; ++i) {
    mesh->mVertices[i] = aiVector3D(m.positions[i].x(), m.positions[i].y(), m.positions[i].z());
    mesh->mNormals[i] = aiVector3D(m.normals[i].x(), m.normals[i].y(), m.normals[i].z());
    mesh->mColors[0][i] = aiColor4D(m.colours[i].x(), m.colours[i].y(), m.colours[i].z(), 1.0f);
  }
  mesh->mNumFaces = static_cast<unsigned>(m.triangle_count());
  mesh->mFaces = new aiFace[mesh->mNumFaces];
  for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
    mesh->mFaces[f].mNumIndices = 3;
    mesh->mFaces[f].mIndices = new unsigned[3]{m.indices[3 * f], m.indices[3 * f + 1],
                                               m.indices[3 * f + 2]};
  }
  return mesh;
}

aiMaterial* Material(const char* name, const Eigen::Vector3f& c) {
  auto* mat = new aiMaterial;
  const aiString n(name);
  mat->AddProperty(&n, AI_MATKEY_NAME);
  const aiColor3D colour(c.x(), c.y(), c.z());
  mat->AddProperty(&colour, 1, AI_MATKEY_COLOR_DIFFUSE);
  return mat;
}

std::string FormatFor(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".obj") return "obj";
  if (ext == ".ply") return "ply";  // ASCII: assimp 5.2 writes binary PLY colours as floats under a uchar header
  if (ext == ".stl") return "stlb";
  if (ext == ".glb") return "glb2";
  throw std::invalid_argument("mesh file '" + path +
                              "': unsupported extension (use .obj, .ply, .stl or .glb)");
}

}  // namespace

void WriteMeshes(const std::vector<NamedMesh>& parts, const std::string& path) {
  const std::string format = FormatFor(path);
  std::vector<NamedMesh> list;
  for (const NamedMesh& p : parts) {
    if (!p.mesh->positions.empty()) list.push_back(p);
  }
  aiScene scene;
  scene.mRootNode = new aiNode("root");
  scene.mNumMeshes = scene.mNumMaterials = static_cast<unsigned>(list.size());
  scene.mMeshes = new aiMesh*[list.size()];
  scene.mMaterials = new aiMaterial*[list.size()];
  scene.mRootNode->mNumMeshes = static_cast<unsigned>(list.size());
  scene.mRootNode->mMeshes = new unsigned[list.size()];
  for (unsigned i = 0; i < list.size(); ++i) {
    scene.mMeshes[i] = ToAiMesh(*list[i].mesh, list[i].name, i);
    scene.mMaterials[i] = Material(list[i].name, list[i].colour);
    scene.mRootNode->mMeshes[i] = i;
  }
  WriteFilesAtomic(path, [&](const std::string& dir, const std::string& name) {
    Assimp::Exporter exporter;
    const std::string file = (std::filesystem::path(dir) / name).string();
    if (exporter.Export(&scene, format, file) != AI_SUCCESS) {
      throw std::runtime_error("cannot write mesh '" + path + "': " + exporter.GetErrorString());
    }
  });
}

void WriteOrchardMesh(const Orchard& orchard, const std::string& path) {
  FormatFor(path);  // reject a bad extension before building anything
  const OrchardMeshes parts = BuildOrchardMeshes(orchard);
  WriteMeshes({{&parts.ground, "ground", {0.28f, 0.36f, 0.16f}},
               {&parts.wood, "wood", {0.32f, 0.22f, 0.14f}},
               {&parts.trellis, "trellis", {0.5f, 0.45f, 0.4f}},
               {&parts.leaves, "leaves", {0.17f, 0.4f, 0.11f}},
               {&parts.fruit, "fruit", {0.62f, 0.08f, 0.06f}}},
              path);
}

namespace {

std::string Num(double x) {
  std::ostringstream s;
  s << std::setprecision(7) << x;
  return s.str();
}
std::string Vec3(const Eigen::Vector3d& v) {
  return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z());
}

}  // namespace

std::string OrchardToMjcf(const Orchard& o, const PhysicsConfig& physics) {
  std::ostringstream x;
  x << "<mujoco model=\"pomona_orchard_" << o.seed << "\">\n"
    << "  <!-- Generated by Pomona: " << o.architecture << ", seed " << o.seed
    << ". World frame z up, row along x, SI units. -->\n"
    << "  <compiler angle=\"radian\" autolimits=\"true\"/>\n"
    << "  <option timestep=\"" << Num(1.0 / physics.rate_hz) << "\" gravity=\"0 0 "
    << Num(-physics.gravity_mps2) << "\" iterations=\"" << physics.solver_iterations << "\"/>\n"
    << "  <default>\n"
    << "    <default class=\"wood\"><geom type=\"capsule\" rgba=\"0.32 0.22 0.14 1\" "
       "friction=\"0.8\"/></default>\n"
    << "    <default class=\"trellis\"><geom rgba=\"0.5 0.45 0.4 1\" friction=\"0.8\"/></default>\n"
    << "    <default class=\"leaf\"><geom type=\"box\" contype=\"0\" conaffinity=\"0\" "
       "rgba=\"0.17 0.4 0.11 1\"/></default>\n"
    << "    <default class=\"fruit\"><geom type=\"sphere\" friction=\"0.6\"/></default>\n"
    << "  </default>\n"
    << "  <worldbody>\n"
    << "    <light pos=\"0 -3 6\" dir=\"0 0.4 -1\" directional=\"true\"/>\n"
    << "    <geom name=\"ground\" type=\"plane\" size=\"0 0 0.1\" rgba=\"0.28 0.36 0.16 1\"/>\n";
  for (size_t i = 0; i < o.branches.size(); ++i) {
    const Segment& s = o.branches[i];
    x << "    <geom name=\"branch_" << i << "\" class=\"wood\" fromto=\"" << Vec3(s.p0) << " "
      << Vec3(s.p1) << "\" size=\"" << Num(s.max_radius()) << "\"/>\n";
  }
  for (size_t i = 0; i < o.posts.size(); ++i) {
    const Segment& s = o.posts[i];
    x << "    <geom name=\"post_" << i << "\" class=\"trellis\" type=\"cylinder\" fromto=\""
      << Vec3(s.p0) << " " << Vec3(s.p1) << "\" size=\"" << Num(s.r0) << "\"/>\n";
  }
  for (size_t i = 0; i < o.wires.size(); ++i) {
    const Segment& s = o.wires[i];
    x << "    <geom name=\"wire_" << i << "\" class=\"trellis\" type=\"capsule\" fromto=\""
      << Vec3(s.p0) << " " << Vec3(s.p1) << "\" size=\"" << Num(s.r0) << "\"/>\n";
  }
  for (size_t i = 0; i < o.leaves.size(); ++i) {
    const Leaf& l = o.leaves[i];
    const Eigen::Quaterniond q(l.X_WL.linear());
    x << "    <geom name=\"leaf_" << i << "\" class=\"leaf\" pos=\"" << Vec3(l.X_WL.translation())
      << "\" quat=\"" << Num(q.w()) << " " << Num(q.x()) << " " << Num(q.y()) << " " << Num(q.z())
      << "\" size=\"" << Num(0.5 * l.length) << " " << Num(0.5 * l.width) << " "
      << Num(0.5 * l.thickness) << "\"/>\n";
  }
  for (const Fruit& f : o.fruits) {
    x << "    <body name=\"fruit_" << f.id << "\" pos=\"" << Vec3(f.centre) << "\">\n"
      << "      <freejoint/>\n"
      << "      <geom class=\"fruit\" size=\"" << Num(f.radius) << "\" mass=\"" << Num(f.mass)
      << "\" rgba=\"" << Num(f.colour.x()) << " " << Num(f.colour.y()) << " "
      << Num(f.colour.z()) << " 1\"/>\n"
      << "      <site name=\"stem_" << f.id << "\" pos=\"" << Vec3(f.stem_anchor - f.centre)
      << "\" size=\"0.002\"/>\n"
      << "    </body>\n";
  }
  x << "  </worldbody>\n  <equality>\n";
  for (const Fruit& f : o.fruits) {
    // Without relpose the weld holds the body at its pose in the model's reference configuration.
    x << "    <weld name=\"stem_" << f.id << "\" body1=\"fruit_" << f.id << "\"/>\n";
  }
  x << "  </equality>\n  <custom>\n";
  for (const Fruit& f : o.fruits) {
    x << "    <numeric name=\"fruit_" << f.id << "_thresholds\" data=\""
      << Num(f.pull_threshold_n) << " " << Num(f.twist_threshold_nm) << " "
      << Num(f.bend_threshold_nm) << "\"/>\n";
  }
  x << "  </custom>\n</mujoco>\n";
  return x.str();
}

void WriteOrchardMjcf(const Orchard& orchard, const PhysicsConfig& physics,
                      const std::string& path) {
  WriteFileAtomic(path, OrchardToMjcf(orchard, physics));
}

}  // namespace pomona
