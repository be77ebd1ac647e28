#include "lcmtypes/paced_sender.h"

#include "lcmtypes/chunking.h"

namespace evolve {

PacedSender::PacedSender(lcm::LCM* lcm, double bytes_per_s)
    : lcm_(lcm), bytes_per_s_(bytes_per_s), thread_([this] { Loop(); }) {}

PacedSender::~PacedSender() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void PacedSender::Enqueue(const std::string& channel, std::shared_ptr<const std::vector<chunk_t>> chunks,
                          std::vector<int> indices) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    jobs_.push_back({channel, std::move(chunks), std::move(indices)});
  }
  cv_.notify_one();
}

long PacedSender::chunks_sent() const {
  std::lock_guard<std::mutex> lock(mu_);
  return sent_;
}

void PacedSender::Flush() {
  std::unique_lock<std::mutex> lock(mu_);
  idle_cv_.wait(lock, [&] { return jobs_.empty() && !busy_; });
}

void PacedSender::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [&] { return stop_ || !jobs_.empty(); });
    if (jobs_.empty()) break;  // stop_ with nothing left
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    busy_ = true;
    lock.unlock();
    PublishChunks(lcm_, job.channel, *job.chunks, job.indices, bytes_per_s_);
    long n = 0;
    if (job.indices.empty()) n = static_cast<long>(job.chunks->size());
    for (int i : job.indices) n += i >= 0 && i < static_cast<int>(job.chunks->size());
    lock.lock();
    sent_ += n;
    busy_ = false;
    if (jobs_.empty()) idle_cv_.notify_all();
  }
  idle_cv_.notify_all();
}

}  // namespace evolve
