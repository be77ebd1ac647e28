// libFuzzer target: every EVOLVE lcmtype's decoder, the chunk assembler fed with what
// decodes as chunks, and the weights payload decoder. The first byte picks the decoder;
// the rest is the message. A decoder may refuse the input; it must never crash, read out of
// bounds (AddressSanitizer) or hand out a payload that fails its checksum.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "evolve/ack_t.hpp"
#include "evolve/chunk_t.hpp"
#include "evolve/critic_reply_t.hpp"
#include "evolve/critic_request_t.hpp"
#include "evolve/heartbeat_t.hpp"
#include "evolve/job_t.hpp"
#include "evolve/learner_status_t.hpp"
#include "evolve/resend_t.hpp"
#include "evolve/estop_t.hpp"
#include "evolve/frame_t.hpp"
#include "evolve/netcheck_t.hpp"
#include "evolve/rollout_t.hpp"
#include "evolve/stage_t.hpp"
#include "lcmtypes/chunking.h"
#include "lcmtypes/typed_subscription.h"
#include "learner/weights_payload.h"

namespace {

template <typename T>
void Decode(const uint8_t* data, size_t size) {
  T msg;
  // As every EVOLVE process decodes: SafeDecode (lcm-gen's decoders throw on some strings).
  if (evolve::SafeDecode(data, size, &msg)) {
    // What decodes must encode again (the bytes may differ: LCM strings end at a NUL).
    std::vector<uint8_t> again(msg.getEncodedSize());
    if (msg.encode(again.data(), 0, static_cast<int>(again.size())) < 0) __builtin_trap();
  }
}

evolve::ChunkAssembler& Assembler() {
  static evolve::ChunkAssembler a(8, 1 << 20);
  return a;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t which = data[0] % 15;
  const uint8_t* msg = data + 1;
  const size_t n = size - 1;
  switch (which) {
    case 0: Decode<evolve::ack_t>(msg, n); break;
    case 1: Decode<evolve::chunk_t>(msg, n); break;
    case 2: Decode<evolve::critic_reply_t>(msg, n); break;
    case 3: Decode<evolve::critic_request_t>(msg, n); break;
    case 4: Decode<evolve::heartbeat_t>(msg, n); break;
    case 5: Decode<evolve::job_t>(msg, n); break;
    case 6: Decode<evolve::learner_status_t>(msg, n); break;
    case 7: Decode<evolve::resend_t>(msg, n); break;
    case 8: Decode<evolve::rollout_t>(msg, n); break;
    case 9: Decode<evolve::stage_t>(msg, n); break;
    case 12: Decode<evolve::estop_t>(msg, n); break;
    case 13: Decode<evolve::frame_t>(msg, n); break;
    case 14: Decode<evolve::netcheck_t>(msg, n); break;
    case 10: {
      evolve::chunk_t c{};
      if (!evolve::SafeDecode(msg, n, &c)) break;
      std::vector<uint8_t> payload;
      if (Assembler().Add(c, &payload) == evolve::ChunkAssembler::Result::kComplete &&
          static_cast<int64_t>(evolve::Fnv1a64(payload.data(), payload.size())) != c.checksum)
        __builtin_trap();
      break;
    }
    case 11: {
      std::string arch, error;
      evolve::nn::Vec params;
      evolve::DecodeWeights(std::vector<uint8_t>(msg, msg + n), &arch, &params, &error);
      break;
    }
  }
  return 0;
}

#ifdef EVOLVE_FUZZ_SEED_WRITER
// The corpus: one valid encoded message of every type behind its selector byte, a whole
// one-chunk payload for the assembler and a valid weights payload, written into argv[1].
#include <cstdio>
#include <string>

namespace {

void Write(const std::string& dir, int which, const std::vector<uint8_t>& bytes) {
  const std::string path = dir + "/seed_" + std::to_string(which);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::exit(1);
  const uint8_t selector = static_cast<uint8_t>(which);
  std::fwrite(&selector, 1, 1, f);
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
}

template <typename T>
std::vector<uint8_t> Encoded(const T& m) {
  std::vector<uint8_t> b(m.getEncodedSize());
  if (m.encode(b.data(), 0, static_cast<int>(b.size())) < 0) std::exit(2);
  return b;
}

template <typename T>
T Named() {
  T m{};
  m.run_id = "seed_run";
  if constexpr (requires { m.sender; }) m.sender = "actor-seed-1";
  if constexpr (requires { m.target; }) m.target = "learner-seed-1";
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 1;
  const std::string dir = argv[1];
  Write(dir, 0, Encoded(Named<evolve::ack_t>()));
  const std::vector<uint8_t> payload = evolve::EncodeWeights("policy/v1 seed", evolve::nn::Vec::Constant(4, 0.5f));
  const auto chunks = evolve::SplitIntoChunks({"seed_run", "learner-seed-1", 1, "weights", 1}, payload, 60000);
  Write(dir, 1, Encoded(chunks[0]));
  Write(dir, 2, Encoded(Named<evolve::critic_reply_t>()));
  auto request = Named<evolve::critic_request_t>();
  Write(dir, 3, Encoded(request));
  auto heartbeat = Named<evolve::heartbeat_t>();
  heartbeat.role = "actor";
  Write(dir, 4, Encoded(heartbeat));
  auto job = Named<evolve::job_t>();
  job.suite = "object";
  job.reward_mode = "interval";
  Write(dir, 5, Encoded(job));
  Write(dir, 6, Encoded(Named<evolve::learner_status_t>()));
  auto resend = Named<evolve::resend_t>();
  resend.kind = "weights";
  resend.num_missing = 2;
  resend.missing = {0, 3};
  Write(dir, 7, Encoded(resend));
  auto rollout = Named<evolve::rollout_t>();
  rollout.suite = "object";
  rollout.reward_mode = "interval";
  Write(dir, 8, Encoded(rollout));
  Write(dir, 9, Encoded(Named<evolve::stage_t>()));
  Write(dir, 10, Encoded(chunks[0]));
  Write(dir, 11, payload);
  Write(dir, 12, Encoded(Named<evolve::estop_t>()));
  Write(dir, 13, Encoded(Named<evolve::frame_t>()));
  Write(dir, 14, Encoded(Named<evolve::netcheck_t>()));
  return 0;
}
#endif
