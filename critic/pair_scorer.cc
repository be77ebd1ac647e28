#include "critic/pair_scorer.h"

#include <cstring>

#include "learner/instruction_tokenizer.h"

namespace evolve {

PairScorer::PairScorer(const ProgressCritic& critic, const nn::Vec& params, int cache_entries)
    : critic_(critic), params_(params), cache_(cache_entries) {}

void PairScorer::Score(const std::vector<Pair>& pairs, std::vector<float>* values, int image) {
  const int n = static_cast<int>(pairs.size());
  values->assign(n, 0.0f);
  if (n == 0) return;
  const int s = image > 0 ? image : critic_.config().image, plane = s * s * 3, frame = 2 * plane;
  const auto& tok = InstructionTokenizer::Benchmark();
  pairs_scored_ += n;
  if (cache_.capacity() == 0) {
    ProgressCritic::ResizeBatch(n, s, &batch_);
    for (int i = 0; i < n; ++i) {
      critic_.SetFrame(pairs[i].a, pairs[i].a + plane, s, &batch_, i, 0);
      critic_.SetFrame(pairs[i].b, pairs[i].b + plane, s, &batch_, i, 1);
      batch_.tokens[i] = tok.Encode(*pairs[i].instruction);
    }
    critic_.Forward(params_.data(), batch_, &ws_);
    for (int i = 0; i < n; ++i) (*values)[i] = ws_.value(i, 0);
    frames_encoded_ += 2 * n;
    return;
  }
  const int K = critic_.keypoint_size();
  ka_.resize(n, K);
  kb_.resize(n, K);
  // Each side of each pair: its encoding from the cache, or a slot among the frames to
  // encode (a frame that two pairs of this batch share takes one slot).
  struct Need {
    const uint8_t* frame;
    const std::string* instruction;
    std::vector<std::pair<int, int>> uses;  // (pair, side)
  };
  std::vector<Need> need;
  for (int i = 0; i < n; ++i) {
    for (int side = 0; side < 2; ++side) {
      const uint8_t* f = side == 0 ? pairs[i].a : pairs[i].b;
      const std::string& instr = *pairs[i].instruction;
      if (const std::vector<float>* e = cache_.Find(f, frame, instr)) {
        (side == 0 ? ka_ : kb_).row(i) = Eigen::Map<const Eigen::RowVectorXf>(e->data(), K);
        continue;
      }
      bool shared = false;
      for (Need& q : need)
        if (*q.instruction == instr && std::memcmp(q.frame, f, frame) == 0) {
          q.uses.emplace_back(i, side);
          shared = true;
          break;
        }
      if (!shared) need.push_back({f, &instr, {{i, side}}});
    }
  }
  const int m = static_cast<int>(need.size());
  if (m > 0) {
    // The frames to encode as side a of a batch (SetFrame's layout); side b stays unused.
    frames_.a.resize(m, 6 * critic_.config().image * critic_.config().image);
    frame_tokens_.assign(m, {});
    for (int j = 0; j < m; ++j) {
      critic_.SetFrame(need[j].frame, need[j].frame + plane, s, &frames_, j, 0);
      frame_tokens_[j] = tok.Encode(*need[j].instruction);
    }
    critic_.Encode(params_.data(), frames_.a, frame_tokens_, &enc_ws_);
    frames_encoded_ += m;
    const nn::Mat& kp = enc_ws_.enc.kp;
    for (int j = 0; j < m; ++j) {
      for (const auto& [i, side] : need[j].uses) (side == 0 ? ka_ : kb_).row(i) = kp.row(j);
      cache_.Insert(need[j].frame, frame, *need[j].instruction, std::vector<float>(kp.row(j).data(), kp.row(j).data() + K));
    }
  }
  pair_tokens_.assign(n, {});
  for (int i = 0; i < n; ++i) pair_tokens_[i] = tok.Encode(*pairs[i].instruction);
  critic_.EncodeLanguage(params_.data(), pair_tokens_, &ws_.emb, &cond_);
  critic_.Head(params_.data(), ka_, kb_, ws_.emb, &ws_);
  for (int i = 0; i < n; ++i) (*values)[i] = ws_.value(i, 0);
}

}  // namespace evolve
