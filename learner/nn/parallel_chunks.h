#pragma once
/// @file
/// ParallelChunks: an element-wise pass over a flat float vector, split across threads and,
/// within a thread, into cache-sized pieces (and RunOnThreads, the fork-join under it and
/// under ShardedGradient). Adam's update, the sum of shard gradients and
/// the SFT weight average each read and write several vectors the size of the whole network
/// (3.8 M floats, 15 MB each for the 256-wide policy); done one whole vector after another on
/// one thread they ran serially between the data-parallel shards (Adam 5.5 ms and the average
/// 1.3 ms of a 50 ms SFT step, against 3.6 and 1.0 ms on two threads here). Here each piece [lo, lo + n) starts at a multiple of kChunkAlign floats,
/// so a piece is as aligned as the vector and Eigen evaluates every element of it through
/// the same (packet or scalar) path as a whole-vector expression: an element-wise
/// expression gives the same bits chunked as whole (tests check, bit for bit). Only
/// element-wise work may go through it (no reduction: a norm's order depends on the split).

#include <cstdint>
#include <functional>

namespace evolve::nn {

/// Piece starts are multiples of this many floats (64 bytes: a cache line, and at least
/// EIGEN_MAX_ALIGN_BYTES at every build level here, AVX-512 included).
inline constexpr int64_t kChunkAlign = 16;
/// Floats per piece within a thread (64 KB per vector: a few vectors' pieces stay in L2).
inline constexpr int64_t kChunkFloats = 16384;

/// Calls `work(t)` for t in [0, threads) (values below 1 count as 1), t = 0 on the caller's
/// thread and each other on a thread of its own; returns when all have returned. An
/// exception thrown by a call is rethrown (the lowest t's) after every thread has joined.
void RunOnThreads(int threads, const std::function<void(int t)>& work);

/// Calls `piece(lo, n)` for consecutive pieces covering [0, size), each start a multiple of
/// kChunkAlign and each n at most kChunkFloats; thread t of `threads` (values below 1 count as
/// 1; the caller's thread is thread 0) takes one contiguous range of them. Returns when all
/// are done; an exception thrown by a piece is rethrown after every thread has joined.
void ParallelChunks(int64_t size, int threads, const std::function<void(int64_t lo, int64_t n)>& piece);

/// Throws std::logic_error unless `data` starts where a Vec's own data would
/// (EIGEN_MAX_ALIGN_BYTES): what chunked evaluation with the same bits needs.
void CheckVecAligned(const float* data, const char* what);

}  // namespace evolve::nn
