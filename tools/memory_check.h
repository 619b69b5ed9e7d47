#pragma once

#include <string>

#include "common/scenario.h"

namespace pomona {

// Refuses up front (std::runtime_error, exit 1) a scenario whose episode needs more memory than
// this machine has available, naming what it would need; returns how many of `jobs` workers fit,
// saying so on stderr when that is fewer.
int CheckMemory(const Scenario& s, const std::string& source, int jobs = 1);

}  // namespace pomona
