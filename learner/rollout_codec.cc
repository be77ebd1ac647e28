#include "learner/rollout_codec.h"

#include <cmath>

namespace evolve {

void EncodeRolloutChunks(const RolloutResult& r, int image, int render_size, rollout_t* m) {
  const int n = r.chunks.size();
  const int per = 6 * image * image;
  m->num_chunks = n;
  m->image = image;
  m->image_levels = StackLevels(render_size, image);
  m->num_image_values = n * per;
  m->images.resize(static_cast<size_t>(n) * per);
  const float* src = r.chunks.images.data();  // row-major: one chunk per row
  for (size_t i = 0; i < m->images.size(); ++i) m->images[i] = QuantizeStacked(src[i], m->image_levels);
  m->num_proprio = n * kProprioDims;
  m->proprio.assign(r.chunks.proprio.data(), r.chunks.proprio.data() + m->num_proprio);
  m->instruction_tokens = n ? r.chunks.tokens[0] : std::vector<int>();
  m->num_instruction_tokens = static_cast<int32_t>(m->instruction_tokens.size());
  m->num_action_tokens = n * kTokens;
  m->action_tokens.assign(r.chunk_tokens.begin(), r.chunk_tokens.begin() + m->num_action_tokens);
  m->logp_old.resize(m->num_action_tokens);
  for (int i = 0; i < m->num_action_tokens; ++i) m->logp_old[i] = static_cast<float>(r.chunk_logp[i]);
  m->steps = r.steps;
  m->unstable = r.unstable;
}

bool DecodeRolloutChunks(const rollout_t& m, int image, RolloutResult* out, std::string* error) {
  auto fail = [&](const std::string& what) {
    *error = "rollout of job " + std::to_string(m.job_id) + " from " + m.sender + ": " + what;
    return false;
  };
  const int n = m.num_chunks;
  const int per = 6 * image * image;
  if (n < 1 || n > 4096) return fail("num_chunks must be in [1, 4096], got " + std::to_string(n));
  if (m.image != image) return fail("image size " + std::to_string(m.image) + " != the policy's " + std::to_string(image));
  if (m.image_levels < 255 || m.image_levels > 255 * 64)
    return fail("image_levels must be 255 f^2, got " + std::to_string(m.image_levels));
  if (m.num_image_values != static_cast<int64_t>(n) * per || m.images.size() != static_cast<size_t>(m.num_image_values))
    return fail("image values " + std::to_string(m.num_image_values) + " != chunks x " + std::to_string(per));
  if (m.num_proprio != n * kProprioDims || m.proprio.size() != static_cast<size_t>(m.num_proprio))
    return fail("proprio values " + std::to_string(m.num_proprio) + " != chunks x " + std::to_string(kProprioDims));
  if (m.num_action_tokens != n * kTokens || m.action_tokens.size() != static_cast<size_t>(m.num_action_tokens) ||
      m.logp_old.size() != static_cast<size_t>(m.num_action_tokens))
    return fail("action tokens " + std::to_string(m.num_action_tokens) + " != chunks x 56");
  if (m.num_instruction_tokens < 1 || m.num_instruction_tokens > 256)
    return fail("instruction tokens must be 1..256, got " + std::to_string(m.num_instruction_tokens));
  if (!std::isfinite(m.reward) || m.reward < 0 || m.reward > 1) return fail("reward must be in [0, 1]");
  for (int16_t q : m.images)
    if (q < 0 || q > m.image_levels) return fail("image value out of [0, levels]");
  for (float p : m.proprio)
    if (!std::isfinite(p)) return fail("non-finite proprioception");
  for (int16_t t : m.action_tokens)
    if (t < 0 || t >= kBins) return fail("action token out of [0, 256)");
  for (float l : m.logp_old)
    if (!std::isfinite(l) || l > 1e-4f) return fail("log-probability must be finite and <= 0");
  VlaPolicy::ResizeBatch(n, image, &out->chunks);
  float* dst = out->chunks.images.data();
  for (size_t i = 0; i < m.images.size(); ++i) dst[i] = DequantizeStacked(m.images[i], m.image_levels);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < kProprioDims; ++j) out->chunks.proprio(i, j) = m.proprio[i * kProprioDims + j];
    out->chunks.tokens[i] = m.instruction_tokens;
  }
  out->chunk_tokens.assign(m.action_tokens.begin(), m.action_tokens.end());
  out->chunk_logp.assign(m.logp_old.begin(), m.logp_old.end());
  out->steps = m.steps;
  out->unstable = m.unstable;
  return true;
}

}  // namespace evolve
