// AtomicWriteFile and the checkpoints written through it: a full disk makes the write fail
// with a clear message and leaves the previous file intact and loadable. The full disk is a
// small tmpfs mounted inside a mount namespace of the test's own (unshare), so nothing
// outside the test sees it.
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "learner/nn/atomic_file.h"
#include "learner/nn/checkpoint.h"

namespace evolve::nn {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// The names in `dir`, sorted: what a write left behind.
std::vector<std::string> Names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AtomicWriteFile, ReplacesTheFileAndLeavesNoPartial) {
  const fs::path dir = fs::temp_directory_path() / ("atomic_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "state.json").string();
  std::string error;
  ASSERT_TRUE(AtomicWriteFile(path, "one\n", &error)) << error;
  ASSERT_TRUE(AtomicWriteFile(path, "two\n", &error)) << error;
  EXPECT_EQ(ReadAll(path), "two\n");
  EXPECT_EQ(Names(dir), std::vector<std::string>{"state.json"}) << "no partial file is left";
  EXPECT_FALSE(AtomicWriteFile((dir / "no" / "such" / "folder").string(), "x", &error));
  EXPECT_NE(error.find("cannot create"), std::string::npos) << error;
  EXPECT_NE(error.find("No such file or directory"), std::string::npos) << error;
  fs::remove_all(dir);
}

// Several processes, each with two threads, rewrite one file at once (as the Slurm jobs of
// one experiment rewrite its manifest). With one shared temporary name the writers
// truncated and renamed each other's partial files: a rename failed ("No such file") or a
// reader saw a torn file. Every write must succeed and the file always be one whole write.
TEST(AtomicWriteFile, ConcurrentWritersOfOnePathEachLandAWholeFile) {
  const fs::path dir = fs::temp_directory_path() / ("atomic_many_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "manifest.json").string();
  constexpr int kProcesses = 4, kThreads = 2, kWrites = 150;
  // Each write is one writer's letter repeated 64 KiB times, so a torn file shows as mixed letters.
  auto body = [](int writer) { return std::string(1 << 16, static_cast<char>('a' + writer)); };
  std::vector<pid_t> children;
  for (int p = 0; p < kProcesses; ++p) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      int failures = 0;
      std::vector<std::thread> threads;
      for (int t = 0; t < kThreads; ++t)
        threads.emplace_back([&, t] {
          std::string error;
          for (int i = 0; i < kWrites; ++i)
            if (!AtomicWriteFile(path, body(p * kThreads + t), &error)) {
              std::fprintf(stderr, "writer %d: %s\n", p * kThreads + t, error.c_str());
              ++failures;  // counted under no lock: any nonzero value fails the child
            }
        });
      for (auto& th : threads) th.join();
      _exit(failures == 0 ? 0 : 1);
    }
    children.push_back(pid);
  }
  int torn = 0, reads = 0;
  for (int i = 0; i < 300; ++i) {  // read while they write
    const std::string got = ReadAll(path);
    if (got.empty()) continue;  // not written yet
    ++reads;
    if (got.size() != (1u << 16) || got.find_first_not_of(got[0]) != std::string::npos) ++torn;
  }
  for (const pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "a write failed: see the messages above";
  }
  EXPECT_EQ(torn, 0) << "of " << reads << " reads";
  const std::string last = ReadAll(path);
  ASSERT_EQ(last.size(), 1u << 16);
  EXPECT_EQ(last.find_first_not_of(last[0]), std::string::npos);
  EXPECT_EQ(Names(dir), std::vector<std::string>{"manifest.json"}) << "no partial file is left";
  fs::remove_all(dir);
}

// In a child process: a new mount namespace, a 256 KiB tmpfs, a small checkpoint written,
// then a 4 MB one that cannot fit. Exit code 0 when everything held; messages on stderr.
int FullDiskChild(const std::string& dir) {
  if (unshare(CLONE_NEWNS) != 0) return 10;
  if (mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) return 11;
  if (mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=256k") != 0) return 12;
  const std::string path = dir + "/policy_latest.ckpt";
  Checkpoint small{"test/v1 n=1000", Vec::Constant(1000, 0.25f), {}, "{\"version\": 1}"};
  std::string error;
  if (!SaveCheckpoint(path, small, &error)) {
    std::fprintf(stderr, "small checkpoint: %s\n", error.c_str());
    return 13;
  }
  Checkpoint big{"test/v1 n=1000000", Vec::Constant(1000000, 0.5f), {}, "{\"version\": 2}"};
  if (SaveCheckpoint(path, big, &error)) return 14;  // 4 MB cannot fit in 256 KiB
  std::fprintf(stderr, "%s\n", error.c_str());
  if (error.find("No space left on device") == std::string::npos || error.find(path + ".partial") == std::string::npos)
    return 15;
  if (Names(dir) != std::vector<std::string>{"policy_latest.ckpt"}) return 16;
  Checkpoint back;
  if (!LoadCheckpoint(path, "test/v1 n=1000", &back, &error)) {
    std::fprintf(stderr, "previous checkpoint: %s\n", error.c_str());
    return 17;
  }
  if (back.params.size() != 1000 || back.params[999] != 0.25f || back.metadata != small.metadata) return 18;
  return 0;
}

TEST(AtomicWriteFile, AFullDiskFailsClearlyAndKeepsThePreviousCheckpointLoadable) {
  if (geteuid() != 0 || std::system("command -v unshare > /dev/null") != 0)
    GTEST_SKIP() << "needs root to mount a tmpfs in a mount namespace of its own";
  const fs::path dir = fs::temp_directory_path() / ("fulldisk_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) _exit(FullDiskChild(dir.string()));
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "see the child's message above (10-12: namespace or mount, 13-18: the write)";
  EXPECT_TRUE(fs::is_empty(dir)) << "the tmpfs lived only in the child's namespace";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace evolve::nn
