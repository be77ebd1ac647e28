#include "learner/grpo_update.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "learner/grpo_loss.h"
#include "learner/nn/sharded_gradient.h"

namespace evolve {
namespace {
constexpr int kUpdateRows = 64;  // rows per gradient pass, bounding activation memory

// The rows [lo, lo + n) of one member's chunks, a unit of the gradient's work.
struct Slice {
  const GroupMember* member;
  int lo, n;
};

// Adds w * d(loss)/d(params) of one slice to `acc` and returns w * its loss, w = n / rows
// (the mean over all the group's tokens); `part` is scratch of num_params floats.
double SliceGradient(const VlaPolicy& policy, const float* params, const Slice& s, int rows, float temperature,
                     const GrpoOptions& options, const float* ref_params, VlaPolicy::Workspace* ws, GrpoBatch* batch,
                     nn::Vec* part, Eigen::Map<nn::Vec>* acc) {
  const RolloutResult& r = *s.member->rollout;
  const int lo = s.lo, n = s.n;
  VlaPolicy::ResizeBatch(n, policy.config().image, &batch->observations);
  batch->observations.images = r.chunks.images.middleRows(lo, n);
  batch->observations.proprio = r.chunks.proprio.middleRows(lo, n);
  batch->observations.tokens.assign(r.chunks.tokens.begin() + lo, r.chunks.tokens.begin() + lo + n);
  batch->tokens.assign(r.chunk_tokens.begin() + lo * kTokens, r.chunk_tokens.begin() + (lo + n) * kTokens);
  batch->logp_old.assign(r.chunk_logp.begin() + lo * kTokens, r.chunk_logp.begin() + (lo + n) * kTokens);
  batch->advantage.assign(n, s.member->advantage);
  if (options.kl_beta > 0) {  // the reference's log-probabilities of the sampled tokens
    policy.Forward(ref_params, batch->observations, ws);
    const nn::Mat lp = policy.head().LogProb(ws->logits, batch->tokens, temperature);
    batch->logp_ref.resize(static_cast<size_t>(n) * kTokens);
    for (int i = 0; i < n * kTokens; ++i) batch->logp_ref[i] = lp.data()[i];
  }
  part->setZero();
  const double l = GrpoLossAndGradient(policy, params, *batch, temperature, options, ws, part->data());
  const float w = static_cast<float>(n) / rows;
  *acc += *part * w;
  return l * w;
}

}  // namespace

double GroupGradient(const VlaPolicy& policy, const float* params, const std::vector<GroupMember>& members,
                     float temperature, VlaPolicy::Workspace* ws, float* grads, const GrpoOptions& options,
                     const float* ref_params) {
  if (options.kl_beta > 0 && !ref_params)
    throw std::invalid_argument("kl_beta " + std::to_string(options.kl_beta) + " needs the reference parameters");
  if (options.threads < 1 || options.threads > 256)
    throw std::invalid_argument("GRPO update threads must be in [1, 256], got " + std::to_string(options.threads));
  int rows = 0;
  std::vector<Slice> slices;
  for (const auto& m : members) {
    rows += m.rollout->chunks.size();
    for (int lo = 0; lo < m.rollout->chunks.size(); lo += kUpdateRows)
      slices.push_back({&m, lo, std::min(kUpdateRows, m.rollout->chunks.size() - lo)});
  }
  if (rows == 0) return 0;
  Eigen::Map<nn::Vec> total(grads, policy.num_params());
  const int threads = std::min<int>(options.threads, static_cast<int>(slices.size()));
  if (threads == 1) {  // the published figures: every slice in order on the caller's thread
    GrpoBatch batch;
    nn::Vec part(policy.num_params());
    double loss = 0;
    for (const Slice& s : slices)
      loss += SliceGradient(policy, params, s, rows, temperature, options, ref_params, ws, &batch, &part, &total);
    return loss;
  }
  // Contiguous runs of slices per thread, summed in thread order: deterministic for a
  // given thread count (not bit-equal across counts: the sums associate differently).
  std::vector<VlaPolicy::Workspace> own(threads - 1);
  nn::ShardedGradient sharded(threads, policy.num_params());
  const double loss = sharded.ComputeSummed(static_cast<int>(slices.size()), [&](int t, int lo, int n, float* grad) {
    GrpoBatch batch;
    nn::Vec part(policy.num_params());
    Eigen::Map<nn::Vec> acc(grad, policy.num_params());
    double l = 0;
    for (int k = lo; k < lo + n; ++k)
      l += SliceGradient(policy, params, slices[k], rows, temperature, options, ref_params, t == 0 ? ws : &own[t - 1],
                         &batch, &part, &acc);
    return static_cast<float>(l);
  });
  total += *sharded.total();
  return loss;
}

nn::Vec ProjectConflicting(std::vector<nn::Vec>* grads, uint64_t seed, SurgeryStats* stats) {
  if (grads->empty()) throw std::invalid_argument("ProjectConflicting: no gradients");
  const size_t k = grads->size();
  const Eigen::Index n = (*grads)[0].size();
  for (const nn::Vec& g : *grads)
    if (g.size() != n)
      throw std::invalid_argument("ProjectConflicting: gradients of " + std::to_string(n) + " and " +
                                  std::to_string(g.size()) + " floats");
  const std::vector<nn::Vec> original = *grads;
  // The originals' dot products, each pair once: the norms and the cosines come from them.
  std::vector<std::vector<double>> gram(k, std::vector<double>(k));
  for (size_t i = 0; i < k; ++i)
    for (size_t j = i; j < k; ++j) gram[i][j] = gram[j][i] = original[i].cast<double>().dot(original[j].cast<double>());
  SurgeryStats local;
  nn::Vec sum = nn::Vec::Zero(n);
  for (size_t i = 0; i < k; ++i) {
    std::vector<size_t> order;
    for (size_t j = 0; j < k; ++j)
      if (j != i) order.push_back(j);
    // Fisher-Yates on mt19937_64's draws: the same order on every standard library.
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + i);
    for (size_t a = order.size(); a > 1; --a) std::swap(order[a - 1], order[rng() % a]);
    nn::Vec& g = (*grads)[i];
    for (size_t j : order) {
      if (gram[j][j] == 0) continue;
      ++local.pairs;
      if (gram[i][i] > 0) {
        const double c = gram[i][j] / std::sqrt(gram[i][i] * gram[j][j]);
        local.cos_sum += c;
        local.abs_cos_sum += std::abs(c);
      }
      const double dot = g.cast<double>().dot(original[j].cast<double>());
      if (dot >= 0) continue;
      ++local.conflicts;
      g -= static_cast<float>(dot / gram[j][j]) * original[j];
    }
    sum += g;
  }
  if (stats) stats->Add(local);
  return sum;
}

