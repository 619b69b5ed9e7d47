#pragma once

// report.html of `pomona report`: one self-contained page (inline SVG, no scripts, nothing
// fetched) of one or more runs side by side: the success rate with its Wilson 95 % interval, the
// outcomes, success by fruit distance, height and occlusion, the centre and orientation error,
// the cycle time and where it goes, planning times, and every episode with its seed, the command
// that replays it, and its recording where the run made one.

#include <string>
#include <vector>

#include "episode/batch.h"

namespace pomona {

struct HtmlRun {
  std::string label;        // how the page names the run (its folder)
  std::string dir;          // the run folder, as the page's links reach it
  std::string record_link;  // the run's --record folder as the page's links reach it; "" if none
  RunFolder folder;
};

std::string HtmlReport(const std::vector<HtmlRun>& runs);

}  // namespace pomona
