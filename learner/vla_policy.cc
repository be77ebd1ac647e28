#include "learner/vla_policy.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "learner/instruction_tokenizer.h"
#include "learner/observation.h"
#include "learner/nn/activations.h"
#include "learner/nn/checkpoint.h"

namespace evolve {

using nn::Mat;

int ActionToBin(double a) {
  const double x = std::clamp(a, -1.0, 1.0);
  return std::clamp(static_cast<int>(std::lround((x + 1.0) * 0.5 * (kBins - 1))), 0, kBins - 1);
}

double BinToAction(int bin) { return -1.0 + 2.0 * bin / (kBins - 1); }

namespace {
constexpr int kEmbed = VisionLanguageEncoder::kEmbed;
}

VlaPolicy::VlaPolicy(Config c)
    : config_(c),
      encoder_(&layout_, c.image, c.views, c.bigrams == 1),
      encoder_params_(layout_.total()),
      fc1_(&layout_, "fc1", encoder_.keypoint_size() + kEmbed + kBodyProprioDims + (c.phase ? 1 : 0), c.hidden),
      fc2_(&layout_, "fc2", c.hidden, kTokens * kBins),
      norm_(&layout_, "norm", c.hidden),
      head_(kTokens, kBins) {
  if (c.image < 16 || c.image % 8 != 0) {
    throw std::invalid_argument("policy image size must be a multiple of 8 and >= 16, got " + std::to_string(c.image));
  }
  if (c.depth < 1 || c.depth > 4) throw std::invalid_argument("policy depth must be in [1, 4], got " + std::to_string(c.depth));
  if (c.phase != 0 && c.phase != 1) throw std::invalid_argument("policy phase must be 0 or 1, got " + std::to_string(c.phase));
  if (c.bigrams != 0 && c.bigrams != 1)
    throw std::invalid_argument("policy bigrams must be 0 or 1, got " + std::to_string(c.bigrams));
  // Registered after the v1 parameters, so a depth-1 layout is the v1 layout.
  for (int k = 2; k <= c.depth; ++k) {
    deep_fc_.emplace_back(&layout_, "fc1_" + std::to_string(k), c.hidden, c.hidden);
    deep_norm_.emplace_back(&layout_, "norm_" + std::to_string(k), c.hidden);
  }
}

std::string VlaPolicy::architecture() const {
  std::ostringstream os;
  os << "evolve.vla_policy/v1 image=" << config_.image << " hidden=" << config_.hidden << " chunk=" << kChunk
     << " dims=" << kActionDims << " bins=" << kBins << " vocab=" << InstructionTokenizer::Benchmark().vocab_size()
     << ":" << std::hex << InstructionTokenizer::Benchmark().fingerprint() << std::dec;
  if (config_.views != 1) os << " views=" << config_.views;  // absent in v1 texts: one view
  if (config_.depth != 1) os << " depth=" << config_.depth;  // absent in v1 texts: one hidden layer
  if (config_.phase != 0) os << " phase=" << config_.phase;  // absent before the phase input: off
  if (config_.bigrams != 0) os << " bigrams=" << InstructionTokenizer::Benchmark().bigram_vocab_size();  // absent: off
  os << " params=" << num_params();
  return os.str();
}

VlaPolicy::Config VlaPolicy::ConfigFromArchitecture(const std::string& arch) {
  constexpr const char* kKind = "evolve.vla_policy/v1";
  // A field the text leaves out has its v1 value (architecture() writes only changed ones),
  // whatever the defaults of Config are now.
  auto optional = [&](const char* name, int v1) {
    return arch.find(std::string(" ") + name + "=") != std::string::npos ? nn::ArchitectureField(arch, kKind, name) : v1;
  };
  Config c;
  c.image = nn::ArchitectureField(arch, kKind, "image");
  c.hidden = nn::ArchitectureField(arch, kKind, "hidden");
  c.views = optional("views", 1);
  c.depth = optional("depth", 1);
  c.phase = optional("phase", 0);
  const int bigrams = optional("bigrams", 0);
  if (bigrams != 0 && bigrams != InstructionTokenizer::Benchmark().bigram_vocab_size())
    throw std::invalid_argument("policy architecture: " + std::to_string(bigrams) + " bigrams, this vocabulary has " +
                                std::to_string(InstructionTokenizer::Benchmark().bigram_vocab_size()));
  c.bigrams = bigrams != 0 ? 1 : 0;
  return c;
}

void VlaPolicy::Init(nn::Vec* params, uint64_t seed) const {
  std::mt19937_64 rng(seed);
  params->setZero(num_params());
  float* p = params->data();
  encoder_.Init(p, rng);
  fc1_.Init(p, rng);
  norm_.Init(p);
  fc2_.Init(p, rng, 0.1f);  // near-uniform action distributions at first
  for (size_t k = 0; k < deep_fc_.size(); ++k) {
    deep_fc_[k].Init(p, rng);
    deep_norm_[k].Init(p);
  }
}

void VlaPolicy::ResizeBatch(int n, int image, Batch* b) {
  b->images.resize(n, 6 * image * image);
  b->proprio.resize(n, kProprioDims);
  b->tokens.assign(n, {});
}

void VlaPolicy::AddToBatch(const PolicyObservation& obs, Batch* b, int row, int sx, int sy) const {
  StackCameras(obs.agentview, obs.eye_in_hand, obs.image_size, config_.image, sx, sy,
               b->images.data() + static_cast<size_t>(row) * b->images.cols());
  for (int i = 0; i < kProprioDims; ++i) b->proprio(row, i) = obs.proprio[i];
  b->tokens[row] = obs.tokens;
}

void VlaPolicy::Forward(const float* p, const Batch& b, Workspace* w, Rows rows) const {
  const bool alone = rows == Rows::kAsAlone;
  // Every other layer computes each row on its own (convolutions per frame, norms and
  // activations per row); only the linear layers' products round with the batch.
  auto linear = [&](const nn::Linear& l, const nn::Mat& x, nn::Mat* y) {
    alone ? l.ForwardAsAlone(p, x, y) : l.Forward(p, x, y);
  };
  encoder_.EncodeLanguage(p, b.tokens, &w->emb, &w->cond, alone);
  encoder_.EncodeImages(p, b.images, w->cond, &w->enc);
  const int np = kBodyProprioDims + (config_.phase ? 1 : 0);
  w->z.resize(b.size(), encoder_.keypoint_size() + kEmbed + np);
  w->z << w->enc.kp, w->emb, b.proprio.leftCols(np);
  const int depth = config_.depth;
  w->h.resize(depth);
  w->hn.resize(depth);
  w->hr.resize(depth);
  for (int k = 0; k < depth; ++k) {
    linear(HiddenFc(k), k == 0 ? w->z : w->hr[k - 1], &w->h[k]);
    HiddenNorm(k).Forward(p, w->h[k], &w->hn[k]);
    nn::Relu::Forward(w->hn[k], &w->hr[k]);
  }
  linear(fc2_, w->hr[depth - 1], &w->logits);
}

void VlaPolicy::Backward(const float* p, const Batch& b, Workspace* w, const Mat& dlogits, float* g) const {
  Mat dhr, dhn, dh, dz, dcond;
  const int depth = config_.depth;
  fc2_.Backward(p, w->hr[depth - 1], dlogits, &dhr, g);
  for (int k = depth - 1; k >= 0; --k) {
    nn::Relu::Backward(w->hr[k], dhr, &dhn);
    HiddenNorm(k).Backward(p, w->h[k], dhn, &dh, g);
    HiddenFc(k).Backward(p, k == 0 ? w->z : w->hr[k - 1], dh, k == 0 ? &dz : &dhr, g);
  }
  const int nk = encoder_.keypoint_size();
  encoder_.BackwardImages(p, b.images, w->cond, &w->enc, dz.leftCols(nk), &dcond, g);
  encoder_.BackwardLanguage(p, b.tokens, w->emb, dcond, dz.middleCols(nk, kEmbed), g);
}

std::vector<double> VlaPolicy::TokensToActions(const int* tokens) {
  std::vector<double> a(kTokens);
  for (int i = 0; i < kTokens; ++i) a[i] = BinToAction(tokens[i]);
  return a;
}

}  // namespace evolve
