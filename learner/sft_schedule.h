#pragma once
/// @file
/// SftSchedule: how long `evolve sft` trains and how wide the policy's head is when the user
/// does not say, chosen from the data (issue 19): a user who runs it without flags gets the
/// README's SFT figures.
///
/// The measure is frames per task (the dataset's frames over its distinct instructions):
/// one demonstration per task is 46-98 frames per task here, 50 per task 2,300 (object) to
/// 4,900 (long). Steps: 2000 up to 150 frames per task (the 1-demo table), 6000 from 1,500
/// (the 50-demo table), log-linear between. Width: 128, and 256 from 1,500 frames per task
/// (every 50-demo suite: long's 46.0% at 128 became 61.8% at 256 in whole chunks; goal's
/// 89.0 / 85.8% at 128 became 92.6 / 97.8% at 256 with the execution evolve sft chooses, two
/// demonstration blocks; spatial and object at 256 are in the README). The anchors are
/// where the figures were measured; data between them (for example 10 demonstrations per
/// task) gets the interpolation, unmeasured. Pure logic.

#include <string>

namespace evolve {

struct SftSchedule {
  int steps = 0;
  int hidden = 0;
  /// One line for the user: the measure and what it chose.
  std::string Describe(double frames_per_task) const;
};

/// The schedule for data of `frames_per_task` frames per task (> 0; throws
/// std::invalid_argument with the value otherwise).
SftSchedule ChooseSftSchedule(double frames_per_task);

}  // namespace evolve
