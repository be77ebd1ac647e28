#pragma once
/// @file
/// Demonstration files in LIBERO's robomimic HDF5 layout (DESIGN.md section 6):
///   data/                      attrs: problem_info (JSON: suite, tasks with their language
///                              instructions), env_args (JSON), total, format_version
///   data/demo_<i>/             attrs: num_samples, task_index, task_name,
///                              language_instruction, init_seed
///   data/demo_<i>/actions      N x 7 float64, the actions executed
///   data/demo_<i>/expert_actions  N x 7 float64, optional: the scripted expert's commands
///                              before execution noise (the SFT labels; absent in files
///                              from elsewhere, e.g. human demonstrations)
///   data/demo_<i>/obs/agentview_rgb, obs/eye_in_hand_rgb   N x H x W x 3 uint8
///   data/demo_<i>/obs/ee_pos, obs/ee_ori (N x 3), obs/gripper_states (N x 2) float64
///   data/demo_<i>/rewards, dones   N float64 / uint8
/// DemoWriter writes to "<path>.partial" and renames on Close(), so a crash never leaves a
/// file that looks complete. Neither class is thread-safe; use one per thread.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace evolve {

/// One demonstration held in memory.
struct Demo {
  int task_index = 0;
  std::string task_name, instruction;
  uint64_t init_seed = 0;
  int image_size = 0;                     ///< H = W
  std::vector<double> actions;            ///< N x 7, executed
  std::vector<double> expert_actions;     ///< N x 7 commands before noise, or empty
  std::vector<uint8_t> agentview, eye_in_hand;  ///< N x H x W x 3 each
  std::vector<double> ee_pos, ee_ori;     ///< N x 3
  std::vector<double> gripper;            ///< N x 2
  std::vector<double> rewards;            ///< N
  std::vector<uint8_t> dones;             ///< N
  int num_samples() const { return static_cast<int>(rewards.size()); }
};

class DemoWriter {
 public:
  /// Creates "<path>.partial". Returns null and sets `*error` when it cannot be created.
  /// `problem_info` and `env_args` are JSON texts stored as attributes of data/.
  static std::unique_ptr<DemoWriter> Create(const std::string& path, const std::string& problem_info,
                                            const std::string& env_args, std::string* error);
  ~DemoWriter();
  /// Appends demo_<count()>. Throws std::runtime_error on an HDF5 failure.
  void Write(const Demo& demo);
  /// Writes the totals and renames the file into place. Returns false and sets `*error`.
  bool Close(std::string* error);
  int count() const { return count_; }

 private:
  DemoWriter() = default;
  std::string path_;
  long long file_ = -1, data_ = -1;
  int count_ = 0;
  long long total_ = 0;
};

class DemoReader {
 public:
  /// Opens a demonstration file; returns null and sets `*error` (naming the file and what is
  /// missing or malformed) when it is not a readable file of this layout.
  static std::unique_ptr<DemoReader> Open(const std::string& path, std::string* error);
  ~DemoReader();
  int num_demos() const { return num_demos_; }
  const std::string& problem_info() const { return problem_info_; }
  /// Reads demo `index` in [0, num_demos()); throws std::runtime_error naming what is wrong.
  Demo Read(int index) const;

 private:
  DemoReader() = default;
  std::string path_, problem_info_;
  long long file_ = -1;
  int num_demos_ = 0;
};

}  // namespace evolve
