#include "planning/urdf_loader.h"

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace pomona {
namespace {

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  return X;
}


// The box holding a mesh file's vertices, each scaled by `scale` (as the renderer draws them).
// Throws naming the file when assimp cannot read it or it has no vertices.
Eigen::AlignedBox3d MeshBounds(const std::string& path, const Eigen::Vector3d& scale, const std::string& what) {
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, 0);
  if (!scene) throw std::invalid_argument(what + ": cannot read mesh " + path + ": " + importer.GetErrorString());
  Eigen::AlignedBox3d box;
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const aiMesh* m = scene->mMeshes[i];
    for (unsigned k = 0; k < m->mNumVertices; ++k) {
      box.extend(Eigen::Vector3d(m->mVertices[k].x, m->mVertices[k].y, m->mVertices[k].z).cwiseProduct(scale));
    }
  }
  if (box.isEmpty()) throw std::invalid_argument(what + ": cannot read mesh " + path + ": it has no vertices");
  return box;
}

// One geometry of a link; meshes resolved beside the URDF. Throws for a missing mesh.
CollisionShape Shape(const urdf::Geometry& g, const urdf::Pose& origin, const std::string& source,
                     const std::string& link, const std::string& base_dir) {
  CollisionShape s;
  s.X_LS = ToIsometry(origin);
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      s.type = CollisionShape::Type::kBox;
      s.size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& y = static_cast<const urdf::Cylinder&>(g);
      s.type = CollisionShape::Type::kCylinder;
      s.size = Eigen::Vector3d(y.radius, y.length, 0.0);
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& y = static_cast<const urdf::Sphere&>(g);
      s.type = CollisionShape::Type::kSphere;
      s.size = Eigen::Vector3d(y.radius, 0.0, 0.0);
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& y = static_cast<const urdf::Mesh&>(g);
      s.type = CollisionShape::Type::kMesh;
      std::string file = y.filename;
      if (file.rfind("file://", 0) == 0) file = file.substr(7);
      const std::filesystem::path p = std::filesystem::path(file).is_absolute()
                                          ? std::filesystem::path(file)
                                          : std::filesystem::path(base_dir) / file;
      if (!std::filesystem::exists(p)) {
        throw std::invalid_argument(source + ": link " + link + ": mesh '" + y.filename +
                                    "' not found (looked for " + p.string() + ")");
      }
      s.mesh = p.string();
      s.size = Eigen::Vector3d(y.scale.x, y.scale.y, y.scale.z);
      s.mesh_bounds = MeshBounds(s.mesh, s.size, source + ": link " + link);
      break;
    }
  }
  return s;
}

// Collects urdfdom's error messages (it reports through console_bridge) so they can be named in
// the exception instead of being printed.
class ParserMessages : public console_bridge::OutputHandler {
 public:
  ParserMessages() { console_bridge::useOutputHandler(this); }
  ~ParserMessages() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_.empty()) first_ = text;
  }
  const std::string& first() const { return first_; }

 private:
  std::string first_;
};

}  // namespace

RobotModel LoadUrdfFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": URDF file not found");
  std::stringstream text;
  text << in.rdbuf();
  return LoadUrdfString(text.str(), path, std::filesystem::path(path).parent_path().string());
}

RobotModel LoadUrdfString(const std::string& xml, const std::string& source,
                          const std::string& base_dir) {
  urdf::ModelInterfaceSharedPtr m;
  std::string parser_error;
  {
    ParserMessages messages;
    m = urdf::parseURDF(xml);
    parser_error = messages.first();
  }
  if (!m) {
    throw std::invalid_argument(source + ": not a valid URDF" +
                                (parser_error.empty() ? "" : ": " + parser_error));
  }
  std::map<std::string, RobotLink> links;
  std::vector<RobotJoint> joints;
  for (const auto& [name, l] : m->links_) {
    RobotLink link;
    link.name = name;
    if (l->inertial) {
      link.mass = l->inertial->mass;
      link.X_LI = ToIsometry(l->inertial->origin);
      // Principal moments (the off-diagonal terms of the shipped URDFs are zero).
      link.inertia_diagonal = Eigen::Vector3d(l->inertial->ixx, l->inertial->iyy, l->inertial->izz);
    }
    for (const auto& c : l->collision_array) {
      if (c && c->geometry) link.collisions.push_back(Shape(*c->geometry, c->origin, source, name, base_dir));
    }
    for (const auto& v : l->visual_array) {
      if (!v || !v->geometry) continue;
      VisualShape vs;
      vs.geometry = Shape(*v->geometry, v->origin, source, name, base_dir);
      if (v->material && v->material->color.a > 0.0f) {
        vs.colour = Eigen::Vector3f(v->material->color.r, v->material->color.g, v->material->color.b);
      }
      link.visuals.push_back(vs);
    }
    links[name] = link;
  }
  for (const auto& [name, j] : m->joints_) {
    RobotJoint joint;
    joint.name = name;
    joint.parent = j->parent_link_name;
    joint.child = j->child_link_name;
    joint.X_PJ = ToIsometry(j->parent_to_joint_origin_transform);
    joint.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
    switch (j->type) {
      case urdf::Joint::REVOLUTE:
        joint.type = RobotJoint::Type::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        joint.type = RobotJoint::Type::kContinuous;
        break;
      case urdf::Joint::PRISMATIC:
        joint.type = RobotJoint::Type::kPrismatic;
        break;
      case urdf::Joint::FIXED:
        joint.type = RobotJoint::Type::kFixed;
        break;
      default:
        throw std::invalid_argument(source + ": joint " + name +
                                    ": only revolute, continuous, prismatic and fixed joints");
    }
    if (joint.type != RobotJoint::Type::kFixed) {
      if (joint.axis.norm() < 1e-9) {
        throw std::invalid_argument(source + ": joint " + name + " has a zero axis");
      }
      joint.axis.normalize();
    }
    if (joint.type == RobotJoint::Type::kRevolute || joint.type == RobotJoint::Type::kPrismatic) {
      if (!j->limits || j->limits->upper <= j->limits->lower) {
        throw std::invalid_argument(source + ": joint " + name + " has no limits");
      }
    }
    if (j->limits) {
      joint.lower = j->limits->lower;
      joint.upper = j->limits->upper;
      joint.velocity = j->limits->velocity;
      joint.effort = j->limits->effort;
    }
    if (joint.type == RobotJoint::Type::kContinuous) {
      joint.lower = -1e9;
      joint.upper = 1e9;
    }
    if (j->dynamics) joint.damping = j->dynamics->damping;
    joints.push_back(joint);
  }
  return RobotModel(m->getName(), std::move(links), std::move(joints));
}

}  // namespace pomona

