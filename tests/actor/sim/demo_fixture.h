#pragma once
// Test helper: a blank demonstration of `n` frames (all-zero images, proprioception and
// actions) whose arrays agree, for tests that only care about a few fields.
#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "actor/sim/demo_dataset.h"

namespace evolve::testing {

inline Demo BlankDemo(const std::string& task_name, const std::string& instruction, int image_size, int n = 1) {
  Demo d;
  d.task_name = task_name;
  d.instruction = instruction;
  d.image_size = image_size;
  d.actions.assign(n * 7, 0);
  d.agentview.assign(static_cast<size_t>(n) * image_size * image_size * 3, 0);
  d.eye_in_hand.assign(d.agentview.size(), 0);
  d.ee_pos.assign(n * 3, 0);
  d.ee_ori.assign(n * 3, 0);
  d.gripper.assign(n * 2, 0);
  d.rewards.assign(n, 0);
  d.dones.assign(n, 0);
  return d;
}

// Writes `demos` to a fresh file in the temporary folder (named after `stem` and this
// process) and returns its path; throws with the writer's error.
inline std::string WriteTempDemos(const std::string& stem, const std::vector<Demo>& demos) {
  const std::string path =
      (std::filesystem::temp_directory_path() / (stem + "_" + std::to_string(getpid()) + ".hdf5")).string();
  std::string error;
  auto w = DemoWriter::Create(path, "{}", "{}", &error);
  if (!w) throw std::runtime_error(error);
  for (const Demo& d : demos) w->Write(d);
  if (!w->Close(&error)) throw std::runtime_error(error);
  return path;
}

}  // namespace evolve::testing
