#include "planning/urdf_loader.h"

#include <gtest/gtest.h>

#include <fstream>

#include "common/rng.h"

namespace pomona {
namespace {

std::string ErrorOf(const std::string& xml) {
  try {
    LoadUrdfString(xml, "test.urdf", "/tmp");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RobotModelTest, JacobianMatchesFiniteDifferences) {
  const RobotModel model = LoadUrdfFile(Ur5UrdfPath());
  const KinematicChain chain = model.Chain("base_link", "tool0");
  Rng rng(5);
  for (int n = 0; n < 50; ++n) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) q[i] = rng.Uniform(-3, 3);
    const Eigen::MatrixXd J = RobotModel::Jacobian(chain, q);
    const Eigen::Isometry3d X = RobotModel::ForwardKinematics(chain, q);
    const double h = 1e-6;
    for (int c = 0; c < 6; ++c) {
      Eigen::VectorXd dq = q;
      dq[c] += h;
      const Eigen::Isometry3d Xh = RobotModel::ForwardKinematics(chain, dq);
      const Eigen::Vector3d v = (Xh.translation() - X.translation()) / h;
      const Eigen::AngleAxisd w(Xh.linear() * X.linear().transpose());
      EXPECT_LT((J.block<3, 1>(0, c) - v).norm(), 1e-5);
      EXPECT_LT((J.block<3, 1>(3, c) - w.axis() * w.angle() / h).norm(), 1e-5);
    }
  }
}

TEST(RobotModelTest, CollisionShapesAndChains) {
  const RobotModel model = LoadUrdfFile(Ur5UrdfPath());
  EXPECT_EQ(model.name(), "ur5");
  EXPECT_EQ(model.link("link2").collisions.size(), 1u);
  EXPECT_EQ(model.link("link2").collisions[0].type, CollisionShape::Type::kCylinder);
  EXPECT_EQ(model.Chain("base_link", "wrist_camera").dof(), 6);
  // Visual meshes are resolved beside the URDF and exist; the fingers are boxes.
  ASSERT_EQ(model.link("link3").visuals.size(), 1u);
  EXPECT_EQ(model.link("link3").visuals[0].geometry.type, CollisionShape::Type::kMesh);
  EXPECT_NE(model.link("link3").visuals[0].geometry.mesh.find("meshes/link3.obj"), std::string::npos);
  EXPECT_EQ(model.link("finger0_distal").visuals[0].geometry.type, CollisionShape::Type::kBox);
  EXPECT_EQ(model.Chain("base_link", "finger2_distal").dof(), 8);
  EXPECT_THROW(model.Chain("tool0", "base_link"), std::invalid_argument);
  EXPECT_THROW(model.link("nope"), std::invalid_argument);
  EXPECT_THROW(RobotModel::ForwardKinematics(model.Chain("base_link", "tool0"),
                                             Eigen::VectorXd::Zero(3)),
               std::invalid_argument);
}

TEST(RobotModelTest, BadFilesAreNamed) {
  EXPECT_EQ(ErrorOf("<robot").rfind("test.urdf: not a valid URDF", 0), 0u);
  const std::string no_limits =
      "<robot name='r'><link name='a'/><link name='b'/><joint name='j' type='revolute'>"
      "<parent link='a'/><child link='b'/><axis xyz='0 0 1'/></joint></robot>";
  const std::string e = ErrorOf(no_limits);
  EXPECT_NE(e.find("test.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("[j]"), std::string::npos) << e;
  EXPECT_NE(e.find("limits"), std::string::npos) << e;
  const std::string missing_mesh =
      "<robot name='r'><link name='a'><collision><geometry><mesh filename='gone.stl'/>"
      "</geometry></collision></link></robot>";
  EXPECT_NE(ErrorOf(missing_mesh).find("link a: mesh 'gone.stl' not found"), std::string::npos);
  // A mesh file that is there but no mesh: named, as the renderer would need it.
  const std::string path = testing::TempDir() + "/pomona_not_a_mesh.stl";
  std::ofstream(path) << "solid nothing here\n garbage\n";
  const std::string corrupt_mesh = "<robot name='r'><link name='a'><visual><geometry><mesh filename='" + path +
                                   "'/></geometry></visual></link></robot>";
  const std::string e2 = ErrorOf(corrupt_mesh);
  EXPECT_NE(e2.find("test.urdf: link a: cannot read mesh " + path), std::string::npos) << e2;
  EXPECT_THROW(LoadUrdfFile("/nonexistent/robot.urdf"), std::invalid_argument);
}

}  // namespace
}  // namespace pomona
