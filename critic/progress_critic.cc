#include "critic/progress_critic.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "learner/instruction_tokenizer.h"
#include "learner/nn/activations.h"
#include "learner/nn/checkpoint.h"

namespace evolve {

using nn::Mat;

namespace {
constexpr int kEmbed = VisionLanguageEncoder::kEmbed;
}

ProgressCritic::ProgressCritic(Config c)
    : config_(c),
      encoder_(&layout_, c.image),
      fc1_(&layout_, "fc1", 3 * encoder_.keypoint_size() + kEmbed, c.hidden),
      fc2_(&layout_, "fc2", c.hidden, 1) {}

std::string ProgressCritic::architecture() const {
  std::ostringstream os;
  os << "evolve.progress_critic/v1 image=" << config_.image << " hidden=" << config_.hidden
     << " vocab=" << InstructionTokenizer::Benchmark().vocab_size() << ":" << std::hex
     << InstructionTokenizer::Benchmark().fingerprint() << std::dec << " params=" << num_params();
  return os.str();
}

ProgressCritic::Config ProgressCritic::ConfigFromArchitecture(const std::string& arch) {
  return Config{nn::ArchitectureField(arch, "evolve.progress_critic/v1", "image"),
                nn::ArchitectureField(arch, "evolve.progress_critic/v1", "hidden")};
}

void ProgressCritic::Init(nn::Vec* params, uint64_t seed) const {
  std::mt19937_64 rng(seed);
  params->setZero(num_params());
  float* p = params->data();
  encoder_.Init(p, rng);
  fc1_.Init(p, rng);
  fc2_.Init(p, rng, 0.1f);
}

void ProgressCritic::ResizeBatch(int n, int image, Batch* b) {
  b->a.resize(n, 6 * image * image);
  b->b.resize(n, 6 * image * image);
  b->tokens.assign(n, {});
}

void ProgressCritic::SetFrame(const uint8_t* agentview, const uint8_t* eye, int S, Batch* b, int row, int which,
                              int sx, int sy) const {
  Mat& m = which == 0 ? b->a : b->b;
  StackCameras(agentview, eye, S, config_.image, sx, sy, m.data() + static_cast<size_t>(row) * m.cols());
}

void ProgressCritic::Forward(const float* p, const Batch& b, Workspace* w) const {
  encoder_.EncodeLanguage(p, b.tokens, &w->emb, &w->cond);
  encoder_.EncodeImages(p, b.a, w->cond, &w->enc[0]);
  encoder_.EncodeImages(p, b.b, w->cond, &w->enc[1]);
  Head(p, w->enc[0].kp, w->enc[1].kp, w->emb, w);
}

void ProgressCritic::Encode(const float* p, const Mat& frames, const nn::TokenBatch& tokens, EncodeWorkspace* w) const {
  encoder_.EncodeLanguage(p, tokens, &w->emb, &w->cond);
  encoder_.EncodeImages(p, frames, w->cond, &w->enc);
}

void ProgressCritic::Head(const float* p, const Mat& ka, const Mat& kb, const Mat& emb, Workspace* w) const {
  w->z.resize(ka.rows(), 3 * encoder_.keypoint_size() + kEmbed);
  w->z << ka, kb, kb - ka, emb;
  fc1_.Forward(p, w->z, &w->h);
  nn::Relu::Forward(w->h, &w->hr);
  fc2_.Forward(p, w->hr, &w->out);
  w->value = 100.0f * w->out.array().tanh();
}

void ProgressCritic::Backward(const float* p, const Batch& b, Workspace* w, const Mat& dvalue, float* g) const {
  const Mat dout = (dvalue.array() * 100.0f * (1.0f - w->out.array().tanh().square())).matrix();
  Mat dhr, dh, dz, dcond;
  fc2_.Backward(p, w->hr, dout, &dhr, g);
  nn::Relu::Backward(w->hr, dhr, &dh);
  fc1_.Backward(p, w->z, dh, &dz, g);
  const int k = encoder_.keypoint_size();
  const Mat dka = dz.leftCols(k) - dz.middleCols(2 * k, k);
  const Mat dkb = dz.middleCols(k, k) + dz.middleCols(2 * k, k);
  encoder_.BackwardImages(p, b.a, w->cond, &w->enc[0], dka, &dcond, g);
  encoder_.BackwardImages(p, b.b, w->cond, &w->enc[1], dkb, &dcond, g);
  encoder_.BackwardLanguage(p, b.tokens, w->emb, dcond, dz.rightCols(kEmbed), g);
}

}  // namespace evolve
