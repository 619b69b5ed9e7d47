#pragma once

#include <cmath>

#include "planning/ur5_ik.h"

namespace pomona {

// An elbow-up UR5 pose with the tool pointing forward, shared by the planning tests.
inline Vector6d Home() {
  Vector6d q;
  q << 1.5708, -1.3, 1.6, -1.9, -1.5708, 0.0;
  return q;
}

}  // namespace pomona
