#pragma once
/// @file
/// PairScorer: scores batches of frame pairs with a ProgressCritic, encoding each distinct
/// frame once. A frame already in its EncodingCache (a milestone scored as the newer frame
/// of an earlier check, or a frame an earlier pair of the same batch shares) is not encoded
/// again. Every frame is encoded alone and every pair goes through the head alone, so a
/// pair's value does not depend on the batch it came in, on the other pairs in it, or on
/// what the cache holds: bit for bit the same wherever and whenever it is scored (a
/// synchronous TTT run relies on this to be reproducible under any load). Batched linear
/// layers would round differently at different batch sizes (near 1e-5 on values in
/// [-100, 100]); batch-1 costs little here because the convolutions dominate and run frame
/// by frame anyway. With a cache of 0 entries it is Forward pair by pair (two encodings per
/// pair), the path before issue 15 §4, kept for comparison; the values are the same. One
/// thread; the critic and the parameters outlive it, and the parameters do not change
/// while it lives (its cached encodings would be stale).

#include <cstdint>
#include <map>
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
  // An instruction's embedding and FiLM conditioning (one row each), computed once.
  struct Language {
    nn::Mat emb, cond;
  };
  const Language& LanguageOf(const std::string& instruction);

  const ProgressCritic& critic_;
  const nn::Vec& params_;
  EncodingCache cache_;
  ProgressCritic::Batch batch_;
  ProgressCritic::Workspace ws_;
  ProgressCritic::EncodeWorkspace enc_ws_;
  ProgressCritic::Batch frames_;  // .a: the one frame being encoded
  nn::Mat ka_, kb_;               // one pair
  std::map<std::string, Language> language_;
  long frames_encoded_ = 0, pairs_scored_ = 0;
};

}  // namespace evolve
