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
constexpr int kC1 = 16, kC2 = 32, kC3 = 32, kEmbed = 32;
}

ProgressCritic::ProgressCritic(Config c)
    : config_(c),
      conv1_(&layout_, "conv1", 6, kC1, c.image, c.image, 5, 2, 2),
      conv2_(&layout_, "conv2", kC1, kC2, conv1_.out_h(), conv1_.out_w(), 3, 2, 1),
      conv3_(&layout_, "conv3", kC2, kC3, conv2_.out_h(), conv2_.out_w(), 3, 2, 1),
      film_(kC2, conv2_.out_h() * conv2_.out_w()),
      keypoints_(kC3, conv3_.out_h(), conv3_.out_w()),
      embed_(&layout_, "embed", InstructionTokenizer::Benchmark().vocab_size(), kEmbed),
      film_proj_(&layout_, "film", kEmbed, 2 * kC2),
      fc1_(&layout_, "fc1", 3 * keypoints_.out_size() + kEmbed, c.hidden),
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
  conv1_.Init(p, rng);
  conv2_.Init(p, rng);
  conv3_.Init(p, rng);
  embed_.Init(p, rng);
  film_proj_.Init(p, rng, 0.1f);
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

void ProgressCritic::Encode(const float* p, const Mat& x, int i, Workspace* w) const {
  conv1_.Forward(p, x, &w->c1[i]);
  nn::Relu::Forward(w->c1[i], &w->r1[i]);
  conv2_.Forward(p, w->r1[i], &w->c2[i]);
  film_.Forward(w->c2[i], w->cond, &w->f2[i]);
  nn::Relu::Forward(w->f2[i], &w->r2[i]);
  conv3_.Forward(p, w->r2[i], &w->c3[i]);
  nn::Relu::Forward(w->c3[i], &w->r3[i]);
  keypoints_.Forward(w->r3[i], &w->kp[i]);
}

void ProgressCritic::Forward(const float* p, const Batch& b, Workspace* w) const {
  embed_.Forward(p, b.tokens, &w->emb);
  film_proj_.Forward(p, w->emb, &w->cond);
  Encode(p, b.a, 0, w);
  Encode(p, b.b, 1, w);
  const int n = b.size();
  w->z.resize(n, 3 * keypoints_.out_size() + kEmbed);
  w->z << w->kp[0], w->kp[1], w->kp[1] - w->kp[0], w->emb;
  fc1_.Forward(p, w->z, &w->h);
  nn::Relu::Forward(w->h, &w->hr);
  fc2_.Forward(p, w->hr, &w->out);
  w->value = 100.0f * w->out.array().tanh();
}

void ProgressCritic::EncodeBackward(const float* p, const Mat& x, int i, Workspace* w, const Mat& dkp, Mat* dcond,
                                    float* g) const {
  Mat dr3, dc3, dr2, df2, dc2, dcond_i, dr1, dc1;
  keypoints_.Backward(w->r3[i], dkp, &dr3);
  nn::Relu::Backward(w->r3[i], dr3, &dc3);
  conv3_.Backward(p, w->r2[i], dc3, &dr2, g);
  nn::Relu::Backward(w->r2[i], dr2, &df2);
  film_.Backward(w->c2[i], w->cond, df2, &dc2, &dcond_i);
  *dcond += dcond_i;
  conv2_.Backward(p, w->r1[i], dc2, &dr1, g);
  nn::Relu::Backward(w->r1[i], dr1, &dc1);
  conv1_.Backward(p, x, dc1, nullptr, g);
}

void ProgressCritic::Backward(const float* p, const Batch& b, Workspace* w, const Mat& dvalue, float* g) const {
  const Mat dout = (dvalue.array() * 100.0f * (1.0f - w->out.array().tanh().square())).matrix();
  Mat dhr, dh, dz;
  fc2_.Backward(p, w->hr, dout, &dhr, g);
  nn::Relu::Backward(w->hr, dhr, &dh);
  fc1_.Backward(p, w->z, dh, &dz, g);
  const int k = keypoints_.out_size();
  const Mat dka = dz.leftCols(k) - dz.middleCols(2 * k, k);
  const Mat dkb = dz.middleCols(k, k) + dz.middleCols(2 * k, k);
  Mat demb = dz.rightCols(kEmbed);
  Mat dcond = Mat::Zero(b.size(), 2 * kC2);
  EncodeBackward(p, b.a, 0, w, dka, &dcond, g);
  EncodeBackward(p, b.b, 1, w, dkb, &dcond, g);
  Mat demb_film;
  film_proj_.Backward(p, w->emb, dcond, &demb_film, g);
  demb += demb_film;
  embed_.Backward(b.tokens, demb, g);
}

}  // namespace evolve
