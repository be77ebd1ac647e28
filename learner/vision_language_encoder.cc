#include "learner/vision_language_encoder.h"

#include "learner/instruction_tokenizer.h"
#include "learner/nn/activations.h"

namespace evolve {

using nn::Mat;

namespace {
constexpr int kC1 = 16, kC2 = 32, kC3 = 32;
}

VisionLanguageEncoder::VisionLanguageEncoder(nn::ParameterLayout* layout, int s)
    : conv1_(layout, "conv1", 6, kC1, s, s, 5, 2, 2),
      conv2_(layout, "conv2", kC1, kC2, conv1_.out_h(), conv1_.out_w(), 3, 2, 1),
      conv3_(layout, "conv3", kC2, kC3, conv2_.out_h(), conv2_.out_w(), 3, 2, 1),
      film_(kC2, conv2_.out_h() * conv2_.out_w()),
      keypoints_(kC3, conv3_.out_h(), conv3_.out_w()),
      embed_(layout, "embed", InstructionTokenizer::Benchmark().vocab_size(), kEmbed),
      film_proj_(layout, "film", kEmbed, 2 * kC2) {}

void VisionLanguageEncoder::Init(float* p, std::mt19937_64& rng) const {
  conv1_.Init(p, rng);
  conv2_.Init(p, rng);
  conv3_.Init(p, rng);
  embed_.Init(p, rng);
  film_proj_.Init(p, rng, 0.1f);  // start near the identity modulation
}

void VisionLanguageEncoder::EncodeLanguage(const float* p, const nn::TokenBatch& tokens, Mat* emb, Mat* cond) const {
  embed_.Forward(p, tokens, emb);
  film_proj_.Forward(p, *emb, cond);
}

void VisionLanguageEncoder::EncodeImages(const float* p, const Mat& x, const Mat& cond, Workspace* w) const {
  conv1_.Forward(p, x, &w->c1);
  nn::Relu::Forward(w->c1, &w->r1);
  conv2_.Forward(p, w->r1, &w->c2);
  film_.Forward(w->c2, cond, &w->f2);
  nn::Relu::Forward(w->f2, &w->r2);
  conv3_.Forward(p, w->r2, &w->c3);
  nn::Relu::Forward(w->c3, &w->r3);
  keypoints_.Forward(w->r3, &w->kp);
}

void VisionLanguageEncoder::BackwardImages(const float* p, const Mat& x, const Mat& cond, const Workspace& w,
                                           const Mat& dkp, Mat* dcond, float* g) const {
  Mat dr3, dc3, dr2, df2, dc2, dcond_here, dr1, dc1;
  keypoints_.Backward(w.r3, dkp, &dr3);
  nn::Relu::Backward(w.r3, dr3, &dc3);
  conv3_.Backward(p, w.r2, dc3, &dr2, g);
  nn::Relu::Backward(w.r2, dr2, &df2);
  film_.Backward(w.c2, cond, df2, &dc2, &dcond_here);
  if (dcond->size() == 0) dcond->setZero(dcond_here.rows(), dcond_here.cols());
  *dcond += dcond_here;
  conv2_.Backward(p, w.r1, dc2, &dr1, g);
  nn::Relu::Backward(w.r1, dr1, &dc1);
  conv1_.Backward(p, x, dc1, nullptr, g);
}

void VisionLanguageEncoder::BackwardLanguage(const float* p, const nn::TokenBatch& tokens, const Mat& emb,
                                             const Mat& dcond, const Mat& demb_direct, float* g) const {
  Mat demb;
  film_proj_.Backward(p, emb, dcond, &demb, g);
  demb += demb_direct;
  embed_.Backward(tokens, demb, g);
}

}  // namespace evolve
