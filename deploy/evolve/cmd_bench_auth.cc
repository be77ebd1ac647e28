// evolve bench auth: what authentication costs: sealing (the keyed BLAKE2b MAC) and opening a
// message, the learner's and the coordinator's Ed25519 signature and its check, per
// message of typical sizes and per weight set of the default policy (chunked as the learner
// sends it). Medians over repeated runs, in one process.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "deploy/cli/flag_parser.h"
#include "deploy/evolve/cli_common.h"
#include "deploy/evolve/commands.h"
#include "lcmtypes/chunking.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/role_keys.h"
#include "learner/vla_policy.h"
#include "learner/weights_payload.h"

namespace evolve::cli {
namespace {

// Median wall time of `reps` calls, in microseconds.
template <typename F>
double MedianMicros(int reps, F&& f) {
  return 1e6 * MedianSeconds(reps, f);
}

}  // namespace

int BenchAuth(int argc, char** argv) {
  FlagParser flags("evolve bench auth",
                   "Cost of message authentication: MAC, Ed25519 role signature and their checks, per message and "
                   "per weight set.");
  flags.Add("reps", "200", "repetitions per figure (the median is shown), [5, 100000]");
  if (!flags.Parse(argc, argv)) return 0;
  const int reps = static_cast<int>(flags.GetInt("reps", 5, 100000));
  const std::string dir = std::filesystem::temp_directory_path() / ("evolve_bench_auth_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string why = WriteRoleKeyPair(dir, "learner");
  if (!why.empty()) throw std::runtime_error(why);
  std::string secret, error;
  std::array<uint8_t, 32> pub{};
  if (!LoadSigningKey(dir + "/learner.sign.key", &secret, &error) ||
      !LoadRolePublicKey(dir + "/learner.sign.pub", &pub, &error))
    throw std::runtime_error(error);
  std::filesystem::remove_all(dir);
  const std::string key(64, 'k');
  MessageAuth mac_only(key), signer(key);
  signer.SetSigningKey(secret);

  std::printf("%-34s %12s %12s %12s %12s\n", "message", "seal (MAC)", "open (MAC)", "seal+sign", "open+verify");
  for (size_t size : {size_t{200}, size_t{4000}, size_t{60000}}) {
    const std::vector<uint8_t> body(size, 7);
    std::vector<uint8_t> a, b;
    const double seal = MedianMicros(reps, [&] { a = body; mac_only.Seal(&a); });
    const double sign = MedianMicros(reps, [&] { b = body; signer.Seal(&b); });
    MessageAuth::Opened o;
    const double open = MedianMicros(reps, [&] { mac_only.Open(a.data(), a.size(), &o); });
    bool ok = true;
    const double verify = MedianMicros(reps, [&] {
      ok &= signer.Open(b.data(), b.size(), &o) && MessageAuth::VerifyRole(b.data(), o, pub.data());
    });
    if (!ok) throw std::runtime_error("a signed message did not verify");
    std::printf("%-34s %9.2f us %9.2f us %9.2f us %9.2f us\n", (std::to_string(size) + " bytes").c_str(), seal, open,
                sign, verify);
  }
  // A whole weight set of the default policy, as the learner sends it (60 KB chunks).
  VlaPolicy policy;
  const auto payload = EncodeWeights(policy.architecture(), nn::Vec::Zero(policy.num_params()));
  const auto chunks = SplitIntoChunks({"bench", "learner-bench-1", 1, "weights", 1}, payload, 60000);
  std::vector<std::vector<uint8_t>> encoded;
  for (const chunk_t& c : chunks) {
    std::vector<uint8_t> e(c.getEncodedSize());
    c.encode(e.data(), 0, static_cast<int>(e.size()));
    encoded.push_back(std::move(e));
  }
  const int set_reps = std::max(5, reps / 20);
  std::vector<std::vector<uint8_t>> sealed = encoded;
  const double set_mac = MedianMicros(set_reps, [&] {
    for (size_t i = 0; i < encoded.size(); ++i) { sealed[i] = encoded[i]; mac_only.Seal(&sealed[i]); }
  });
  const double set_sign = MedianMicros(set_reps, [&] {
    for (size_t i = 0; i < encoded.size(); ++i) { sealed[i] = encoded[i]; signer.Seal(&sealed[i]); }
  });
  MessageAuth::Opened o;
  const double set_verify = MedianMicros(set_reps, [&] {
    for (const auto& s : sealed) signer.Open(s.data(), s.size(), &o), MessageAuth::VerifyRole(s.data(), o, pub.data());
  });
  std::printf("weight set: %.2f MB in %zu chunks: seal (MAC) %.2f ms, seal+sign %.2f ms, open+verify %.2f ms "
              "(per actor)\n", payload.size() / 1e6, chunks.size(), set_mac / 1e3, set_sign / 1e3, set_verify / 1e3);
  return 0;
}

}  // namespace evolve::cli
