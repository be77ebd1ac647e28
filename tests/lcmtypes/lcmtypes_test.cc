// Every lcmtype round-trips through encode/decode, and a damaged buffer is refused.
#include <gtest/gtest.h>

#include <vector>

#include "evolve/ack_t.hpp"
#include "evolve/chunk_t.hpp"
#include "evolve/critic_reply_t.hpp"
#include "evolve/critic_request_t.hpp"
#include "evolve/estop_t.hpp"
#include "evolve/frame_t.hpp"
#include "evolve/heartbeat_t.hpp"
#include "evolve/job_t.hpp"
#include "evolve/learner_status_t.hpp"
#include "evolve/netcheck_t.hpp"
#include "evolve/resend_t.hpp"
#include "evolve/rollout_t.hpp"
#include "evolve/stage_t.hpp"
#include "lcmtypes/finished_group.h"
#include "lcmtypes/typed_subscription.h"

namespace evolve {
namespace {

template <typename T>
std::vector<uint8_t> Encode(const T& msg) {
  std::vector<uint8_t> buf(msg.getEncodedSize());
  EXPECT_EQ(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

// Decodes `msg`'s encoding, re-encodes the result and expects the same bytes; also
// expects a truncated buffer and a wrong fingerprint to be refused.
template <typename T>
T RoundTrip(const T& msg) {
  const std::vector<uint8_t> bytes = Encode(msg);
  T back;
  EXPECT_EQ(back.decode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  EXPECT_EQ(Encode(back), bytes);
  T scratch;
  EXPECT_LT(scratch.decode(bytes.data(), 0, static_cast<int>(bytes.size()) - 1), 0) << "truncated";
  std::vector<uint8_t> wrong = bytes;
  wrong[0] ^= 0xff;
  EXPECT_LT(scratch.decode(wrong.data(), 0, static_cast<int>(wrong.size())), 0) << "fingerprint";
  return back;
}

TEST(LcmTypes, Heartbeat) {
  heartbeat_t m{};
  m.utime = 1700000000000001;
  m.run_id = "run-a";
  m.role = "actor";
  m.sender = "actor-host-42";
  m.host = "host";
  m.pid = 42;
  m.state = "busy";
  m.seq = 9;
  m.weight_version = 3;
  m.load = 0.5f;
  m.num_counters = 2;
  m.counter_names = {"requests", "dropped_bad_run_id"};
  m.counter_values = {10, 1};
  const heartbeat_t b = RoundTrip(m);
  EXPECT_EQ(b.sender, m.sender);
  EXPECT_EQ(b.counter_names, m.counter_names);
  EXPECT_EQ(b.counter_values, m.counter_values);
  EXPECT_FLOAT_EQ(b.load, 0.5f);
}

TEST(LcmTypes, Ack) {
  ack_t m{};
  m.utime = 5;
  m.run_id = "r";
  m.sender = "learner-h-1";
  m.target = "actor-h-2";
  m.seq = 77;
  EXPECT_EQ(RoundTrip(m).seq, 77);
}

TEST(LcmTypes, Chunk) {
  chunk_t m{};
  m.utime = 6;
  m.run_id = "r";
  m.sender = "learner-h-1";
  m.seq = 3;
  m.kind = "weights";
  m.object_id = 12;
  m.index = 1;
  m.count = 4;
  m.total_size = 1 << 20;
  m.checksum = -1234567890123LL;
  m.size = 300;
  m.data.resize(300);
  for (int i = 0; i < 300; ++i) m.data[i] = static_cast<uint8_t>(i * 7);
  const chunk_t b = RoundTrip(m);
  EXPECT_EQ(b.data, m.data);
  EXPECT_EQ(b.checksum, m.checksum);
}

TEST(LcmTypes, Job) {
  job_t m{};
  m.utime = 7;
  m.run_id = "r";
  m.sender = "coordinator-h-1";
  m.seq = 1;
  m.job_id = 1001;
  m.target = "actor-h-3";
  m.suite = "long";
  m.task = 9;
  m.init_seed = 3000017;
  m.rollout_seed = 99;
  m.group_id = 125;
  m.horizon = 364;
  m.weight_version = 4;
  m.group_size = 8;
  m.member = 5;
  m.reward_mode = "interval";
  m.temperature = 1.6f;
  m.tau = 0.95f;
  const job_t b = RoundTrip(m);
  EXPECT_EQ(b.member, 5);
  EXPECT_FLOAT_EQ(b.temperature, 1.6f);
  EXPECT_EQ(b.horizon, 364);
  EXPECT_EQ(b.reward_mode, "interval");
}

TEST(LcmTypes, Rollout) {
  rollout_t m{};
  m.utime = 9;
  m.run_id = "r";
  m.sender = "actor-h-2";
  m.job_id = 17;
  m.group_id = 3;
  m.group_size = 8;
  m.member = 2;
  m.suite = "object";
  m.task = 4;
  m.init_seed = 3000001;
  m.weight_version = 6;
  m.temperature = 1.6f;
  m.reward = 0.75;
  m.critic_calls = 12;
  m.steps = 96;
  m.unstable = false;
  m.num_chunks = 2;
  m.image = 2;
  m.image_levels = 1020;
  m.num_image_values = 2 * 6 * 2 * 2;
  for (int i = 0; i < m.num_image_values; ++i) m.images.push_back(static_cast<int16_t>(i * 40));
  m.num_proprio = 16;
  m.proprio.assign(16, 0.25f);
  m.num_instruction_tokens = 3;
  m.instruction_tokens = {4, 5, 6};
  m.num_action_tokens = 112;
  for (int i = 0; i < 112; ++i) m.action_tokens.push_back(static_cast<int16_t>(i * 2));
  m.logp_old.assign(112, -5.5f);
  const rollout_t b = RoundTrip(m);
  EXPECT_EQ(b.images, m.images);
  EXPECT_EQ(b.action_tokens, m.action_tokens);
  EXPECT_EQ(b.logp_old, m.logp_old);
}

TEST(LcmTypes, LearnerStatus) {
  learner_status_t m{};
  m.utime = 10;
  m.run_id = "r";
  m.sender = "learner-h-1";
  m.weight_version = 4;
  m.weight_checksum = 0x1234567890abcdefLL;
  m.weight_chunks = 126;
  m.updates = 4;
  m.rollouts_accepted = 40;
  m.rollouts_duplicate = 1;
  m.rollouts_stale = 0;
  m.rollouts_invalid = 0;
  m.num_open = 2;
  m.open_jobs = {41, 42};
  m.num_done = 1;
  m.done_group = {5};
  m.done_used = {true};
  m.done_reward_sum = {3.5};
  m.done_rollouts = {8};
  m.done_critic_calls = {96};
  m.done_version = {4};
  m.done_iteration = {2};
  m.done_utime = {1700000000000000};
  m.num_rejected = 0;
  const learner_status_t b = RoundTrip(m);
  EXPECT_EQ(b.open_jobs, m.open_jobs);
  EXPECT_EQ(b.done_reward_sum, m.done_reward_sum);
  EXPECT_EQ(b.done_iteration, m.done_iteration);
  EXPECT_EQ(b.done_utime, m.done_utime);
}

// Finished groups go in and come out through one pair of functions, so the parallel done_*
// arrays and num_done cannot disagree on the wire.
TEST(LcmTypes, FinishedGroupsRoundTripThroughTheStatus) {
  learner_status_t m{};
  m.run_id = "r";
  m.sender = "learner-h-1";
  AppendFinished(&m, {5, true, 3.5, 8, 96, 4, 2, 1700000000000000});
  AppendFinished(&m, {6, false, 0.0, 8, 90, 4, 3, 1700000000000001});
  ASSERT_EQ(m.num_done, 2);
  const learner_status_t b = RoundTrip(m);
  ASSERT_EQ(b.num_done, 2);
  const FinishedGroup g = FinishedAt(b, 1);
  EXPECT_EQ(g.group, 6);
  EXPECT_FALSE(g.used);
  EXPECT_EQ(g.rollouts, 8);
  EXPECT_EQ(g.critic_calls, 90);
  EXPECT_EQ(g.iteration, 3);
  EXPECT_EQ(g.utime, 1700000000000001);
  EXPECT_TRUE(FinishedAt(b, 0).used);
  EXPECT_DOUBLE_EQ(FinishedAt(b, 0).reward_sum, 3.5);
}

TEST(LcmTypes, FinishedAtRefusesAnIndexOutsideTheListOrShortArrays) {
  learner_status_t m{};
  AppendFinished(&m, {5, true, 3.5, 8, 96, 4, 2, 17});
  EXPECT_THROW(FinishedAt(m, 1), std::out_of_range);
  EXPECT_THROW(FinishedAt(m, -1), std::out_of_range);
  m.done_utime.clear();  // hand-built, one array short of num_done
  try {
    FinishedAt(m, 0);
    ADD_FAILURE() << "no throw";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("num_done 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("shorter"), std::string::npos) << e.what();
  }
}

TEST(LcmTypes, Resend) {
  resend_t m{};
  m.utime = 11;
  m.run_id = "r";
  m.sender = "actor-h-2";
  m.target = "learner-h-1";
  m.kind = "weights";
  m.object_id = 4;
  m.num_missing = 3;
  m.missing = {0, 7, 125};
  EXPECT_EQ(RoundTrip(m).missing, m.missing);
}

TEST(LcmTypes, Stage) {
  stage_t m{};
  m.utime = 8;
  m.run_id = "r";
  m.iteration = 3;
  m.iteration_utime = 5;
  m.stage = 1;
  m.horizon = 208;
  m.weight_version = 3;
  m.done = true;
  const stage_t b = RoundTrip(m);
  EXPECT_TRUE(b.done);
  EXPECT_EQ(b.horizon, 208);
  EXPECT_EQ(b.iteration_utime, 5);
}

TEST(LcmTypes, CriticRequestAndReply) {
  critic_request_t q{};
  q.utime = 9;
  q.run_id = "r";
  q.sender = "actor-h-2";
  q.request_id = 17;
  q.worker = "";
  q.instruction = "turn on the stove";
  q.height = q.width = 4;
  q.channels = 3;
  q.frame_size = 48;
  q.frame_a.assign(48, 1);
  q.frame_b.assign(48, 200);
  const critic_request_t qb = RoundTrip(q);
  EXPECT_EQ(qb.frame_b, q.frame_b);
  critic_reply_t r{};
  r.utime = 10;
  r.run_id = "r";
  r.worker = "critic-h-5";
  r.target = "actor-h-2";
  r.request_id = 17;
  r.progress = -12.5f;
  r.batch_size = 8;
  EXPECT_FLOAT_EQ(RoundTrip(r).progress, -12.5f);
}

TEST(LcmTypes, Estop) {
  estop_t m{};
  m.utime = 1700000000000000;
  m.run_id = "r";
  m.sender = "stop-host-1";
  m.seq = 5;
  m.stop = true;
  m.reason = "gripper jammed";
  const estop_t b = RoundTrip(m);
  EXPECT_TRUE(b.stop);
  EXPECT_EQ(b.reason, m.reason);
}

TEST(LcmTypes, Frame) {
  frame_t m{};
  m.run_id = "r";
  m.sender = "actor-1";
  m.suite = "object";
  m.task = 3;
  m.step = 48;
  m.progress = 0.25f;
  m.camera = "agentview";
  m.width = m.height = 128;
  m.format = "jpeg";
  m.data = {0xff, 0xd8, 0xff, 0xd9};
  m.size = static_cast<int32_t>(m.data.size());
  const frame_t b = RoundTrip(m);
  EXPECT_EQ(b.data, m.data);
  EXPECT_FLOAT_EQ(b.progress, 0.25f);
}

TEST(LcmTypes, Netcheck) {
  netcheck_t m{};
  m.run_id = "r";
  m.sender = "task0";
  m.target = "task1";
  m.kind = "report";
  m.seq = 9;
  m.chunks = 120;
  m.chunks_sent = 125;
  m.span_us = 70000;
  m.bytes = 7200000;
  const netcheck_t b = RoundTrip(m);
  EXPECT_EQ(b.chunks, 120);
  EXPECT_EQ(b.bytes, 7200000);
}

TEST(LcmTypes, HostileLengthsAreRefusedWithoutAllocatingOrThrowing) {
  // Found by the fuzzer. A count field far beyond the bytes present: refused before any
  // allocation (harden_decoders.sh) instead of sizing a vector of 2^31 elements.
  resend_t m{};
  m.run_id = "r";
  m.sender = m.target = m.kind = "x";
  m.num_missing = 1;
  m.missing = {5};
  std::vector<uint8_t> bytes = Encode(m);
  const size_t count_at = bytes.size() - 8;  // num_missing, then one int32
  bytes[count_at] = 0x7f;
  resend_t out{};
  EXPECT_LT(out.decode(bytes.data(), 0, static_cast<int>(bytes.size())), 0);
  EXPECT_TRUE(out.missing.empty());
  // A string whose length field is zero: lcm-gen's decoder throws; SafeDecode refuses it.
  stage_t s{};
  s.run_id = "r";
  std::vector<uint8_t> sb = Encode(s);
  sb[8 + 8 + 3] = 0;  // the run_id length (after the hash and utime) 2 -> 0
  stage_t back{};
  EXPECT_FALSE(SafeDecode(sb.data(), sb.size(), &back));
}

TEST(LcmTypes, EveryGeneratedTypeIsCovered) {
  // Fingerprints differ per type: a type added to lcmtypes/ must get a test above.
  const int64_t hashes[] = {heartbeat_t::getHash(), ack_t::getHash(), chunk_t::getHash(), job_t::getHash(),
                            stage_t::getHash(), critic_request_t::getHash(), critic_reply_t::getHash(),
                            rollout_t::getHash(), learner_status_t::getHash(), resend_t::getHash(),
                            estop_t::getHash(), frame_t::getHash(), netcheck_t::getHash()};
  for (size_t i = 0; i < std::size(hashes); ++i)
    for (size_t j = i + 1; j < std::size(hashes); ++j) EXPECT_NE(hashes[i], hashes[j]);
  EXPECT_EQ(std::size(hashes), static_cast<size_t>(EVOLVE_NUM_LCM_TYPES));
}

}  // namespace
}  // namespace evolve
