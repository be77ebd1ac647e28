#include "learner/vision_language_encoder.h"

#include <stdexcept>
#include <string>

#include "learner/instruction_tokenizer.h"
#include "learner/nn/activations.h"

namespace evolve {

using nn::Mat;

namespace {
constexpr int kC1 = 16, kC2 = 32, kC3 = 32;

void CheckViews(int views) {
  if (views != 1 && views != 2) throw std::invalid_argument("encoder views must be 1 or 2, got " + std::to_string(views));
}
}  // namespace

std::vector<VisionLanguageEncoder::Tower> VisionLanguageEncoder::MakeTowers(nn::ParameterLayout* layout, int s,
                                                                         int views) {
  CheckViews(views);
  const char* prefixes[2] = {"agentview.", "eye_in_hand."};
  std::vector<Tower> towers;
  for (int v = 0; v < views; ++v) {
    const std::string pre = views == 1 ? "" : prefixes[v];
    nn::Conv2d c1(layout, pre + "conv1", 6 / views, kC1, s, s, 5, 2, 2);
    nn::Conv2d c2(layout, pre + "conv2", kC1, kC2, c1.out_h(), c1.out_w(), 3, 2, 1);
    nn::Conv2d c3(layout, pre + "conv3", kC2, kC3, c2.out_h(), c2.out_w(), 3, 2, 1);
    towers.push_back({c1, c2, c3});
  }
  return towers;
}

VisionLanguageEncoder::VisionLanguageEncoder(nn::ParameterLayout* layout, int s, int views, bool bigrams)
    : towers_(MakeTowers(layout, s, views)),
      film_(kC2, towers_[0].conv2.out_h() * towers_[0].conv2.out_w()),
      keypoints_(kC3, towers_[0].conv3.out_h(), towers_[0].conv3.out_w()),
      embed_(layout, "embed", InstructionTokenizer::Benchmark().vocab_size(), kEmbed),
      film_proj_(layout, "film", kEmbed, views * 2 * kC2) {
  if (bigrams) bigram_embed_.emplace(layout, "embed_bigram", InstructionTokenizer::Benchmark().bigram_vocab_size(), kEmbed);
}

nn::TokenBatch VisionLanguageEncoder::BigramBatch(const nn::TokenBatch& tokens) {
  nn::TokenBatch out;
  out.reserve(tokens.size());
  for (const auto& t : tokens) out.push_back(InstructionTokenizer::Benchmark().Bigrams(t));
  return out;
}

void VisionLanguageEncoder::Init(float* p, std::mt19937_64& rng) const {
  for (const Tower& t : towers_) {
    t.conv1.Init(p, rng);
    t.conv2.Init(p, rng);
    t.conv3.Init(p, rng);
  }
  embed_.Init(p, rng);
  film_proj_.Init(p, rng, 0.1f);  // start near the identity modulation
  if (bigram_embed_) bigram_embed_->Init(p, rng);  // last: the draws before are those without
}

void VisionLanguageEncoder::EncodeLanguage(const float* p, const nn::TokenBatch& tokens, Mat* emb, Mat* cond,
                                           bool as_alone) const {
  embed_.Forward(p, tokens, emb);
  if (bigrams()) {
    Mat b;
    bigram_embed_->Forward(p, BigramBatch(tokens), &b);
    *emb += b;
  }
  if (as_alone) {
    film_proj_.ForwardAsAlone(p, *emb, cond);
  } else {
    film_proj_.Forward(p, *emb, cond);
  }
}

void VisionLanguageEncoder::EncodeImages(const float* p, const Mat& x, const Mat& cond, Workspace* w) const {
  const int V = views(), per_view = static_cast<int>(x.cols()) / V, per_cond = 2 * kC2;
  const int nk = keypoints_.out_size();
  w->kp.resize(x.rows(), keypoint_size());
  for (int v = 0; v < V; ++v) {
    const Tower& t = towers_[v];
    TowerActivations& a = w->tower[v];
    const Mat* in = &x;
    const Mat* c = &cond;
    if (V > 1) {
      a.x = x.middleCols(v * per_view, per_view);
      a.cond = cond.middleCols(v * per_cond, per_cond);
      in = &a.x;
      c = &a.cond;
    }
    t.conv1.Forward(p, *in, &a.c1);
    nn::Relu::Forward(a.c1, &a.r1);
    t.conv2.Forward(p, a.r1, &a.c2);
    film_.Forward(a.c2, *c, &a.f2);
    nn::Relu::Forward(a.f2, &a.r2);
    t.conv3.Forward(p, a.r2, &a.c3);
    nn::Relu::Forward(a.c3, &a.r3);
    keypoints_.Forward(a.r3, &a.kp);
    w->kp.middleCols(v * nk, nk) = a.kp;
  }
}

void VisionLanguageEncoder::BackwardImages(const float* p, const Mat& x, const Mat& cond, Workspace* ws,
                                           const Mat& dkp, Mat* dcond, float* g) const {
  const int V = views(), per_cond = 2 * kC2, nk = keypoints_.out_size();
  if (dcond->size() == 0) dcond->setZero(cond.rows(), cond.cols());
  const Workspace& w = *ws;
  Workspace::Gradients& s = ws->grad;
  Mat &dr3 = s.dr3, &dc3 = s.dc3, &dr2 = s.dr2, &df2 = s.df2, &dc2 = s.dc2, &dcond_here = s.dcond, &dr1 = s.dr1,
      &dc1 = s.dc1;
  for (int v = 0; v < V; ++v) {
    const Tower& t = towers_[v];
    const TowerActivations& a = w.tower[v];
    const Mat& in = V > 1 ? a.x : x;
    const Mat& c = V > 1 ? a.cond : cond;
    keypoints_.Backward(a.r3, dkp.middleCols(v * nk, nk), &dr3);
    nn::Relu::Backward(a.r3, dr3, &dc3);
    t.conv3.Backward(p, a.r2, dc3, &dr2, g);
    nn::Relu::Backward(a.r2, dr2, &df2);
    film_.Backward(a.c2, c, df2, &dc2, &dcond_here);
    dcond->middleCols(v * per_cond, per_cond) += dcond_here;
    t.conv2.Backward(p, a.r1, dc2, &dr1, g);
    nn::Relu::Backward(a.r1, dr1, &dc1);
    t.conv1.Backward(p, in, dc1, nullptr, g);
  }
}

void VisionLanguageEncoder::BackwardLanguage(const float* p, const nn::TokenBatch& tokens, const Mat& emb,
                                             const Mat& dcond, const Mat& demb_direct, float* g) const {
  Mat demb;
  film_proj_.Backward(p, emb, dcond, &demb, g);
  demb += demb_direct;
  embed_.Backward(tokens, demb, g);
  if (bigrams()) bigram_embed_->Backward(BigramBatch(tokens), demb, g);
}

}  // namespace evolve
