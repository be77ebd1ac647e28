#include "learner/nn/categorical.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "learner/nn/check.h"

namespace evolve::nn {
namespace {

// Softmax of `n` logits scaled by 1/t into `p`; returns log of the normaliser (of scaled).
float Softmax(const float* logits, int n, float t, float* p) {
  float mx = logits[0] / t;
  for (int k = 1; k < n; ++k) mx = std::max(mx, logits[k] / t);
  float z = 0;
  for (int k = 0; k < n; ++k) z += (p[k] = std::exp(logits[k] / t - mx));
  for (int k = 0; k < n; ++k) p[k] /= z;
  return mx + std::log(z);
}

}  // namespace

Mat Categorical::LogProb(const Mat& logits, const std::vector<int>& choice, float temperature) const {
  CheckShape("Categorical::LogProb", "logits", logits, -1, static_cast<long>(tokens_) * bins_);
  EVOLVE_THROW_UNLESS(static_cast<long>(choice.size()) == logits.rows() * tokens_);
  Mat out(logits.rows(), tokens_);
  std::vector<float> p(bins_);
  for (int i = 0; i < logits.rows(); ++i)
    for (int j = 0; j < tokens_; ++j) {
      const float* l = logits.data() + i * logits.cols() + j * bins_;
      const float lse = Softmax(l, bins_, temperature, p.data());
      out(i, j) = l[choice[i * tokens_ + j]] / temperature - lse;
    }
  return out;
}

float Categorical::CrossEntropy(const Mat& logits, const std::vector<int>& target, Mat* dlogits,
                                float smooth_bins) const {
  CheckShape("Categorical::CrossEntropy", "logits", logits, -1, static_cast<long>(tokens_) * bins_);
  if (static_cast<long>(target.size()) != logits.rows() * tokens_)
    throw std::invalid_argument("Categorical::CrossEntropy: " + std::to_string(target.size()) + " targets for " +
                                std::to_string(logits.rows()) + " rows of " + std::to_string(tokens_) + " tokens");
  if (!(smooth_bins >= 0)) throw std::invalid_argument("smooth_bins must be >= 0, got " + std::to_string(smooth_bins));
  dlogits->resize(logits.rows(), logits.cols());
  const float scale = 1.0f / (logits.rows() * tokens_);
  // Target weights at offsets -reach..reach from the target bin (before truncation).
  const int reach = smooth_bins > 0 ? static_cast<int>(std::ceil(3 * smooth_bins)) : 0;
  std::vector<float> kernel(2 * reach + 1, 1.0f);  // reach 0: the one-hot target
  for (int o = -reach; reach > 0 && o <= reach; ++o) kernel[o + reach] = std::exp(-0.5f * o * o / (smooth_bins * smooth_bins));
  double loss = 0;
  for (int i = 0; i < logits.rows(); ++i)
    for (int j = 0; j < tokens_; ++j) {
      const float* l = logits.data() + i * logits.cols() + j * bins_;
      float* d = dlogits->data() + i * dlogits->cols() + j * bins_;
      const float lse = Softmax(l, bins_, 1.0f, d);
      const int t = target[i * tokens_ + j];
      const int lo = std::max(0, t - reach), hi = std::min(bins_ - 1, t + reach);
      float mass = 0;
      for (int k = lo; k <= hi; ++k) mass += kernel[k - t + reach];
      for (int k = 0; k < bins_; ++k) d[k] *= scale;
      for (int k = lo; k <= hi; ++k) {
        const float q = kernel[k - t + reach] / mass;
        loss += q * (lse - l[k]);
        d[k] -= scale * q;
      }
    }
  return static_cast<float>(loss * scale);
}

void Categorical::LogProbGrad(const Mat& logits, const std::vector<int>& choice, const Mat& weight,
                              float temperature, Mat* dlogits) const {
  CheckShape("Categorical::LogProbGrad", "logits", logits, -1, static_cast<long>(tokens_) * bins_);
  CheckShape("Categorical::LogProbGrad", "weight", weight, logits.rows(), tokens_);
  EVOLVE_THROW_UNLESS(static_cast<long>(choice.size()) == logits.rows() * tokens_);
  dlogits->resize(logits.rows(), logits.cols());
  for (int i = 0; i < logits.rows(); ++i)
    for (int j = 0; j < tokens_; ++j) {
      const float* l = logits.data() + i * logits.cols() + j * bins_;
      float* d = dlogits->data() + i * dlogits->cols() + j * bins_;
      Softmax(l, bins_, temperature, d);
      const float w = weight(i, j) / temperature;
      for (int k = 0; k < bins_; ++k) d[k] *= -w;
      d[choice[i * tokens_ + j]] += w;
    }
}

std::vector<int> Categorical::Sample(const Mat& logits, float temperature, std::mt19937_64& rng) const {
  CheckShape("Categorical::Sample", "logits", logits, -1, static_cast<long>(tokens_) * bins_);
  std::vector<int> out(logits.rows() * tokens_);
  std::vector<float> p(bins_);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < logits.rows(); ++i)
    for (int j = 0; j < tokens_; ++j) {
      Softmax(logits.data() + i * logits.cols() + j * bins_, bins_, temperature, p.data());
      float r = u(rng), acc = 0;
      int k = 0;
      for (; k < bins_ - 1; ++k) {
        acc += p[k];
        if (r < acc) break;
      }
      out[i * tokens_ + j] = k;
    }
  return out;
}

