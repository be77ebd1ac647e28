#pragma once
/// @file
/// FramePublisher: an actor's camera frames for people watching a run (issue 18 §2): at
/// most `hz` frames a second, each the agentview of the rollout in progress as a JPEG in a
/// frame_t on EVOLVE_<RUN>_FRAME, with the task, the step and the critic's latest progress
/// estimate. Lossy and bounded (a JPEG over 60000 bytes is not sent). Not thread-safe; the
/// lcm::LCM must outlive it.

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdint>
#include <string>

namespace evolve {

class FramePublisher {
 public:
  /// `hz` <= 0: Maybe never publishes.
  FramePublisher(lcm::LCM* lcm, std::string run_id, std::string sender, double hz);
  /// Publishes `rgb` (size x size x 3, upright) when a period has passed since the last one.
  void Maybe(const std::string& suite, int task, int64_t job_id, int step, const uint8_t* rgb, int size, double progress);
  long published() const { return published_; }
  long oversized() const { return oversized_; }

 private:
  lcm::LCM* lcm_;
  std::string run_id_, sender_, channel_;
  double period_s_;
  std::chrono::steady_clock::time_point last_{};
  long published_ = 0, oversized_ = 0;
};

}  // namespace evolve
