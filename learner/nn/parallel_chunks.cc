#include "learner/nn/parallel_chunks.h"

#include <Eigen/Core>

#include <algorithm>
#include <cstdint>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace evolve::nn {

void RunOnThreads(int threads, const std::function<void(int)>& work) {
  const int T = std::max(1, threads);
  std::vector<std::exception_ptr> errors(T);
  auto run = [&](int t) {
    try {
      work(t);
    } catch (...) {
      errors[t] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < T; ++t) pool.emplace_back(run, t);
  run(0);
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

void ParallelChunks(int64_t size, int threads, const std::function<void(int64_t, int64_t)>& piece) {
  if (size <= 0) return;
  const int64_t units = (size + kChunkAlign - 1) / kChunkAlign;  // kChunkAlign-float units
  const int T = static_cast<int>(std::clamp<int64_t>(threads, 1, units));
  RunOnThreads(T, [&](int t) {
    const int64_t begin = std::min(size, units * t / T * kChunkAlign);
    const int64_t end = std::min(size, units * (t + 1) / T * kChunkAlign);
    for (int64_t lo = begin; lo < end; lo += kChunkFloats) piece(lo, std::min(kChunkFloats, end - lo));
  });
}

void CheckVecAligned(const float* data, const char* what) {
  static_assert(kChunkAlign * sizeof(float) % EIGEN_MAX_ALIGN_BYTES == 0, "pieces must start aligned");
  const auto address = reinterpret_cast<std::uintptr_t>(data);
  if (address % EIGEN_MAX_ALIGN_BYTES != 0)
    throw std::logic_error(std::string(what) + " starts at an address that is " + std::to_string(address % EIGEN_MAX_ALIGN_BYTES) +
                           " bytes past a " + std::to_string(EIGEN_MAX_ALIGN_BYTES) + "-byte boundary");
}

}  // namespace evolve::nn