std::vector<double> GuardLogp(const VlaPolicy& policy, const float* params, const std::vector<GroupMember>& guard,
                              float temperature, VlaPolicy::Workspace* ws) {
  VlaPolicy::Batch batch;
  std::vector<int> tokens;
  std::vector<double> out;
  int rows = 0;  // filled rows of `batch`
  auto flush = [&] {
    if (rows == 0) return;
    if (rows < batch.size()) {  // the last, partial batch: keep its rows
      batch.images.conservativeResize(rows, Eigen::NoChange);
      batch.proprio.conservativeResize(rows, Eigen::NoChange);
      batch.tokens.resize(rows);
    }
    policy.Forward(params, batch, ws);
    const nn::Mat lp = policy.head().LogProb(ws->logits, tokens, temperature);
    out.insert(out.end(), lp.data(), lp.data() + static_cast<size_t>(rows) * kTokens);
    rows = 0;
    tokens.clear();
  };
  for (const GroupMember& m : guard) {
    const RolloutResult& r = *m.rollout;
    for (int c = 0; c < r.chunks.size(); c += kTrustStride) {
      if (rows == 0) VlaPolicy::ResizeBatch(kUpdateRows, policy.config().image, &batch);
      batch.images.row(rows) = r.chunks.images.row(c);
      batch.proprio.row(rows) = r.chunks.proprio.row(c);
      batch.tokens[rows] = r.chunks.tokens[c];
      tokens.insert(tokens.end(), r.chunk_tokens.begin() + c * kTokens, r.chunk_tokens.begin() + (c + 1) * kTokens);
      if (++rows == kUpdateRows) flush();
    }
  }
  flush();
  return out;
}

std::vector<double> RecordedGuardLogp(const std::vector<GroupMember>& guard) {
  std::vector<double> out;
  for (const GroupMember& m : guard) {
    const RolloutResult& r = *m.rollout;
    for (int c = 0; c < r.chunks.size(); c += kTrustStride)
      out.insert(out.end(), r.chunk_logp.begin() + c * kTokens, r.chunk_logp.begin() + (c + 1) * kTokens);
  }
  return out;
}

double MeanK3(const std::vector<double>& ref, const std::vector<double>& logp) {
  if (ref.size() != logp.size())
    throw std::invalid_argument("MeanK3: " + std::to_string(ref.size()) + " reference log-probabilities against " +
                                std::to_string(logp.size()));
  if (ref.empty()) return 0.0;
  double sum = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    const double r = ref[i] - logp[i];
    sum += std::exp(r) - r - 1;
  }
  return sum / static_cast<double>(ref.size());
}

