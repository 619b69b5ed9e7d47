#include "common/profile.h"

namespace pomona {

StageTimes& ThreadStageTimes() {
  thread_local StageTimes tally{};
  return tally;
}

}  // namespace pomona
