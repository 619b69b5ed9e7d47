#pragma once

#include <chrono>
#include <string>

namespace pomona {

// A one-line progress bar on stderr with count, rate and ETA; redrawn in place on a terminal,
// printed every 10 % otherwise (CI logs).
class ProgressBar {
 public:
  ProgressBar(std::string label, std::string unit);
  // `note` (e.g. the running loss) is printed after the ETA.
  void Update(int done, int total, const std::string& note = "");
  void Finish();

 private:
  std::string label_, unit_;
  std::chrono::steady_clock::time_point start_;
  bool tty_;
  int last_decile_ = -1;
  int first_done_ = -1;  // items already done before this run (resume)
};

}  // namespace pomona