std::vector<int> Categorical::SampleWindow(const Mat& logits, float temperature, int window,
                                          std::mt19937_64& rng) const {
  CheckShape("Categorical::SampleWindow", "logits", logits, -1, static_cast<long>(tokens_) * bins_);
  if (window < 1) throw std::invalid_argument("Categorical::SampleWindow: window must be >= 1, got " + std::to_string(window));
  if (!(temperature > 0))
    throw std::invalid_argument("Categorical::SampleWindow: temperature must be > 0, got " + std::to_string(temperature));
  std::vector<int> out(logits.rows() * tokens_);
  std::vector<double> p(2 * window + 1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < logits.rows(); ++i)
    for (int j = 0; j < tokens_; ++j) {
      const float* l = logits.data() + i * logits.cols() + j * bins_;
      const int top = static_cast<int>(std::max_element(l, l + bins_) - l);
      const int lo = std::max(0, top - window), hi = std::min(bins_ - 1, top + window);
      double z = 0;
      for (int k = lo; k <= hi; ++k) z += p[k - lo] = std::exp((static_cast<double>(l[k]) - l[top]) / temperature);
      const double r = u(rng) * z;
      double acc = 0;
      int k = lo;
      for (; k < hi; ++k) {
        acc += p[k - lo];
        if (r < acc) break;
      }
      out[i * tokens_ + j] = k;
    }
  return out;
}

std::vector<int> Categorical::Argmax(const Mat& logits) const {
  CheckShape("Categorical::Argmax", "logits", logits, -1, static_cast<long>(tokens_) * bins_);
  std::vector<int> out(logits.rows() * tokens_);
  for (int i = 0; i < logits.rows(); ++i)
    for (int j = 0; j < tokens_; ++j) {
      const float* l = logits.data() + i * logits.cols() + j * bins_;
      out[i * tokens_ + j] = static_cast<int>(std::max_element(l, l + bins_) - l);
    }
  return out;
}

Mat Categorical::MeanLogSoftmax(const std::vector<const Mat*>& members) const {
  if (members.empty()) throw std::invalid_argument("Categorical::MeanLogSoftmax: no members");
  const Mat& first = *members[0];
  CheckShape("Categorical::MeanLogSoftmax", "member 0", first, -1, static_cast<long>(tokens_) * bins_);
  for (size_t m = 1; m < members.size(); ++m)
    CheckShape("Categorical::MeanLogSoftmax", ("member " + std::to_string(m)).c_str(), *members[m], first.rows(), first.cols());
  Mat out = Mat::Zero(first.rows(), first.cols());
  std::vector<float> p(bins_);
  // Members in order, each token's bins in order: the same sum every time.
  for (const Mat* member : members)
    for (int i = 0; i < first.rows(); ++i)
      for (int j = 0; j < tokens_; ++j) {
        const float* l = member->data() + i * member->cols() + j * bins_;
        float* o = out.data() + i * out.cols() + j * bins_;
        const float lse = Softmax(l, bins_, 1.0f, p.data());
        for (int k = 0; k < bins_; ++k) o[k] += l[k] - lse;
      }
  out /= static_cast<float>(members.size());
  return out;
}

}  // namespace evolve::nn
