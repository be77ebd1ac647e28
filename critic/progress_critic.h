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

#include "learner/nn/linear.h"
#include "learner/vision_language_encoder.h"
#include "learner/observation.h"

namespace evolve {

class ProgressCritic {
 public:
  struct Config {
    int image = 64;
    int hidden = 128;
  };
  /// Frames of a batch of pairs: rows of a and b are (6 * image * image) CHW images as
  /// StackCameras (learner/observation.h) lays them out.
  struct Batch {
    nn::Mat a, b;
    nn::TokenBatch tokens;
    int size() const { return static_cast<int>(a.rows()); }
  };
  struct Workspace {
    VisionLanguageEncoder::Workspace enc[2];  ///< frame a, frame b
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

  /// Inference in two halves, so a frame seen in several pairs is encoded once (the
  /// critic pool's EncodingCache): Encode gives each frame's keypoints, Head scores pairs
  /// of them. Forward is exactly Encode(a), Encode(b), Head. The convolutions run frame by
  /// frame; the linear layers run over the batch, so a value can differ in float rounding
  /// (about 1e-5) with the batch it was computed in.
  struct EncodeWorkspace {
    VisionLanguageEncoder::Workspace enc;  ///< enc.kp (m, keypoint_size()): the result
    nn::Mat emb, cond;
  };
  /// ws->enc.kp (m, keypoint_size()): keypoints of frames (m, 6 * image * image; rows as
  /// SetFrame writes them), each under the instruction of its row of `tokens` (m rows).
  void Encode(const float* params, const nn::Mat& frames, const nn::TokenBatch& tokens, EncodeWorkspace* ws) const;
  /// The image half of Encode, under FiLM conditioning `cond` (m rows, from EncodeLanguage).
  void EncodeImages(const float* params, const nn::Mat& frames, const nn::Mat& cond, EncodeWorkspace* ws) const {
    encoder_.EncodeImages(params, frames, cond, &ws->enc);
  }
  /// ws->value (n, 1) from the keypoints of frames a and b (n, keypoint_size() each) and
  /// the instructions' embeddings (n, VisionLanguageEncoder::kEmbed).
  void Head(const float* params, const nn::Mat& ka, const nn::Mat& kb, const nn::Mat& emb, Workspace* ws) const;
  /// Width of one frame's encoding.
  int keypoint_size() const { return encoder_.keypoint_size(); }
  /// The instructions' embeddings (n, kEmbed) and FiLM conditioning, as Forward computes them.
  void EncodeLanguage(const float* params, const nn::TokenBatch& tokens, nn::Mat* emb, nn::Mat* cond) const {
    encoder_.EncodeLanguage(params, tokens, emb, cond);
  }
  /// Backpropagates d(loss)/d(value); accumulates into grads.
  void Backward(const float* params, const Batch& batch, Workspace* ws, const nn::Mat& dvalue, float* grads) const;
  const Config& config() const { return config_; }
  /// FLOPs of one pair's forward pass: two image encodings and the head.
  int64_t flops_per_pair() const { return 2 * encoder_.image_flops() + fc1_.flops() + fc2_.flops(); }

 private:
  Config config_;
  nn::ParameterLayout layout_;
  VisionLanguageEncoder encoder_;
  nn::Linear fc1_, fc2_;
};

}  // namespace evolve
