#include "critic/critic_client.h"

#include <set>
#include <stdexcept>

#include "evolve/critic_request_t.hpp"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/typed_subscription.h"

namespace evolve {

CriticClient::CriticClient(lcm::LCM* lcm, std::string run_id, std::string sender, CriticClientOptions options)
    : lcm_(lcm), run_id_(std::move(run_id)), sender_(std::move(sender)), options_(options) {
  request_channel_ = RunChannel(run_id_, "CRITIC_REQ");
  subscriptions_.push_back(std::make_shared<TypedSubscription<heartbeat_t>>(
      lcm_, RunChannel(run_id_, "HEARTBEAT"), [this](const heartbeat_t& m) { OnHeartbeat(m); },
      &malformed_, RunScope{run_id_, nullptr}));
  subscriptions_.push_back(std::make_shared<TypedSubscription<critic_reply_t>>(
      lcm_, RunChannel(run_id_, "CRITIC_REP"), [this](const critic_reply_t& m) { OnReply(m); },
      &malformed_, RunScope{run_id_, nullptr}));
}

void CriticClient::OnHeartbeat(const heartbeat_t& msg) {
  if (msg.role != "critic") return;
  if (msg.state == "stopping") {
    workers_.erase(msg.sender);
    return;
  }
  workers_[msg.sender] = Clock::now();
}

void CriticClient::OnReply(const critic_reply_t& msg) {
  if (msg.target != sender_) return;
  replies_.emplace(msg.request_id, std::make_pair(static_cast<double>(msg.progress), msg.worker));
}

std::vector<std::string> CriticClient::LiveWorkers() const {
  std::vector<std::string> out;
  const auto now = Clock::now();
  for (const auto& [id, seen] : workers_)
    if (now - seen < std::chrono::duration<double>(options_.liveness_s)) out.push_back(id);
  return out;
}

std::vector<double> CriticClient::Score(const std::vector<Pair>& pairs, int image, const std::string& instruction,
                                        int64_t affinity) {
  const auto wait_until =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.wait_for_workers_s));
  auto check_interrupt = [&] {
    if (interrupt_ && interrupt_()) throw ScoreInterrupted("critic request abandoned: " + interrupt_reason_);
  };
  while (LiveWorkers().empty() && Clock::now() < wait_until) {
    lcm_->handleTimeout(50);
    check_interrupt();
  }
  if (LiveWorkers().empty()) throw std::runtime_error("no critic worker of run " + run_id_ + " is alive");
  const int frame = image * image * 6;
  struct Out {
    int64_t id;
    std::string worker;
    Clock::time_point deadline;
    int attempts;
  };
  std::vector<Out> outstanding(pairs.size());
  std::set<std::string> suspects;  // workers that missed a deadline during this call
  auto send = [&](size_t k) {
    std::vector<std::string> live;
    for (const auto& w : LiveWorkers())
      if (!suspects.count(w)) live.push_back(w);
    if (live.empty()) live = LiveWorkers();
    if (live.empty()) throw std::runtime_error("every critic worker of run " + run_id_ + " went silent");
    critic_request_t m{};
    m.utime = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
    m.run_id = run_id_;
    m.sender = sender_;
    m.request_id = next_id_++;
    m.worker = affinity >= 0 && outstanding[k].attempts == 0 ? live[static_cast<uint64_t>(affinity) % live.size()]
                                                              : live[round_robin_++ % live.size()];
    m.instruction = instruction;
    m.height = m.width = image;
    m.channels = 6;
    m.frame_size = frame;
    m.frame_a.assign(pairs[k].a, pairs[k].a + frame);
    m.frame_b.assign(pairs[k].b, pairs[k].b + frame);
    PublishSigned(lcm_, request_channel_, m);
    outstanding[k].id = m.request_id;
    outstanding[k].worker = m.worker;
    outstanding[k].deadline =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(options_.timeout_ms));
    ++outstanding[k].attempts;
  };
  for (size_t k = 0; k < pairs.size(); ++k) {
    outstanding[k].attempts = 0;
    send(k);
  }
  std::vector<double> values(pairs.size());
  answered_by_.assign(pairs.size(), "");
  size_t answered = 0;
  std::vector<bool> done(pairs.size(), false);
  while (answered < pairs.size()) {
    lcm_->handleTimeout(5);
    check_interrupt();
    for (size_t k = 0; k < pairs.size(); ++k) {
      if (done[k]) continue;
      auto it = replies_.find(outstanding[k].id);
      if (it != replies_.end()) {
        values[k] = it->second.first;
        answered_by_[k] = it->second.second;
        replies_.erase(it);
        done[k] = true;
        ++answered;
      } else if (Clock::now() > outstanding[k].deadline) {
        if (outstanding[k].attempts >= options_.max_attempts) {
          throw std::runtime_error("critic request unanswered after " + std::to_string(options_.max_attempts) + " attempts");
        }
        suspects.insert(outstanding[k].worker);
        ++resends_;
        send(k);
      }
    }
  }
  replies_.clear();  // late duplicates of resent requests
  return values;
}

}  // namespace evolve
