#include "learner/sft_schedule.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace evolve {

namespace {
constexpr double kFewFrames = 150, kManyFrames = 1500, kWideFrames = 1500;
constexpr int kFewSteps = 2000, kManySteps = 6000, kNarrow = 128, kWide = 256;
}  // namespace

SftSchedule ChooseSftSchedule(double frames_per_task) {
  if (!(frames_per_task > 0))
    throw std::invalid_argument("ChooseSftSchedule: frames per task must be > 0, got " + std::to_string(frames_per_task));
  SftSchedule s;
  if (frames_per_task <= kFewFrames) {
    s.steps = kFewSteps;
  } else if (frames_per_task >= kManyFrames) {
    s.steps = kManySteps;
  } else {
    const double f = std::log(frames_per_task / kFewFrames) / std::log(kManyFrames / kFewFrames);
    s.steps = static_cast<int>(std::lround((kFewSteps + f * (kManySteps - kFewSteps)) / 100.0)) * 100;
  }
  s.hidden = frames_per_task >= kWideFrames ? kWide : kNarrow;
  return s;
}

std::string SftSchedule::Describe(double frames_per_task) const {
  char line[160];
  std::snprintf(line, sizeof(line), "%.0f frames per task: %d steps, hidden %d (chosen from the data; --steps, --hidden override)",
                frames_per_task, steps, hidden);
  return line;
}

}  // namespace evolve
