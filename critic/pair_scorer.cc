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
    // Forward pair by pair (two encodings each): the path before issue 15 §4, for comparison.
    ProgressCritic::ResizeBatch(1, s, &batch_);
    for (int i = 0; i < n; ++i) {
      critic_.SetFrame(pairs[i].a, pairs[i].a + plane, s, &batch_, 0, 0);
      critic_.SetFrame(pairs[i].b, pairs[i].b + plane, s, &batch_, 0, 1);
      batch_.tokens[0] = tok.Encode(*pairs[i].instruction);
      critic_.Forward(params_.data(), batch_, &ws_);
      (*values)[i] = ws_.value(0, 0);
    }
    frames_encoded_ += 2 * n;
    return;
  }
  const int K = critic_.keypoint_size();
  ka_.resize(1, K);
  kb_.resize(1, K);
  frames_.a.resize(1, 6 * critic_.config().image * critic_.config().image);
  for (int i = 0; i < n; ++i) {
    const Language& lang = LanguageOf(*pairs[i].instruction);
    // Each side's encoding: from the cache, or encoded alone and cached (a frame two pairs
    // of this batch share is encoded by the first and found by the second).
    for (int side = 0; side < 2; ++side) {
      const uint8_t* f = side == 0 ? pairs[i].a : pairs[i].b;
      nn::Mat& row = side == 0 ? ka_ : kb_;
      if (const std::vector<float>* e = cache_.Find(f, frame, *pairs[i].instruction)) {
        row.row(0) = Eigen::Map<const Eigen::RowVectorXf>(e->data(), K);
        continue;
      }
      critic_.SetFrame(f, f + plane, s, &frames_, 0, 0);
      critic_.EncodeImages(params_.data(), frames_.a, lang.cond, &enc_ws_);
      ++frames_encoded_;
      row.row(0) = enc_ws_.enc.kp.row(0);
      cache_.Insert(f, frame, *pairs[i].instruction, std::vector<float>(row.data(), row.data() + K));
    }
    critic_.Head(params_.data(), ka_, kb_, lang.emb, &ws_);
    (*values)[i] = ws_.value(0, 0);
  }
}

const PairScorer::Language& PairScorer::LanguageOf(const std::string& instruction) {
  auto it = language_.find(instruction);
  if (it != language_.end()) return it->second;
  if (language_.size() >= 1024) language_.clear();  // a sender of endless instructions cannot grow it
  Language& l = language_[instruction];
  critic_.EncodeLanguage(params_.data(), {InstructionTokenizer::Benchmark().Encode(instruction)}, &l.emb, &l.cond);
  return l;
}

}  // namespace evolve
