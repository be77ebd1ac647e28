#pragma once
/// @file
/// ProgressBar: a one-line text progress bar on stderr ("label [#####.....] 12/40 3.1/s
/// eta 9s note"). Redraws at most every 100 ms; when stderr is not a terminal it prints a
/// plain line at every 10%. One thread only.

#include <chrono>
#include <string>

namespace evolve {

class ProgressBar {
 public:
  /// @param total number of units of work (> 0).
  /// @param already_done units done before this bar began (a resumed job's): they fill the
  ///   bar but are not counted in the rate and the eta.
  ProgressBar(std::string label, long total, long already_done = 0);
  ~ProgressBar();
  /// Advances by `n` units and sets the trailing note (e.g. "loss 0.31").
  void Add(long n = 1, const std::string& note = "");
  /// Draws the final state and ends the line.
  void Finish();

 private:
  void Draw(bool force);
  std::string label_, note_;
  long total_, base_, done_, last_drawn_ = -1;
  int last_decile_ = -1;
  bool tty_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace evolve
