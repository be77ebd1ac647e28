#include "learner/sft_dataset.h"

#include <map>
#include <stdexcept>

#include "actor/sim/demo_dataset.h"
#include "learner/instruction_tokenizer.h"

namespace evolve {

ActionLabels ParseActionLabels(const std::string& text) {
  if (text == "auto") return ActionLabels::kAuto;
  if (text == "expert") return ActionLabels::kExpert;
  if (text == "executed") return ActionLabels::kExecuted;
  throw std::invalid_argument("action labels must be auto, expert or executed, got '" + text + "'");
}

void SftDataset::Load(const std::vector<std::string>& paths, int demos_per_task, int image,
                      const std::string& exclude_suite, ActionLabels labels) {
  image_ = image;
  const auto& tok = InstructionTokenizer::Benchmark();
  std::map<std::string, int> instruction_index;
  for (const auto& path : paths) {
    std::string error;
    auto reader = DemoReader::Open(path, &error);
    if (!reader) throw std::runtime_error(error);
    std::map<int, int> taken;  // task index -> demos kept
    for (int d = 0; d < reader->num_demos(); ++d) {
      const Demo demo = reader->Read(d);
      if (demos_per_task > 0 && taken[demo.task_index] >= demos_per_task) continue;
      if (!exclude_suite.empty() && demo.task_name.rfind(exclude_suite + "_", 0) == 0) continue;
      ++taken[demo.task_index];
      ++num_demos_;
      auto [it, fresh] = instruction_index.emplace(demo.instruction, static_cast<int>(tokens_.size()));
      if (fresh) {
        tokens_.push_back(tok.Encode(demo.instruction));
        instructions_.push_back(demo.instruction);
      }
      const bool expert = labels != ActionLabels::kExecuted && !demo.expert_actions.empty();
      if (labels == ActionLabels::kExpert && !expert) {
        throw std::runtime_error(path + ": demo " + std::to_string(d) +
                                 " has no expert_actions (not recorded by evolve demos); use the executed actions");
      }
      num_expert_labelled_ += expert;
      const std::vector<double>& actions = expert ? demo.expert_actions : demo.actions;
      const int n = demo.num_samples(), S = demo.image_size;
      spans_.push_back({static_cast<int>(frames_.size()), n});
      const size_t plane = static_cast<size_t>(S) * S * 3;
      GraspCycleCounter cycles;  // over the executed actions before frame t, as a rollout counts them
      for (int t = 0; t < n; ++t) {
        if (t > 0) cycles.Add(demo.actions[(t - 1) * 7 + 6]);
        Frame f;
        f.agentview.resize(image * image * 3);
        f.eye_in_hand.resize(image * image * 3);
        DownsampleImage(demo.agentview.data() + t * plane, S, image, f.agentview.data());
        DownsampleImage(demo.eye_in_hand.data() + t * plane, S, image, f.eye_in_hand.data());
        f.proprio = PolicyProprio(&demo.ee_pos[t * 3], &demo.ee_ori[t * 3], &demo.gripper[t * 2], cycles.cycles());
        for (int k = 0; k < kChunk; ++k) {
          const int src = std::min(t + k, n - 1);
          for (int j = 0; j < kActionDims; ++j) f.target[k * kActionDims + j] = ActionToBin(actions[src * 7 + j]);
        }
        f.tokens_index = it->second;
        frames_.push_back(std::move(f));
      }
    }
  }
  if (frames_.empty()) throw std::runtime_error("no demonstration frames loaded");
}

}  // namespace evolve
