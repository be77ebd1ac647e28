#pragma once
/// @file
/// SftDataset: demonstration frames prepared for supervised finetuning. Images are
/// downsampled once to the policy's input size at load; each sample is one time step with
/// its target chunk (the next 8 actions, the last one repeated past the end). Read-only
/// after Load; safe to read from many threads.

#include <cstdint>
#include <string>
#include <vector>

#include "learner/observation.h"
#include "learner/vla_policy.h"

namespace evolve {

/// Which recorded actions become the SFT targets.
enum class ActionLabels {
  kAuto,      ///< the expert's commands where a demonstration has them, else the executed actions
  kExpert,    ///< the expert's commands before execution noise; a demonstration without them is an error
  kExecuted,  ///< the executed actions (noise included)
};
/// "auto", "expert" or "executed"; throws std::invalid_argument naming the accepted values.
ActionLabels ParseActionLabels(const std::string& text);

class SftDataset {
 public:
  struct Frame {
    std::vector<uint8_t> agentview, eye_in_hand;  ///< image x image x 3
    std::array<float, kProprioDims> proprio;
    std::array<int, kTokens> target;
    int tokens_index;  ///< into instructions()
  };

  /// Loads `paths`, keeping at most `demos_per_task` demonstrations of each (file, task)
  /// (0: all) and none of suite `exclude_suite` (task names start with the suite's name).
  /// Targets come from the actions `labels` picks. Throws std::runtime_error naming the
  /// file on a bad dataset.
  void Load(const std::vector<std::string>& paths, int demos_per_task, int image,
            const std::string& exclude_suite = "", ActionLabels labels = ActionLabels::kAuto);

  /// Consecutive frames of one demonstration.
  struct Span {
    int first, length;
  };
  const std::vector<Frame>& frames() const { return frames_; }
  const std::vector<Span>& demos() const { return spans_; }
  const std::vector<std::vector<int>>& instruction_tokens() const { return tokens_; }
  /// The distinct instructions, in the order instruction_tokens() encodes them.
  const std::vector<std::string>& instructions() const { return instructions_; }
  int num_demos() const { return num_demos_; }
  /// Demonstrations whose targets are the expert's commands (the rest: executed actions).
  int num_expert_labelled() const { return num_expert_labelled_; }
  int image() const { return image_; }

 private:
  std::vector<Frame> frames_;
  std::vector<Span> spans_;
  std::vector<std::vector<int>> tokens_;
  std::vector<std::string> instructions_;
  int num_demos_ = 0, num_expert_labelled_ = 0, image_ = 0;
};

}  // namespace evolve
