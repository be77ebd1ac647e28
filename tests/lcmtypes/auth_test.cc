// SHA-256, HMAC-SHA256 and BLAKE2b-256 (libsodium) against their published test vectors
// (FIPS 180-2 examples, RFC 4231) and an independent implementation; message sealing: a
// sealed message opens, a changed byte, another key, a missing or a version-1 trailer does
// not; the replay guard; key-file and URL rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <unistd.h>
#include <sys/stat.h>
#include <thread>
#include <fstream>
#include <filesystem>
#include <chrono>
#include <string>

#include "evolve/job_t.hpp"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/replay_guard.h"
#include "lcmtypes/role_keys.h"
#include "lcmtypes/typed_subscription.h"

namespace evolve {
namespace {

std::string Hex(const Digest256& d) {
  std::string s;
  char b[3];
  for (uint8_t x : d) {
    std::snprintf(b, sizeof(b), "%02x", x);
    s += b;
  }
  return s;
}

Digest256 Sha(const std::string& s) { return Sha256(reinterpret_cast<const uint8_t*>(s.data()), s.size()); }

TEST(Sha256, MatchesThePublishedVectors) {
  EXPECT_EQ(Hex(Sha("")), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Hex(Sha("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Hex(Sha("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Hex(Sha(std::string(1000000, 'a'))), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Blake2b256, MatchesThePublishedAndAnIndependentImplementation) {
  // The empty string's BLAKE2b-256 as published; "abc" and the keyed values from Python's
  // hashlib (the BLAKE2 reference code, not libsodium's): hashlib.blake2b(m, digest_size=32,
  // key=bytes(range(32))).
  EXPECT_EQ(Hex(Blake2b256(nullptr, 0)), "0e5751c026e543b2e8ab2eb06099daa1d1e5df47778f7787faab45cdf12fe3a8");
  EXPECT_EQ(Hex(Blake2b256(reinterpret_cast<const uint8_t*>("abc"), 3)),
            "bddd813c634239723171ef3fee98579b94964e3bb1cb3e427262c8c068d52319");
  Digest256 key;
  for (int i = 0; i < 32; ++i) key[i] = static_cast<uint8_t>(i);
  std::vector<uint8_t> m(255);
  for (int i = 0; i < 255; ++i) m[i] = static_cast<uint8_t>(i);
  EXPECT_EQ(Hex(KeyedBlake2b256(key, m.data(), m.size(), nullptr, 0)),
            "f60f5c4a575c43db6c93608515866ea998e04b35792f5a92b27aa5880cd6721e");
  // Two ranges are their concatenation, wherever the split.
  EXPECT_EQ(KeyedBlake2b256(key, m.data(), 100, m.data() + 100, 155), KeyedBlake2b256(key, m.data(), 255, nullptr, 0));
  const std::string hi = "Hi There";
  EXPECT_EQ(Hex(KeyedBlake2b256(key, reinterpret_cast<const uint8_t*>(hi.data()), hi.size(), nullptr, 0)),
            "d02c63142fd8bcd3fe2d5841ceb976bd76642668bd0805c9bfa324c3e965dcb2");
  key[0] ^= 1;
  EXPECT_NE(Hex(KeyedBlake2b256(key, reinterpret_cast<const uint8_t*>(hi.data()), hi.size(), nullptr, 0)),
            "d02c63142fd8bcd3fe2d5841ceb976bd76642668bd0805c9bfa324c3e965dcb2");
}

TEST(HmacSha256, MatchesRfc4231) {
  const std::string hi = "Hi There";
  EXPECT_EQ(Hex(HmacSha256(std::string(20, '\x0b'), reinterpret_cast<const uint8_t*>(hi.data()), hi.size())),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  const std::string q = "what do ya want for nothing?";
  EXPECT_EQ(Hex(HmacSha256("Jefe", reinterpret_cast<const uint8_t*>(q.data()), q.size())),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  // A key longer than the block is hashed first (RFC 4231 test case 6).
  const std::string big = "Test Using Larger Than Block-Size Key - Hash Key First";
  EXPECT_EQ(Hex(HmacSha256(std::string(131, '\xaa'), reinterpret_cast<const uint8_t*>(big.data()), big.size())),
            "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
}

job_t Job() {
  job_t j{};
  j.run_id = "r";
  j.sender = "coordinator-h-1";
  j.target = "actor-h-2";
  j.suite = "object";
  j.reward_mode = "interval";
  j.job_id = 7;
  j.weight_version = 3;
  return j;
}

std::vector<uint8_t> Encoded(const job_t& j) {
  std::vector<uint8_t> bytes(j.getEncodedSize());
  j.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

const std::string kKey = "a shared secret of at least 32 bytes";

TEST(MessageAuth, SealedMessagesOpenAndAnyChangeOrOtherKeyFails) {
  const MessageAuth auth(kKey), other("another secret of at least 32 bytes!"), off("");
  const std::vector<uint8_t> plain = Encoded(Job());
  std::vector<uint8_t> sealed = plain;
  auth.Seal(&sealed);
  ASSERT_EQ(sealed.size(), plain.size() + kAuthTrailerBytes);
  MessageAuth::Opened o;
  ASSERT_TRUE(auth.Open(sealed.data(), sealed.size(), &o));
  EXPECT_EQ(o.body, plain.size());
  EXPECT_EQ(o.incarnation, auth.incarnation());
  EXPECT_EQ(o.counter, 1u);
  EXPECT_EQ(o.signature, nullptr);
  job_t back{};
  EXPECT_TRUE(SafeDecode(sealed.data(), o.body, &back));
  EXPECT_EQ(back.job_id, 7);
  EXPECT_FALSE(other.Open(sealed.data(), sealed.size(), &o));
  for (size_t at : {size_t{0}, plain.size() / 2, plain.size() + 5, plain.size() + 13, plain.size() + 30, sealed.size() - 1}) {
    std::vector<uint8_t> changed = sealed;
    changed[at] ^= 1;  // the message, the incarnation, the counter, the MAC or the magic
    EXPECT_FALSE(auth.Open(changed.data(), changed.size(), &o)) << at;
  }
  EXPECT_FALSE(auth.Open(plain.data(), plain.size(), &o)) << "unsigned";
  // The MAC, by hand: keyed BLAKE2b-256 under the run key's BLAKE2b-256, over the body and
  // the 16 bytes of incarnation and counter; then the magic of trailer version 2.
  const Digest256 mac_key = Blake2b256(reinterpret_cast<const uint8_t*>(kKey.data()), kKey.size());
  const uint8_t* t = sealed.data() + plain.size();
  const Digest256 by_hand = KeyedBlake2b256(mac_key, plain.data(), plain.size(), t, 16);
  EXPECT_EQ(by_hand, auth.Mac(plain.data(), plain.size(), t, 16));
  EXPECT_TRUE(std::equal(t + 16, t + 48, by_hand.begin()));
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(t + 48), 4), "EVA2");
  // A version-1 trailer (HMAC-SHA256 under the run key, "EVA1"), right as it was, is not
  // opened: a process of an older build is refused, not misread.
  std::vector<uint8_t> v1 = sealed;
  const Digest256 hmac = HmacSha256(kKey, plain.data(), plain.size(), t, 16);
  std::copy(hmac.begin(), hmac.end(), v1.begin() + plain.size() + 16);
  std::copy_n("EVA1", 4, v1.end() - 4);
  EXPECT_FALSE(auth.Open(v1.data(), v1.size(), &o));
  // Every message gets the next counter.
  std::vector<uint8_t> second = plain;
  auth.Seal(&second);
  ASSERT_TRUE(auth.Open(second.data(), second.size(), &o));
  EXPECT_EQ(o.counter, 2u);
  // No key: authentication is off; a sealed message still decodes (an observer).
  ASSERT_TRUE(off.Open(sealed.data(), sealed.size(), &o));
  EXPECT_EQ(o.body, plain.size());
  ASSERT_TRUE(off.Open(plain.data(), plain.size(), &o));
  EXPECT_EQ(o.body, plain.size());
  std::vector<uint8_t> unsealed = plain;
  off.Seal(&unsealed);
  EXPECT_EQ(unsealed, plain);
}

// A role's Ed25519 signature: the holder of the run key alone cannot make one.
TEST(MessageAuth, RoleSignaturesVerifyOnlyWithTheRolesKey) {
  const std::string dir = "/tmp/role_key_test_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  ASSERT_EQ(WriteRoleKeyPair(dir, "learner"), "");
  ASSERT_EQ(WriteRoleKeyPair(dir, "coordinator"), "");
  std::string secret, error;
  ASSERT_TRUE(LoadSigningKey(dir + "/learner.sign.key", &secret, &error)) << error;
  std::array<uint8_t, 32> learner_pub{}, coordinator_pub{};
  ASSERT_TRUE(LoadRolePublicKey(dir + "/learner.sign.pub", &learner_pub, &error)) << error;
  ASSERT_TRUE(LoadRolePublicKey(dir + "/coordinator.sign.pub", &coordinator_pub, &error)) << error;
  MessageAuth learner(kKey), insider(kKey);
  learner.SetSigningKey(secret);
  const std::vector<uint8_t> plain = Encoded(Job());
  std::vector<uint8_t> by_learner = plain, by_insider = plain;
  learner.Seal(&by_learner);
  insider.Seal(&by_insider);
  EXPECT_EQ(by_learner.size(), plain.size() + kSignedTrailerBytes);
  MessageAuth::Opened o;
  ASSERT_TRUE(insider.Open(by_learner.data(), by_learner.size(), &o)) << "the MAC is the run's";
  EXPECT_EQ(o.body, plain.size());
  EXPECT_TRUE(MessageAuth::VerifyRole(by_learner.data(), o, learner_pub.data()));
  EXPECT_FALSE(MessageAuth::VerifyRole(by_learner.data(), o, coordinator_pub.data()));
  ASSERT_TRUE(insider.Open(by_insider.data(), by_insider.size(), &o));
  EXPECT_FALSE(MessageAuth::VerifyRole(by_insider.data(), o, learner_pub.data())) << "no signature at all";
  // The insider copies the learner's trailer onto another body: the MAC still fails... so it
  // recomputes the MAC with the run key; the signature then no longer fits the body.
  std::vector<uint8_t> spliced = Encoded([] { job_t j = Job(); j.weight_version = 99; return j; }());
  const size_t body = spliced.size();
  spliced.insert(spliced.end(), by_learner.end() - kSignedTrailerBytes, by_learner.end());
  EXPECT_FALSE(insider.Open(spliced.data(), spliced.size(), &o));
  const Digest256 mac = insider.Mac(spliced.data(), body, spliced.data() + body, 80);
  std::copy(mac.begin(), mac.end(), spliced.begin() + body + 80);
  ASSERT_TRUE(insider.Open(spliced.data(), spliced.size(), &o));
  EXPECT_FALSE(MessageAuth::VerifyRole(spliced.data(), o, learner_pub.data()));
  chmod((dir + "/learner.sign.key").c_str(), 0644);
  EXPECT_FALSE(LoadSigningKey(dir + "/learner.sign.key", &secret, &error));
  EXPECT_NE(error.find("mode 0600"), std::string::npos) << error;
  std::filesystem::remove_all(dir);
}

TEST(MessageAuth, IncarnationsOfLaterStartsAreLarger) {
  const MessageAuth a(kKey);
  std::this_thread::sleep_for(std::chrono::milliseconds(3));
  const MessageAuth b(kKey);
  EXPECT_LT(a.incarnation(), b.incarnation());
}

TEST(ReplayGuard, FreshOnceReorderedWithinTheWindowStaleIncarnationsDropped) {
  ReplayGuard g(128);
  using V = ReplayGuard::Verdict;
  EXPECT_EQ(g.Check("learner-h-1", 100, 10), V::kFresh);
  EXPECT_EQ(g.Check("learner-h-1", 100, 10), V::kReplay);
  EXPECT_EQ(g.Check("learner-h-1", 100, 12), V::kFresh);
  EXPECT_EQ(g.Check("learner-h-1", 100, 11), V::kFresh) << "reordered, within the window";
  EXPECT_EQ(g.Check("learner-h-1", 100, 11), V::kReplay);
  EXPECT_EQ(g.Check("learner-h-1", 100, 300), V::kFresh);
  EXPECT_EQ(g.Check("learner-h-1", 100, 250), V::kFresh);
  EXPECT_EQ(g.Check("learner-h-1", 100, 250), V::kReplay);
  EXPECT_EQ(g.Check("learner-h-1", 100, 12), V::kReplay) << "older than the window";
  EXPECT_EQ(g.Check("learner-h-1", 100, 172), V::kReplay) << "just outside the window";
  EXPECT_EQ(g.Check("learner-h-1", 100, 173), V::kFresh) << "just inside";
  // A restart: a new, larger incarnation starts its own counter; the old one is stale.
  EXPECT_EQ(g.Check("learner-h-1", 200, 1), V::kFresh);
  EXPECT_EQ(g.Check("learner-h-1", 100, 301), V::kStaleIncarnation);
  // Other senders are independent; an unnamed sender is checked by counter only.
  EXPECT_EQ(g.Check("actor-h-2", 50, 1), V::kFresh);
  EXPECT_EQ(g.Check("", 60, 5), V::kFresh);
  EXPECT_EQ(g.Check("", 60, 5), V::kReplay);
  // Shifts of many words keep the right bits.
  for (uint64_t c = 1000; c <= 1287; c += 7) EXPECT_EQ(g.Check("x", 9, c), V::kFresh) << c;  // top 1287
  for (uint64_t c = 1287; c > 1287 - 128; c -= 7) EXPECT_EQ(g.Check("x", 9, c), V::kReplay) << c;
  EXPECT_EQ(g.Check("x", 9, 1286), V::kFresh) << "never sent, within the window";
  EXPECT_EQ(g.Check("x", 9, 1287 - 128), V::kReplay) << "outside the window";
}

TEST(MessageAuth, KeyFilesMustBePrivateAndLongEnough) {
  const std::string dir = "/tmp/auth_key_test_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string good = dir + "/good.key", open_key = dir + "/open.key", shorty = dir + "/short.key";
  ASSERT_EQ(MessageAuth::WriteNewKey(good), "");
  EXPECT_EQ(MessageAuth::CheckKeyFile(good), "");
  EXPECT_EQ(std::filesystem::status(good).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  EXPECT_NE(MessageAuth::WriteNewKey(good).find("File exists"), std::string::npos) << "never overwrites a key";
  std::ofstream(open_key) << std::string(40, 'k');
  chmod(open_key.c_str(), 0644);
  EXPECT_NE(MessageAuth::CheckKeyFile(open_key).find(open_key + ": readable by group or others (mode 0644)"),
            std::string::npos);
  std::ofstream(shorty) << std::string(31, 'k') << "\n";
  chmod(shorty.c_str(), 0600);
  EXPECT_NE(MessageAuth::CheckKeyFile(shorty).find(shorty + ": holds 31 bytes; a run key needs at least 32"),
            std::string::npos);
  EXPECT_NE(MessageAuth::CheckKeyFile(dir + "/missing.key").find("cannot read it"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(MessageAuth, OnlyLoopbackUrlsMayRunWithoutAKey) {
  EXPECT_FALSE(UrlLeavesHost("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=16777216"));
  EXPECT_FALSE(UrlLeavesHost("udpm://239.255.76.67:7667"));
  EXPECT_FALSE(UrlLeavesHost("memq://"));
  EXPECT_TRUE(UrlLeavesHost("udpm://239.255.76.67:7667?ttl=1"));
  EXPECT_TRUE(UrlLeavesHost("udpm://239.255.76.67:7667?recv_buf_size=8388608&ttl=3"));
  EXPECT_TRUE(UrlLeavesHost("tcpq://10.0.0.1:7700"));
}

}  // namespace
}  // namespace evolve
