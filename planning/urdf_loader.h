#pragma once

#include <string>

#include "common/robot_model.h"

namespace pomona {

// Parses a URDF file with urdfdom; mesh paths are resolved relative to the file's folder. Throws
// std::invalid_argument naming the file and the problem: a missing or malformed file (with the
// parser's own message, e.g. a revolute joint without limits), a mesh that does not exist.
RobotModel LoadUrdfFile(const std::string& path);
RobotModel LoadUrdfString(const std::string& xml, const std::string& source,
                          const std::string& base_dir);

}  // namespace pomona