double SampledKl(const VlaPolicy& policy, const float* params, const std::vector<GroupMember>& guard, float temperature,
                 VlaPolicy::Workspace* ws) {
  return MeanK3(RecordedGuardLogp(guard), GuardLogp(policy, params, guard, temperature, ws));
}

double GrpoUpdate(const VlaPolicy& policy, nn::Vec* params, nn::Adam* adam, const std::vector<GroupMember>& members,
                  float temperature, int epochs, VlaPolicy::Workspace* ws, const GrpoOptions& options,
                  const float* ref_params, const std::vector<GroupMember>* guard, TrustRegionStats* stats,
                  DemoAnchor* anchor, SurgeryStats* surgery) {
  if (epochs < 1) throw std::invalid_argument("epochs must be >= 1, got " + std::to_string(epochs));
  if (members.empty()) throw std::invalid_argument("a GRPO group needs members");
  if (!(options.max_kl >= 0))
    throw std::invalid_argument("the trust region's max_kl must be >= 0, got " + std::to_string(options.max_kl));
  if (options.frozen_params < 0 || options.frozen_params > policy.num_params())
    throw std::invalid_argument("frozen_params must be in [0, " + std::to_string(policy.num_params()) + "], got " +
                                std::to_string(options.frozen_params));
  nn::Vec grads(policy.num_params()), before;
  TrustRegionStats local;
  TrustRegionStats& st = stats ? *stats : local;
  const std::vector<GroupMember>& region = guard ? *guard : members;
  // The trust region's reference: the policy before this update, on the region's tokens.
  std::vector<double> ref;
  if (options.max_kl > 0) ref = GuardLogp(policy, params->data(), region, temperature, ws);
  auto kl_at = [&](const nn::Vec& p) { return MeanK3(ref, GuardLogp(policy, p.data(), region, temperature, ws)); };
  // Gradient surgery's groups: the members by part, in the order parts first appear, and
  // each part's share of the step's tokens (its weight in the step's mean loss).
  std::vector<std::vector<GroupMember>> parts;
  std::vector<double> weights;
  if (options.gradient_surgery) {
    std::vector<int> ids;
    long total_rows = 0;
    for (const GroupMember& m : members) {
      const size_t k = std::find(ids.begin(), ids.end(), m.part) - ids.begin();
      if (k == ids.size()) {
        ids.push_back(m.part);
        parts.emplace_back();
        weights.push_back(0);
      }
      parts[k].push_back(m);
      weights[k] += m.rollout->chunks.size();
      total_rows += m.rollout->chunks.size();
    }
    for (double& w : weights) w = total_rows ? w / total_rows : 0.0;
  }
  double first = 0;
  for (int e = 0; e < epochs; ++e) {
    grads.setZero();
    double loss = 0;
    if (parts.size() < 2) {
      loss = GroupGradient(policy, params->data(), members, temperature, ws, grads.data(), options, ref_params);
    } else {
      // Each group's share of the step's mean loss, then PCGrad.
      std::vector<nn::Vec> part_grads;
      for (size_t k = 0; k < parts.size(); ++k) {
        part_grads.push_back(nn::Vec::Zero(policy.num_params()));
        loss += weights[k] * GroupGradient(policy, params->data(), parts[k], temperature, ws, part_grads.back().data(),
                                           options, ref_params);
        part_grads.back() *= static_cast<float>(weights[k]);
        part_grads.back().head(options.frozen_params).setZero();  // project the trained part only
      }
      grads = ProjectConflicting(&part_grads, static_cast<uint64_t>(adam->steps()), surgery);
    }
    if (e == 0) first = loss;
    if (anchor) anchor->AddGradient(params->data(), adam->steps(), grads.data());
    grads.head(options.frozen_params).setZero();  // before the step: the clip norm is the trained part's
    if (options.max_kl > 0) before = *params;
    adam->Step(params, &grads);
    ++st.steps;
    if (options.max_kl <= 0) continue;
    double kl = kl_at(*params);
    st.step_kl_sum += kl;
    st.step_kl_max = std::max(st.step_kl_max, kl);
    if (kl <= options.max_kl) {
      st.kl_max = std::max(st.kl_max, kl);
      continue;
    }
    // Back along the step (the optimizer's moments keep what the gradient taught them).
    const nn::Vec step = *params - before;
    float scale = 1.0f;
    for (int k = 0; k < kTrustBacktracks && kl > options.max_kl; ++k) {
      scale *= 0.5f;
      *params = before + scale * step;
      kl = kl_at(*params);
    }
    if (kl > options.max_kl) {
      *params = before;
      kl = kl_at(*params);
      ++st.undone;
    } else {
      ++st.backtracked;
    }
    st.kl_max = std::max(st.kl_max, kl);
    break;  // out of the region once: no further epoch
  }
  return first;
}

}  // namespace evolve
