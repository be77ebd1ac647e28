#pragma once
/// @file
/// ProgressCritic: the learned progress critic of DESIGN.md section 5.3. It maps
/// (frame_a, frame_b, instruction) to c in [-100, 100]: how much of the remaining task
/// frame_b achieves relative to frame_a (negative: regress). Both frames go through one
/// shared encoder (both cameras stacked, conv 5x5/2 -> conv 3x3/2 -> FiLM(language) ->
/// conv 3x3/2 -> spatial softmax); the head sees [e_a, e_b, e_b - e_a, language] and ends
/// in 100 * tanh. Parameters in one flat vector; the class holds shapes only and is safe
/// to share across threads, each with its own Workspace.

#include <string>

#include "learner/nn/conv2d.h"
#include "learner/nn/embedding.h"
#include "learner/nn/film.h"
#include "learner/nn/linear.h"
#include "learner/nn/spatial_softmax.h"
#include "learner/vla_policy.h"

namespace evolve {

class ProgressCritic {
 public:
  struct Config {
    int image = 64;
    int hidden = 128;
  };
  /// Frames of a batch of pairs: rows of a and b are (6 * image * image) CHW images as
  /// VlaPolicy::AddToBatch lays them out.
  struct Batch {
    nn::Mat a, b;
    nn::TokenBatch tokens;
    int size() const { return static_cast<int>(a.rows()); }
  };
  struct Workspace {
    // Per frame (index 0: a, 1: b) encoder activations.
    nn::Mat c1[2], r1[2], c2[2], f2[2], r2[2], c3[2], r3[2], kp[2];
    nn::Mat emb, cond, z, h, hr, out, value;
  };

  ProgressCritic() : ProgressCritic(Config{}) {}
  explicit ProgressCritic(Config config);
  int num_params() const { return layout_.total(); }
  std::string architecture() const;
  static Config ConfigFromArchitecture(const std::string& architecture);
  void Init(nn::Vec* params, uint64_t seed) const;

  static void ResizeBatch(int n, int image, Batch* batch);
  /// Writes one frame (both cameras, S x S, S a multiple of the input size) into row `row`
  /// of `which` (0: a, 1: b).
  void SetFrame(const uint8_t* agentview, const uint8_t* eye_in_hand, int image_size, Batch* batch, int row,
                int which, int shift_x = 0, int shift_y = 0) const;

  /// ws->value (n, 1) = predicted progress in [-100, 100].
  void Forward(const float* params, const Batch& batch, Workspace* ws) const;
  /// Backpropagates d(loss)/d(value); accumulates into grads.
  void Backward(const float* params, const Batch& batch, Workspace* ws, const nn::Mat& dvalue, float* grads) const;
  const Config& config() const { return config_; }

 private:
  void Encode(const float* params, const nn::Mat& x, int i, Workspace* ws) const;
  void EncodeBackward(const float* params, const nn::Mat& x, int i, Workspace* ws, const nn::Mat& dkp, nn::Mat* dcond,
                      float* grads) const;
  Config config_;
  nn::ParameterLayout layout_;
  nn::Conv2d conv1_, conv2_, conv3_;
  nn::Film film_;
  nn::SpatialSoftmax keypoints_;
  nn::Embedding embed_;
  nn::Linear film_proj_, fc1_, fc2_;
};

}  // namespace evolve
