#pragma once
/// @file
/// PairScorer: scores batches of frame pairs with a ProgressCritic, encoding each distinct
/// frame once. A frame already in its EncodingCache (a milestone scored as the newer frame
/// of an earlier check) is not encoded again; the frames a batch still needs are encoded
/// together, each once even when several pairs share it; then the head scores every pair.
/// The values are ProgressCritic::Forward's up to float rounding: the convolutions run
/// frame by frame, but the linear layers (FiLM projection, head) run over the batch and
/// round differently at different batch sizes, as the pool's batching always made them
/// (differences near 1e-5 on values in [-100, 100]). With a cache of 0 entries it is Forward on the batch as it came (two
/// encodings per pair), the path before issue 15 §4, kept for comparison. One thread; the
/// critic and the parameters outlive it, and the parameters do not change while it lives
/// (its cached encodings would be stale).

#include <cstdint>
#include <string>
#include <vector>

#include "critic/encoding_cache.h"
#include "critic/progress_critic.h"

namespace evolve {

class PairScorer {
 public:
  /// One pair: a and b are frames of 6 * S * S bytes (agentview then eye_in_hand, S x S x 3
  /// each), instruction its task's; all outlive Score.
  struct Pair {
    const uint8_t* a;
    const uint8_t* b;
    const std::string* instruction;
  };
  PairScorer(const ProgressCritic& critic, const nn::Vec& params, int cache_entries);

  /// values (n) in [-100, 100], one per pair. `image` is the frames' size S, a multiple of
  /// the critic's input size (0: the critic's).
  void Score(const std::vector<Pair>& pairs, std::vector<float>* values, int image = 0);

  /// Frames run through the encoder so far (two per pair without a cache).
  long frames_encoded() const { return frames_encoded_; }
  long pairs_scored() const { return pairs_scored_; }
  const EncodingCache& cache() const { return cache_; }

 private:
  const ProgressCritic& critic_;
  const nn::Vec& params_;
  EncodingCache cache_;
  ProgressCritic::Batch batch_;
  ProgressCritic::Workspace ws_;
  ProgressCritic::EncodeWorkspace enc_ws_;
  ProgressCritic::Batch frames_;  // .a: the frames a batch still needs encoded
  nn::Mat ka_, kb_, cond_;
  nn::TokenBatch frame_tokens_, pair_tokens_;
  long frames_encoded_ = 0, pairs_scored_ = 0;
};

}  // namespace evolve
