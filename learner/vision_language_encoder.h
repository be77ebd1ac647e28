#pragma once
/// @file
/// VisionLanguageEncoder: the image-and-instruction encoder shared by the policy and the
/// progress critic. An image tower is conv 5x5/2 (16) -> ReLU -> conv 3x3/2 (32) ->
/// FiLM(language) -> ReLU -> conv 3x3/2 (32) -> ReLU -> spatial softmax (64 keypoint
/// coordinates). With one view, one tower sees both cameras stacked as 6 channels (v1);
/// with two views, each camera (3 channels) has a tower of its own and the keypoints are
/// concatenated (agentview first), so features of the two unrelated pixel grids are not
/// mixed. The instruction's words are embedded and averaged (32); with bigrams, the mean
/// embedding of its consecutive word pairs (InstructionTokenizer::Bigrams, a table of its
/// own) is added, so that word order counts. A linear layer of that embedding gives every
/// tower's FiLM gamma and beta. Holds shapes and parameter offsets
/// only; safe to share across threads, each with its own Workspace.

#include <array>
#include <optional>
#include <random>
#include <vector>

#include "learner/nn/conv2d.h"
#include "learner/nn/embedding.h"
#include "learner/nn/film.h"
#include "learner/nn/linear.h"
#include "learner/nn/spatial_softmax.h"

namespace evolve {

class VisionLanguageEncoder {
 public:
  static constexpr int kEmbed = 32;
  /// Activations of one tower.
  struct TowerActivations {
    nn::Mat x, cond, c1, r1, c2, f2, r2, c3, r3, kp;
  };
  /// Activations of one image encoding.
  struct Workspace {
    std::array<TowerActivations, 2> tower;
    nn::Mat kp;  ///< (n, keypoint_size()): every tower's keypoints
    /// BackwardImages' gradients of the activations, kept between calls: buffers of
    /// megabytes allocated afresh each step came back from the kernel as new pages, and
    /// their faults and zeroing were a quarter of a 128 px critic's training step.
    struct Gradients {
      nn::Mat dr3, dc3, dr2, df2, dc2, dcond, dr1, dc1;
    } grad;
  };

  /// Registers the towers' conv1..3, the embedding and the FiLM projection in `layout`, in
  /// that order (one view: names conv1..3, the v1 layout), then with `bigrams` the bigram
  /// table. `views` is 1 or 2.
  VisionLanguageEncoder(nn::ParameterLayout* layout, int image, int views = 1, bool bigrams = false);
  /// Initialises its parameters, drawing from `rng` in registration order.
  void Init(float* params, std::mt19937_64& rng) const;

  /// emb (n, 32) and FiLM conditioning cond (n, cond_size()) of the instructions.
  /// `as_alone`: the FiLM projection gives every row a batch-1 forward's bits
  /// (nn::Linear::ForwardAsAlone).
  void EncodeLanguage(const float* params, const nn::TokenBatch& tokens, nn::Mat* emb, nn::Mat* cond,
                      bool as_alone = false) const;
  /// ws->kp (n, keypoint_size()): keypoints of images x (n, 6 s s; agentview's 3 channels
  /// first) under conditioning cond.
  void EncodeImages(const float* params, const nn::Mat& x, const nn::Mat& cond, Workspace* ws) const;
  /// Backpropagates d/d(kp) through the image path of the encoding `ws` holds (its
  /// activations; ws->grad is scratch); adds d/d(cond) into *dcond (sized here when empty).
  void BackwardImages(const float* params, const nn::Mat& x, const nn::Mat& cond, Workspace* ws,
                      const nn::Mat& dkp, nn::Mat* dcond, float* grads) const;
  /// Backpropagates d/d(cond) and a direct d/d(emb) into the embedding and projection.
  void BackwardLanguage(const float* params, const nn::TokenBatch& tokens, const nn::Mat& emb, const nn::Mat& dcond,
                        const nn::Mat& demb_direct, float* grads) const;

  /// FLOPs of one image encoding (the convolutions; the rest is small next to them).
  int64_t image_flops() const {
    int64_t f = 0;
    for (const Tower& t : towers_) f += t.conv1.flops() + t.conv2.flops() + t.conv3.flops();
    return f;
  }
  int views() const { return static_cast<int>(towers_.size()); }
  bool bigrams() const { return bigram_embed_.has_value(); }
  int keypoint_size() const { return views() * keypoints_.out_size(); }
  int cond_size() const { return views() * 2 * film_.channels(); }

 private:
  struct Tower {
    nn::Conv2d conv1, conv2, conv3;
  };
  static std::vector<Tower> MakeTowers(nn::ParameterLayout* layout, int image, int views);
  static nn::TokenBatch BigramBatch(const nn::TokenBatch& tokens);
  std::vector<Tower> towers_;
  nn::Film film_;
  nn::SpatialSoftmax keypoints_;
  nn::Embedding embed_;
  nn::Linear film_proj_;
  std::optional<nn::Embedding> bigram_embed_;  // the word-pair table, with bigrams only
};

}  // namespace evolve
