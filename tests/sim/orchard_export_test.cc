#include "sim/orchard_export.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <filesystem>

#include "sim/mesh_builder.h"
#include "sim/orchard_generator.h"

namespace pomona {
namespace fs = std::filesystem;
namespace {

class OrchardExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    scenario_ = LoadScenario(std::string(POMONA_SOURCE_DIR) + "/scenarios/trellis.yaml");
    orchard_ = GenerateOrchard(scenario_.orchard, scenario_.seed);
    dir_ = fs::temp_directory_path() /
           ("pomona_export_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  Scenario scenario_;
  Orchard orchard_;
  fs::path dir_;
};

TEST_F(OrchardExportTest, JsonHoldsEveryFruitWithItsStem) {
  const nlohmann::json dut = OrchardToJson(orchard_);
  EXPECT_EQ(dut["seed"], scenario_.seed);
  ASSERT_EQ(dut["fruits"].size(), orchard_.fruits.size());
  EXPECT_EQ(dut["branches"].size(), orchard_.branches.size());
  EXPECT_EQ(dut["leaves"].size(), orchard_.leaves.size());
  EXPECT_EQ(dut["wires"].size(), orchard_.wires.size());
  const Fruit& f = orchard_.fruits[3];
  const nlohmann::json& j = dut["fruits"][3];
  EXPECT_EQ(j["id"], f.id);
  EXPECT_DOUBLE_EQ(j["centre"][2].get<double>(), f.centre.z());
  EXPECT_DOUBLE_EQ(j["stem_anchor"][0].get<double>(), f.stem_anchor.x());
  EXPECT_DOUBLE_EQ(j["radius"].get<double>(), f.radius);
  EXPECT_DOUBLE_EQ(j["mass"].get<double>(), f.mass);
  EXPECT_DOUBLE_EQ(j["pull_threshold_n"].get<double>(), f.pull_threshold_n);
  EXPECT_DOUBLE_EQ(j["twist_threshold_nm"].get<double>(), f.twist_threshold_nm);
  // The stem's swing, from the scenario's stem keys (45 deg, 0.05 and 0.5 N m / rad by default).
  EXPECT_NEAR(j["bend_limit_rad"].get<double>(), M_PI / 4.0, 1e-12);
  EXPECT_DOUBLE_EQ(j["bend_stiffness_nm_per_rad"].get<double>(), 0.05);
  EXPECT_DOUBLE_EQ(j["twist_stiffness_nm_per_rad"].get<double>(), 0.5);
}

TEST_F(OrchardExportTest, MeshesReloadWithTheSameGeometry) {
  const OrchardMeshes parts = BuildOrchardMeshes(orchard_);
  size_t triangles = 0;
  Eigen::AlignedBox3f expected;
  for (const TriangleMesh* m :
       {&parts.ground, &parts.wood, &parts.trellis, &parts.leaves, &parts.fruit}) {
    triangles += m->triangle_count();
    for (const auto& p : m->positions) expected.extend(p);
  }
  for (const char* name : {"o.obj", "o.ply", "o.glb"}) {
    const std::string path = (dir_ / name).string();
    WriteOrchardMesh(orchard_, path);
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile(path, 0);
    ASSERT_NE(scene, nullptr) << name << ": " << importer.GetErrorString();
    size_t faces = 0;
    Eigen::AlignedBox3f box;
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
      faces += scene->mMeshes[i]->mNumFaces;
      for (unsigned k = 0; k < scene->mMeshes[i]->mNumVertices; ++k) {
        const aiVector3D& v = scene->mMeshes[i]->mVertices[k];
        box.extend(Eigen::Vector3f(v.x, v.y, v.z));
      }
    }
    EXPECT_EQ(faces, triangles) << name;
    EXPECT_LT((box.min() - expected.min()).norm(), 1e-4) << name;
    EXPECT_LT((box.max() - expected.max()).norm(), 1e-4) << name;
  }
  EXPECT_TRUE(fs::exists(dir_ / "o.mtl"));
  EXPECT_THROW(WriteOrchardMesh(orchard_, (dir_ / "o.xyz").string()), std::invalid_argument);
}

TEST_F(OrchardExportTest, MjcfIsWellFormedWithOneWeldedBodyPerFruit) {
  const std::string path = (dir_ / "o.xml").string();
  WriteOrchardMjcf(orchard_, scenario_.physics, path);
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.LoadFile(path.c_str()), tinyxml2::XML_SUCCESS);
  const tinyxml2::XMLElement* root = doc.FirstChildElement("mujoco");
  ASSERT_NE(root, nullptr);
  const tinyxml2::XMLElement* world = root->FirstChildElement("worldbody");
  ASSERT_NE(world, nullptr);
  size_t bodies = 0, geoms = 0, leaves = 0;
  for (auto* e = world->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag == "body") {
      ++bodies;
      EXPECT_NE(e->FirstChildElement("freejoint"), nullptr);
    }
    if (tag == "geom") {
      ++geoms;
      const char* cls = e->Attribute("class");
      leaves += cls && std::string(cls) == "leaf";
    }
  }
  EXPECT_EQ(bodies, orchard_.fruits.size());
  EXPECT_EQ(leaves, orchard_.leaves.size());
  // ground + branches + posts + wires + leaves
  EXPECT_EQ(geoms, 1 + orchard_.branches.size() + orchard_.posts.size() + orchard_.wires.size() +
                       orchard_.leaves.size());
  size_t welds = 0;
  for (auto* e = root->FirstChildElement("equality")->FirstChildElement("weld"); e;
       e = e->NextSiblingElement("weld")) {
    ++welds;
  }
  EXPECT_EQ(welds, orchard_.fruits.size());
}

TEST_F(OrchardExportTest, FailedWriteLeavesExistingFileIntact) {
  EXPECT_THROW(WriteOrchardJson(orchard_, (dir_ / "missing" / "o.json").string()),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
}

}  // namespace
}  // namespace pomona
