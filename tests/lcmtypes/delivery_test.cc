// Delivery pieces of DESIGN.md section 3: chunking and reassembly (any order, duplicates,
// gaps filled across retransmissions, malformed and mismatched chunks refused),
// retransmission with backoff until acknowledged, and de-duplication.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "lcmtypes/chunking.h"
#include "lcmtypes/dedup_window.h"
#include "lcmtypes/retransmit_queue.h"

namespace evolve {
namespace {

std::vector<uint8_t> Payload(size_t n, int seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> p(n);
  for (auto& b : p) b = static_cast<uint8_t>(rng());
  return p;
}

TEST(Chunking, Fnv1aMatchesTheReferenceValues) {
  EXPECT_EQ(Fnv1a64(nullptr, 0), 0xcbf29ce484222325ull);
  const uint8_t a[] = {'a'};
  EXPECT_EQ(Fnv1a64(a, 1), 0xaf63dc4c8601ec8cull);
}

TEST(Chunking, SplitsIntoSizedChunksAndReassemblesInAnyOrderWithDuplicates) {
  const auto payload = Payload(10007, 1);
  auto chunks = SplitIntoChunks({"r", "s", 5, "rollout", 9}, payload, 1000);
  ASSERT_EQ(chunks.size(), 11u);
  EXPECT_EQ(chunks.back().size, 7);
  for (const auto& c : chunks) EXPECT_EQ(c.count, 11);
  std::mt19937 rng(2);
  std::vector<chunk_t> shuffled = chunks;
  shuffled.insert(shuffled.end(), chunks.begin(), chunks.begin() + 3);  // duplicates
  std::shuffle(shuffled.begin(), shuffled.end(), rng);
  ChunkAssembler a;
  std::vector<uint8_t> out;
  int complete = 0;
  for (const auto& c : shuffled) {
    const auto r = a.Add(c, &out);
    if (r == ChunkAssembler::Result::kComplete) {
      ++complete;
      EXPECT_EQ(out, payload);
    }
  }
  // The duplicates that arrive after completion start a new partial but never complete it.
  EXPECT_EQ(complete, 1);
  EXPECT_EQ(a.rejected(), 0);
}

TEST(Chunking, GapsAreReportedAndFilledByARetransmission) {
  const auto payload = Payload(5000, 3);
  const auto chunks = SplitIntoChunks({"r", "s", 1, "weights", 4}, payload, 1000);
  ChunkAssembler a;
  std::vector<uint8_t> out;
  for (size_t i = 0; i < chunks.size(); ++i)
    if (i != 1 && i != 3) EXPECT_EQ(a.Add(chunks[i], &out), ChunkAssembler::Result::kIncomplete);
  EXPECT_EQ(a.Missing("s", "weights", 4), (std::vector<int>{1, 3}));
  EXPECT_TRUE(a.InProgress("s", "weights", 4));
  EXPECT_EQ(a.Add(chunks[3], &out), ChunkAssembler::Result::kIncomplete);
  EXPECT_EQ(a.Add(chunks[1], &out), ChunkAssembler::Result::kComplete);
  EXPECT_EQ(out, payload);
  EXPECT_FALSE(a.InProgress("s", "weights", 4));
}

TEST(Chunking, EmptyPayloadIsOneChunk) {
  const auto chunks = SplitIntoChunks({"r", "s", 1, "weights", 0}, {}, 1000);
  ASSERT_EQ(chunks.size(), 1u);
  ChunkAssembler a;
  std::vector<uint8_t> out = {1};
  EXPECT_EQ(a.Add(chunks[0], &out), ChunkAssembler::Result::kComplete);
  EXPECT_TRUE(out.empty());
}

TEST(Chunking, MalformedChunksAreRejectedAndCounted) {
  const auto payload = Payload(3000, 4);
  const auto chunks = SplitIntoChunks({"r", "s", 1, "rollout", 1}, payload, 1000);
  ChunkAssembler a(4, 1 << 20);
  std::vector<uint8_t> out;
  chunk_t bad = chunks[0];
  bad.index = 7;  // out of range
  EXPECT_EQ(a.Add(bad, &out), ChunkAssembler::Result::kRejected);
  bad = chunks[0];
  bad.size = 999;  // disagrees with data
  EXPECT_EQ(a.Add(bad, &out), ChunkAssembler::Result::kRejected);
  bad = chunks[0];
  bad.total_size = 2 << 20;  // over the limit
  EXPECT_EQ(a.Add(bad, &out), ChunkAssembler::Result::kRejected);
  bad = chunks[1];
  bad.data.resize(10);
  bad.size = 10;  // a middle chunk that does not tile the payload
  EXPECT_EQ(a.Add(bad, &out), ChunkAssembler::Result::kRejected);
  EXPECT_EQ(a.rejected(), 4);
}

TEST(Chunking, ACorruptedPayloadFailsItsChecksumAndIsNeverHandedOut) {
  const auto payload = Payload(3000, 5);
  auto chunks = SplitIntoChunks({"r", "s", 1, "weights", 2}, payload, 1000);
  chunks[1].data[17] ^= 0x40;
  ChunkAssembler a;
  std::vector<uint8_t> out;
  EXPECT_EQ(a.Add(chunks[0], &out), ChunkAssembler::Result::kIncomplete);
  EXPECT_EQ(a.Add(chunks[1], &out), ChunkAssembler::Result::kIncomplete);
  EXPECT_EQ(a.Add(chunks[2], &out), ChunkAssembler::Result::kRejected);
  EXPECT_TRUE(out.empty());
  EXPECT_FALSE(a.InProgress("s", "weights", 2));  // a retransmission starts clean
}

TEST(Chunking, AChunkOfADifferentPayloadUnderTheSameNameStartsOver) {
  const auto p1 = Payload(2000, 6), p2 = Payload(2500, 7);
  const auto c1 = SplitIntoChunks({"r", "s", 1, "weights", 3}, p1, 1000);
  const auto c2 = SplitIntoChunks({"r", "s", 2, "weights", 3}, p2, 1000);
  ChunkAssembler a;
  std::vector<uint8_t> out;
  a.Add(c1[0], &out);
  for (const auto& c : c2) a.Add(c, &out);
  EXPECT_EQ(out, p2);
}

TEST(Chunking, TheOldestPartialIsEvictedAtTheLimitAndOlderVersionsCanBeForgotten) {
  ChunkAssembler a(2);
  std::vector<uint8_t> out;
  for (int v = 0; v < 3; ++v) a.Add(SplitIntoChunks({"r", "s", v, "weights", v}, Payload(2000, v), 1000)[0], &out);
  EXPECT_EQ(a.partial(), 2u);
  EXPECT_FALSE(a.InProgress("s", "weights", 0));
  a.ForgetOlder("s", "weights", 2);
  EXPECT_EQ(a.partial(), 1u);
  EXPECT_TRUE(a.InProgress("s", "weights", 2));
}

TEST(Chunking, PacingKeepsTheRateUnderTheLimit) {
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  const auto chunks = SplitIntoChunks({"r", "s", 1, "weights", 1}, Payload(50000, 8), 5000);
  const auto start = std::chrono::steady_clock::now();
  const size_t bytes = PublishChunks(&lcm, "EVOLVE_R_WEIGHTS", chunks, {}, 1e6);  // 1 MB/s
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_GE(s, 0.9 * (bytes - chunks.back().data.size() - 128) / 1e6);
  EXPECT_EQ(PublishChunks(&lcm, "EVOLVE_R_WEIGHTS", chunks, {2, 4, 99}, 0), 2 * (5000 + 128u));
}

TEST(RetransmitQueue, ResendsWithBackoffUntilAcknowledged) {
  RetransmitQueue q({0.1, 2.0, 0.3});
  int sends = 0;
  const auto t0 = RetransmitQueue::Clock::now();
  q.Add(7, [&] { ++sends; });
  EXPECT_EQ(sends, 1);
  q.Poll(t0 + std::chrono::milliseconds(50));
  EXPECT_EQ(sends, 1);
  const auto t1 = t0 + std::chrono::milliseconds(150);
  q.Poll(t1);
  EXPECT_EQ(sends, 2);  // waited 0.1 s; the next wait is 0.2 s
  q.Poll(t1 + std::chrono::milliseconds(150));
  EXPECT_EQ(sends, 2);
  const auto t2 = t1 + std::chrono::milliseconds(250);
  q.Poll(t2);
  EXPECT_EQ(sends, 3);  // the next wait is capped at 0.3 s
  q.Poll(t2 + std::chrono::milliseconds(310));
  EXPECT_EQ(sends, 4);
  EXPECT_EQ(q.retransmissions(), 3);
  EXPECT_TRUE(q.Ack(7));
  EXPECT_FALSE(q.Ack(7));  // a duplicate acknowledgement
  q.Poll(t2 + std::chrono::seconds(10));
  EXPECT_EQ(sends, 4);
  EXPECT_EQ(q.pending(), 0u);
}

TEST(RetransmitQueue, BadTimeoutsAreRejected) {
  EXPECT_THROW(RetransmitQueue({0, 2, 1}), std::invalid_argument);
  EXPECT_THROW(RetransmitQueue({1, 0.5, 1}), std::invalid_argument);
  EXPECT_THROW(RetransmitQueue({1, 2, 0.5}), std::invalid_argument);
}

TEST(DedupWindow, RecognisesDuplicatesAndForgetsTheOldestFirst) {
  DedupWindow<std::pair<std::string, int64_t>> w(3);
  EXPECT_TRUE(w.Insert({"a", 1}));
  EXPECT_FALSE(w.Insert({"a", 1}));
  EXPECT_TRUE(w.Insert({"b", 1}));
  EXPECT_TRUE(w.Insert({"a", 2}));
  EXPECT_TRUE(w.Insert({"a", 3}));  // evicts ("a", 1)
  EXPECT_FALSE(w.Contains({"a", 1}));
  EXPECT_TRUE(w.Contains({"b", 1}));
  EXPECT_EQ(w.size(), 3u);
}

}  // namespace
}  // namespace evolve
