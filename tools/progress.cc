#include "tools/progress.h"

#include <unistd.h>

#include <cstdio>

namespace pomona {

ProgressBar::ProgressBar(std::string label, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      start_(std::chrono::steady_clock::now()),
      tty_(isatty(STDERR_FILENO)) {}

void ProgressBar::Update(int done, int total, const std::string& note) {
  if (first_done_ < 0) first_done_ = done - 1;  // the clock runs from construction
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const int fresh = done - first_done_;
  const double rate = t > 0 ? fresh / t : 0.0;
  const double eta = rate > 0 ? (total - done) / rate : 0.0;
  const int decile = total > 0 ? 10 * done / total : 10;
  if (!tty_ && decile == last_decile_ && done != total) return;
  last_decile_ = decile;
  constexpr int kWidth = 30;
  const int filled = total > 0 ? kWidth * done / total : kWidth;
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "%s%s [%s] %d/%d  %.1f %s/s  ETA %.0f s%s%s%s", tty_ ? "\r" : "",
               label_.c_str(), bar.c_str(), done, total, rate, unit_.c_str(), eta,
               note.empty() ? "" : "  ", note.c_str(), tty_ ? "   " : "\n");
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace pomona
