// SHA-256 and HMAC-SHA256 against their published test vectors (FIPS 180-2 examples,
// RFC 4231), and message signing: a signed message verifies, a changed field, another
// key or a missing MAC does not.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "evolve/job_t.hpp"
#include "lcmtypes/message_auth.h"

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

TEST(MessageAuth, SignedMessagesVerifyAndAnyChangeOrOtherKeyFails) {
  const MessageAuth auth("a shared secret"), other("another secret"), off("");
  job_t j = Job();
  auth.Sign(&j);
  EXPECT_EQ(j.mac_size, 32);
  EXPECT_TRUE(auth.Verify(j));
  EXPECT_FALSE(other.Verify(j));
  job_t changed = j;
  changed.weight_version = 4;
  EXPECT_FALSE(auth.Verify(changed));
  changed = j;
  changed.mac[5] ^= 1;
  EXPECT_FALSE(auth.Verify(changed));
  job_t unsigned_job = Job();
  unsigned_job.mac_size = 0;
  EXPECT_FALSE(auth.Verify(unsigned_job));
  EXPECT_TRUE(off.Verify(unsigned_job));  // no key: authentication is off
  off.Sign(&unsigned_job);
  EXPECT_EQ(unsigned_job.mac_size, 0);
}

}  // namespace
}  // namespace evolve
