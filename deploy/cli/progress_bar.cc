#include "deploy/cli/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace evolve {

ProgressBar::ProgressBar(std::string label, long total, long already_done)
    : label_(std::move(label)),
      total_(std::max(1L, total)),
      base_(std::clamp(already_done, 0L, total_)),
      done_(base_),
      tty_(isatty(STDERR_FILENO)) {
  start_ = last_draw_ = std::chrono::steady_clock::now();
  Draw(true);
}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Add(long n, const std::string& note) {
  done_ = std::min(total_, done_ + n);
  if (!note.empty()) note_ = note;
  Draw(false);
}

void ProgressBar::Finish() {
  if (finished_) return;
  if (tty_ || last_drawn_ != done_) Draw(true);
  if (tty_) std::fputc('\n', stderr);
  finished_ = true;
}

void ProgressBar::Draw(bool force) {
  auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const int decile = static_cast<int>(10 * done_ / total_);
  if (tty_) {
    if (!force && now - last_draw_ < std::chrono::milliseconds(100) && done_ < total_) return;
  } else if (!force && decile == last_decile_) {
    return;
  }
  last_draw_ = now;
  last_decile_ = decile;
  last_drawn_ = done_;
  const int width = 30;
  const int filled = static_cast<int>(width * done_ / total_);
  const double rate = elapsed > 0 ? (done_ - base_) / elapsed : 0.0;
  const double eta = rate > 0 ? (total_ - done_) / rate : 0.0;
  std::string bar(filled, '#');
  bar += std::string(width - filled, '.');
  std::fprintf(stderr, "%s%s [%s] %ld/%ld %.1f/s eta %.0fs %s%s", tty_ ? "\r" : "", label_.c_str(),
               bar.c_str(), done_, total_, rate, eta, note_.c_str(), tty_ ? "\033[K" : "\n");
  std::fflush(stderr);
}

}  // namespace evolve
