#pragma once
/// @file
/// VisionLanguageEncoder: the image-and-instruction encoder shared by the policy and the
/// progress critic. Images (6 x s x s: both cameras stacked) go through conv 5x5/2 (16) ->
/// ReLU -> conv 3x3/2 (32) -> FiLM(language) -> ReLU -> conv 3x3/2 (32) -> ReLU -> spatial
/// softmax (64 keypoint coordinates). The instruction's words are embedded and averaged
/// (32); a linear layer of that embedding gives FiLM's gamma and beta. Holds shapes and
/// parameter offsets only; safe to share across threads, each with its own Workspace.

#include <random>

#include "learner/nn/conv2d.h"
#include "learner/nn/embedding.h"
#include "learner/nn/film.h"
#include "learner/nn/linear.h"
#include "learner/nn/spatial_softmax.h"

namespace evolve {

class VisionLanguageEncoder {
 public:
  static constexpr int kEmbed = 32;
  /// Activations of one image encoding.
  struct Workspace {
    nn::Mat c1, r1, c2, f2, r2, c3, r3, kp;
  };

  /// Registers conv1..3, the embedding and the FiLM projection in `layout`, in that order.
  VisionLanguageEncoder(nn::ParameterLayout* layout, int image);
  /// Initialises its parameters, drawing from `rng` in registration order.
  void Init(float* params, std::mt19937_64& rng) const;

  /// emb (n, 32) and FiLM conditioning cond (n, 64) of the instructions.
  void EncodeLanguage(const float* params, const nn::TokenBatch& tokens, nn::Mat* emb, nn::Mat* cond) const;
  /// ws->kp (n, 64): keypoints of images x (n, 6 s s) under conditioning cond.
  void EncodeImages(const float* params, const nn::Mat& x, const nn::Mat& cond, Workspace* ws) const;
  /// Backpropagates d/d(kp) through the image path; adds d/d(cond) into *dcond.
  void BackwardImages(const float* params, const nn::Mat& x, const nn::Mat& cond, const Workspace& ws,
                      const nn::Mat& dkp, nn::Mat* dcond, float* grads) const;
  /// Backpropagates d/d(cond) and a direct d/d(emb) into the embedding and projection.
  void BackwardLanguage(const float* params, const nn::TokenBatch& tokens, const nn::Mat& emb, const nn::Mat& dcond,
                        const nn::Mat& demb_direct, float* grads) const;

  int keypoint_size() const { return keypoints_.out_size(); }
  int cond_size() const { return 2 * film_.channels(); }

 private:
  nn::Conv2d conv1_, conv2_, conv3_;
  nn::Film film_;
  nn::SpatialSoftmax keypoints_;
  nn::Embedding embed_;
  nn::Linear film_proj_;
};

}  // namespace evolve
