#include "learner/grpo.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace evolve {

std::optional<std::vector<double>> GroupAdvantages(const std::vector<double>& r, const GrpoOptions& o) {
  if (r.empty()) throw std::invalid_argument("a GRPO group needs at least one reward");
  if (std::all_of(r.begin(), r.end(), [&](double x) { return x == r[0]; })) return std::nullopt;
  double mean = 0;
  for (double x : r) mean += x / r.size();
  double var = 0;
  for (double x : r) var += (x - mean) * (x - mean) / r.size();
  const double denom = std::max(std::sqrt(var), o.std_floor) + o.std_eps;
  std::vector<double> a(r.size());
  for (size_t i = 0; i < r.size(); ++i) a[i] = (r[i] - mean) / denom;
  if (o.positive_only)
    for (double& x : a) x = std::max(x, 0.0);
  return a;
}

double ClippedSurrogate(const std::vector<double>& logp, const std::vector<double>& logp_old,
                        const std::vector<double>& adv, std::vector<double>* dlogp, const GrpoOptions& o) {
  const size_t n = logp.size();
  if (logp_old.size() != n || adv.size() != n) throw std::invalid_argument("GRPO token arrays differ in length");
  dlogp->assign(n, 0.0);
  if (n == 0) return 0.0;
  double loss = 0;
  for (size_t i = 0; i < n; ++i) {
    const double rho = std::exp(logp[i] - logp_old[i]);
    const double clipped = std::clamp(rho, 1.0 - o.clip_low, 1.0 + o.clip_high);
    const double unclipped_obj = rho * adv[i], clipped_obj = clipped * adv[i];
    // min picks the unclipped term unless the ratio left the trust region in the
    // direction the advantage rewards; then the gradient is zero.
    if (unclipped_obj <= clipped_obj) {
      loss -= unclipped_obj;
      (*dlogp)[i] = -rho * adv[i] / n;
    } else {
      loss -= clipped_obj;
    }
  }
  return loss / n;
}

double KlPenalty(const std::vector<double>& logp, const std::vector<double>& ref, double beta,
                 std::vector<double>* dlogp) {
  const size_t n = logp.size();
  if (ref.size() != n || dlogp->size() != n) {
    throw std::invalid_argument("KL penalty: " + std::to_string(n) + " log-probabilities, " + std::to_string(ref.size()) +
                                " reference ones, " + std::to_string(dlogp->size()) + " gradients");
  }
  if (n == 0 || beta == 0) return 0.0;
  double kl = 0;
  for (size_t i = 0; i < n; ++i) {
    const double r = ref[i] - logp[i], e = std::exp(r);
    kl += e - r - 1;
    (*dlogp)[i] += beta * (1 - e) / n;
  }
  return beta * kl / n;
}

}  // namespace evolve
