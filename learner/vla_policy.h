#pragma once
/// @file
/// VlaPolicy: the small vision-language-action policy of DESIGN.md section 5.1. One
/// forward pass maps (agentview, eye_in_hand, instruction, proprioception) to an action
/// chunk of K = 8 steps x 7 dimensions, each a categorical over 256 bins uniform on
/// [-1, 1] (parallel decoding of discrete action tokens).
///
///   images (6 x 64 x 64, both cameras stacked) -> conv5x5/2 (16) -> ReLU
///     -> conv3x3/2 (32) -> FiLM(language) -> ReLU -> conv3x3/2 (32) -> ReLU
///     -> spatial softmax (64 keypoint coordinates); with views = 2, each camera has such
///     a tower of its own (128 keypoint coordinates)
///   instruction words -> embedding (32, mean) [+ word pairs -> embedding (32, mean)]
///     -> linear -> FiLM's gamma, beta
///   [keypoints, language, proprio (8)] -> linear (hidden) -> LayerNorm -> ReLU
///     -> (depth - 1) x [linear (hidden) -> LayerNorm -> ReLU] -> linear -> 56 x 256 logits
///
/// The parameters are one flat vector (see learner/nn/tensor.h); the class holds shapes
/// only and is safe to share across threads, each thread with its own Workspace.

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "learner/nn/categorical.h"
#include "learner/nn/layer_norm.h"
#include "learner/nn/linear.h"
#include "learner/observation.h"
#include "learner/vision_language_encoder.h"

namespace evolve {

inline constexpr int kChunk = 8;        ///< action steps per chunk
inline constexpr int kActionDims = 7;   ///< per step
inline constexpr int kBins = 256;       ///< per token
inline constexpr int kTokens = kChunk * kActionDims;

/// Action value in [-1, 1] -> bin in [0, 256) and back (bin centres).
int ActionToBin(double a);
double BinToAction(int bin);

struct VlaPolicyConfig {
  int image = 64;   ///< input size per camera after downsampling
  int hidden = 128;
  int views = 1;    ///< image towers: 1 (both cameras stacked) or 2 (one per camera)
  int depth = 2;    ///< hidden layers of the action head, [1, 4] (v1 checkpoints: 1)
  /// 1: the head also reads the grasp cycles so far (the 9th proprioception value), a
  /// sign of which sub-goal of a long task it is on; 0: the first 8 values only.
  int phase = 0;
  /// 1: the instruction embedding adds its word pairs' (VisionLanguageEncoder bigrams), so
  /// word order counts ("turn on the stove and put the moka pot on it" against "put both moka
  /// pots on the stove"); 0: a bag of words.
  int bigrams = 0;
};

class VlaPolicy {
 public:
  using Config = VlaPolicyConfig;
  /// A batch prepared for the network.
  struct Batch {
    nn::Mat images;   ///< (n, 6 * image * image), CHW, values in [-0.5, 0.5]
    nn::Mat proprio;  ///< (n, 8)
    nn::TokenBatch tokens;
    int size() const { return static_cast<int>(images.rows()); }
  };
  /// Activations of one forward pass, reused across calls (one per thread).
  struct Workspace {
    VisionLanguageEncoder::Workspace enc;
    nn::Mat emb, cond, z, logits;
    /// Per hidden layer (depth of them): pre-norm, normalised and rectified activations.
    std::vector<nn::Mat> h, hn, hr;
  };

  VlaPolicy() : VlaPolicy(Config()) {}
  explicit VlaPolicy(Config config);
  int num_params() const { return layout_.total(); }
  /// The leading parameters [0, encoder_params()) are the vision-language encoder's (image
  /// towers, instruction embedding, FiLM, keypoints); the rest are the action head's.
  int encoder_params() const { return encoder_params_; }
  /// Architecture text stored in checkpoints; loading requires it to match.
  std::string architecture() const;
  /// The configuration named in an architecture text; throws std::invalid_argument.
  static Config ConfigFromArchitecture(const std::string& architecture);
  void Init(nn::Vec* params, uint64_t seed) const;

  /// Appends `obs` to `batch` (resized by the caller or grown here). `shift` (dx, dy) in
  /// pixels of the network input translates both images (augmentation; 0 at inference).
  void AddToBatch(const PolicyObservation& obs, Batch* batch, int row, int shift_x = 0, int shift_y = 0) const;
  static void ResizeBatch(int n, int image, Batch* batch);

  /// How a batched forward rounds: kBatched (training: one matrix product per layer, the
  /// bits of a row depend on the batch) or kAsAlone (every row's logits are, to the bit, a
  /// batch-1 forward's: what acting needs, so that an actor's rollouts do not depend on how
  /// many environments it steps at once). At batch 1 the two are the same computation.
  enum class Rows { kBatched, kAsAlone };
  void Forward(const float* params, const Batch& batch, Workspace* ws, Rows rows = Rows::kBatched) const;
  /// Backpropagates d(loss)/d(logits) (ws from the matching Forward); accumulates grads.
  void Backward(const float* params, const Batch& batch, Workspace* ws, const nn::Mat& dlogits, float* grads) const;

  const nn::Categorical& head() const { return head_; }
  const Config& config() const { return config_; }

  /// Tokens (56) -> actions (8 x 7, row-major) in [-1, 1].
  static std::vector<double> TokensToActions(const int* tokens);

 private:
  Config config_;
  nn::ParameterLayout layout_;
  VisionLanguageEncoder encoder_;
  int encoder_params_;  // layout_.total() once the encoder registered (declared before fc1_)
  nn::Linear fc1_, fc2_;
  nn::LayerNorm norm_;
  std::vector<nn::Linear> deep_fc_;     // hidden layers 2..depth
  std::vector<nn::LayerNorm> deep_norm_;
  // Hidden layer k in [0, depth): fc1_/norm_ first, then the deep ones.
  const nn::Linear& HiddenFc(int k) const { return k == 0 ? fc1_ : deep_fc_[k - 1]; }
  const nn::LayerNorm& HiddenNorm(int k) const { return k == 0 ? norm_ : deep_norm_[k - 1]; }
  nn::Categorical head_;
};

}  // namespace evolve
