#include "learner/learner_node.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <unistd.h>

#include "evolve/ack_t.hpp"
#include "evolve/rollout_t.hpp"
#include "lcmtypes/lcm_names.h"
#include "lcmtypes/message_auth.h"
#include "lcmtypes/retransmit_queue.h"
#include "lcmtypes/typed_subscription.h"
#include "actor/sim/init_states.h"
#include "learner/grpo_update.h"
#include "learner/nn/atomic_file.h"
#include "learner/nn/checkpoint.h"
#include "learner/rollout_codec.h"
#include "learner/weights_payload.h"

namespace evolve {
namespace {
using Clock = std::chrono::steady_clock;
constexpr size_t kDoneKept = 256;
constexpr size_t kRejectedKept = 256;
}  // namespace

LearnerNode::LearnerNode(lcm::LCM* lcm, const VlaPolicy& policy, nn::Vec params, LearnerNodeOptions options)
    : lcm_(lcm),
      policy_(policy),
      params_(std::move(params)),
      options_(std::move(options)),
      adam_(policy.num_params(), {.lr = options_.lr, .clip_norm = options_.clip_norm, .warmup_steps = options_.lr_warmup_steps}),
      weights_channel_(RunChannel(options_.run_id, "WEIGHTS")),
      status_channel_(RunChannel(options_.run_id, "STATUS")),
      ack_channel_(RunChannel(options_.run_id, "ACK")),
      heartbeat_(lcm, options_.run_id, "learner", options_.sender, options_.heartbeat_period_s),
      resends_(options_.resend_interval_s),
      estop_(std::make_unique<EstopListener>(lcm, options_.run_id, options_.sender, &malformed_, &foreign_)),
      sender_(std::make_unique<PacedSender>(lcm, options_.pace_bytes_per_s)) {
  if (params_.size() != policy.num_params())
    throw std::invalid_argument("learner parameters: " + std::to_string(params_.size()) + " != the policy's " +
                                std::to_string(policy.num_params()));
  if (options_.kl_beta > 0) ref_params_ = params_;  // before Resume replaces params_
  subscriptions_.push_back(std::make_shared<TypedSubscription<chunk_t>>(
      lcm_, RunChannel(options_.run_id, "ROLLOUT"), [this](const chunk_t& m) { OnChunk(m); }, &malformed_, RunScope{options_.run_id, &foreign_}));
  subscriptions_.push_back(std::make_shared<TypedSubscription<resend_t>>(
      lcm_, RunChannel(options_.run_id, "RESEND"), [this](const resend_t& m) { OnResend(m); }, &malformed_, RunScope{options_.run_id, &foreign_}));
  subscriptions_.push_back(std::make_shared<TypedSubscription<stage_t>>(
      lcm_, RunChannel(options_.run_id, "STAGE"), [this](const stage_t& m) { OnStage(m); }, &malformed_, RunScope{options_.run_id, &foreign_}, "coordinator"));
  subscriptions_.push_back(std::make_shared<TypedSubscription<heartbeat_t>>(
      lcm_, RunChannel(options_.run_id, "HEARTBEAT"), [this](const heartbeat_t& m) { OnHeartbeat(m); }, &malformed_, RunScope{options_.run_id, &foreign_}));
  if (!options_.out_dir.empty()) rollout_log_ = std::make_unique<RolloutLog>(options_.out_dir + "/rollouts.jsonl");
}

std::map<std::string, double> LearnerNode::Counters() const {
  std::map<std::string, double> c = {{"updates", double(adam_.steps())},
          {"rollouts_accepted", double(accepted_)},
          {"rollouts_duplicate", double(duplicate_)},
          {"rollouts_stale", double(stale_)},
          {"rollouts_invalid", double(invalid_ + rollouts_.rejected())},
          {"rollouts_refused", double(refused_)},
          {"dropped_foreign_run", double(foreign_)},
          {"dropped_malformed", double(malformed_)},
          {"dropped_unauthenticated", double(MessageAuth::rejected())},
          {"dropped_replay", double(MessageAuth::replays())},
          {"dropped_forged_role", double(MessageAuth::forged_role())},
          {"resends_served", double(resends_.requests())},
          {"rollouts_logged", double(rollout_log_ ? rollout_log_->written() : 0)},
          {"rollout_log_failures", double(rollout_log_ ? rollout_log_->failed() : 0)},
          {"resend_rebroadcasts", double(resends_.rebroadcasts())},
          {"weight_chunks_sent", double(sender_->chunks_sent())},
          {"groups_open", double(groups_.size())}};
  // Steps started while later slots of their iteration were still being rolled out.
  if (PipelinedSync()) c["steps_overlapped"] = double(steps_overlapped_);
  if (options_.gradient_surgery) {  // only then, as the trust region's
    c["surgery_pairs"] = surgery_.pairs;
    c["surgery_conflicts"] = surgery_.conflicts;
    c["surgery_cos_mean"] = surgery_.pairs ? surgery_.cos_sum / surgery_.pairs : 0.0;
    c["surgery_abs_cos_mean"] = surgery_.pairs ? surgery_.abs_cos_sum / surgery_.pairs : 0.0;
  }
  if (options_.trust_region_kl > 0) {  // only then: every other run's counters stay as they were
    c["trust_region_steps"] = trust_.steps;
    c["trust_region_backtracked"] = trust_.backtracked;
    c["trust_region_undone"] = trust_.undone;
    c["trust_region_kl_max"] = trust_.kl_max;
    c["trust_region_step_kl_mean"] = trust_.steps ? trust_.step_kl_sum / trust_.steps : 0.0;
    c["trust_region_step_kl_max"] = trust_.step_kl_max;
  }
  times_.AddCounters(&c);
  if (anchor_) {  // the anchor's steps, and its mean loss over them (0 before the first)
    const int64_t n = anchor_->calls();
    c["demo_anchor_steps"] = static_cast<double>(n);
    c["demo_anchor_loss"] = n ? anchor_->loss_sum() / n : 0.0;
  }
  return c;
}

void LearnerNode::OnChunk(const chunk_t& m) {
  if (m.kind != "rollout") return;
  std::vector<uint8_t> bytes;
  if (rollouts_.Add(m, &bytes) != ChunkAssembler::Result::kComplete) return;
  AcceptRollout(bytes, m.sender, m.seq);
}

void LearnerNode::AcceptRollout(const std::vector<uint8_t>& bytes, const std::string& sender, int64_t seq) {
  auto t = times_.Measure("receive");
  // Acknowledged whatever it holds: the sender stops resending.
  PublishAck(lcm_, ack_channel_, options_.run_id, options_.sender, sender, seq);
  rollout_t m{};
  if (!SafeDecode(bytes.data(), bytes.size(), &m) || m.run_id != options_.run_id ||
      m.sender != sender) {
    ++invalid_;
    return;
  }
  if (accepted_jobs_.Contains(m.job_id)) {
    ++duplicate_;
    return;
  }
  // A rollout that cannot be used is listed as rejected: the coordinator issues its job again.
  auto reject = [&](long* counter, const std::string& why) {
    ++*counter;
    std::fprintf(stderr, "%s: rollout of job %lld from %s rejected: %s\n", options_.sender.c_str(),
                 static_cast<long long>(m.job_id), sender.c_str(), why.c_str());
    rejected_.push_back(m.job_id);
    if (rejected_.size() > kRejectedKept) rejected_.pop_front();
    PublishStatus();
  };
  if (m.reward_mode != options_.reward_mode) {
    reject(&refused_, "reward mode '" + m.reward_mode + "', the run's is '" + options_.reward_mode + "'");
    return;
  }
  if (m.init_seed < static_cast<int64_t>(SeedRangeBase(SeedUse::kTtt)) || m.init_seed >= static_cast<int64_t>(SeedRangeBase(SeedUse::kTtt) + kSeedRangeSize)) {
    reject(&refused_, "init seed " + std::to_string(m.init_seed) + " outside the test-time range [" +
                          std::to_string(SeedRangeBase(SeedUse::kTtt)) + ", " + std::to_string(SeedRangeBase(SeedUse::kTtt) + kSeedRangeSize) + ")");
    return;
  }
  if (m.weight_version > version_ || m.weight_version < version_ - options_.max_staleness) {
    reject(&stale_, "weight version " + std::to_string(m.weight_version) + " against the learner's " +
                        std::to_string(version_) + " (max staleness " + std::to_string(options_.max_staleness) + ")");
    return;
  }
  if (options_.synchronous && (m.iteration != sync_iteration_ || m.weight_version != version_)) {
    reject(&stale_, "iteration " + std::to_string(m.iteration) + " at weight version " + std::to_string(m.weight_version) +
                        " in a synchronous run gathering iteration " + std::to_string(sync_iteration_) + " at version " +
                        std::to_string(version_));
    return;
  }
  if (options_.synchronous && (std::find(options_.slot_tasks.begin(), options_.slot_tasks.end(), m.task) == options_.slot_tasks.end() ||
                               m.attempt < 0 || m.attempt > options_.refills || sync_resolved_.count(m.task))) {
    reject(&invalid_, "task " + std::to_string(m.task) + " attempt " + std::to_string(m.attempt) +
                          ": not an open slot of this iteration");
    return;
  }
  if (m.group_size < 2 || m.group_size > 64 || m.member < 0 || m.member >= m.group_size) {
    reject(&invalid_, "member " + std::to_string(m.member) + " of a group of " + std::to_string(m.group_size));
    return;
  }
  Group& g = groups_[m.group_id];
  if (g.size == 0) {
    g.size = m.group_size;
    g.temperature = m.temperature;
    g.iteration = m.iteration;
    g.task = m.task;
    g.attempt = m.attempt;
  }
  if (g.size != m.group_size || g.temperature != m.temperature || g.members.count(m.member) ||
      g.iteration != m.iteration || g.task != m.task || g.attempt != m.attempt ||
      !(m.temperature > 0 && m.temperature <= 10)) {
    reject(&invalid_, "group size, temperature or member disagrees with the group's");
    if (g.members.empty()) groups_.erase(m.group_id);
    return;
  }
  Member member;
  std::string error;
  if (!DecodeRolloutChunks(m, policy_.config().image, &member.rollout, &error)) {
    reject(&invalid_, error);
    if (g.members.empty()) groups_.erase(m.group_id);
    return;
  }
  member.job_id = m.job_id;
  member.reward = m.reward;
  member.critic_calls = m.critic_calls;
  accepted_jobs_.Insert(m.job_id);
  accepted_order_.push_back(m.job_id);
  if (rollout_log_) {
    RolloutLogEntry e;
    e.job_id = m.job_id;
    e.group_id = m.group_id;
    e.member = m.member;
    e.suite = m.suite;
    e.task = m.task;
    e.init_seed = m.init_seed;
    e.weight_version = m.weight_version;
    e.learner_version = version_;
    e.temperature = m.temperature;
    e.reward = m.reward;
    e.reward_mode = m.reward_mode;
    e.critic_calls = m.critic_calls;
    e.steps = m.steps;
    e.unstable = m.unstable;
    e.clamped_actions = m.clamped_actions;
    e.unsafe = m.unsafe;
    e.action_tokens.assign(m.action_tokens.begin(), m.action_tokens.end());
    rollout_log_->Append(e);
  }
  ++accepted_;
  g.members.emplace(m.member, std::move(member));
  if (static_cast<int>(g.members.size()) == g.size) ready_.push_back(m.group_id);
  PublishStatus();
}

bool LearnerNode::NextReadyGroup(int64_t* id, int* task, int* attempt) {
  *id = ready_.front();
  ready_.pop_front();
  Group& g = groups_.at(*id);
  *task = g.task;
  *attempt = g.attempt;
  std::vector<double> rewards;
  double sum = 0;
  int calls = 0;
  for (const auto& [i, m] : g.members) {
    rewards.push_back(m.reward);
    sum += m.reward;
    calls += m.critic_calls;
  }
  const auto adv = GroupAdvantages(rewards, {.std_floor = options_.advantage_std_floor,
                                             .positive_only = options_.advantage_positive_only});
  if (adv) {
    g.advantages = *adv;
    return true;
  }
  // Dynamic sampling: nothing to learn from, reported dropped (the coordinator refills).
  done_.push_back({*id, false, sum, static_cast<int>(rewards.size()), calls, version_, g.iteration, NowMicros()});
  if (done_.size() > kDoneKept) done_.pop_front();
  groups_.erase(*id);
  return false;
}

void LearnerNode::StartUpdateIfReady() {
  if (options_.synchronous) {
    StartSynchronousUpdate();
    return;
  }
  int64_t id;
  int task, attempt;
  while (!update_.valid() && !ready_.empty()) {
    if (NextReadyGroup(&id, &task, &attempt))
      LaunchUpdate({id});
    else
      PublishStatus();
  }
}

void LearnerNode::StartSynchronousUpdate() {
  int64_t id;
  int task, attempt;
  while (!ready_.empty()) {
    if (NextReadyGroup(&id, &task, &attempt)) {
      sync_resolved_[task] = id;  // held for the iteration's update
      continue;
    }
    // Dropped: at the last refill that resolves the slot, which the checkpoint remembers
    // (a restarted learner must not wait for it) before the coordinator hears of it.
    if (attempt >= options_.refills) sync_resolved_[task] = -1;
    WriteState();  // small: the weights did not change
    PublishStatus();
  }
  if (update_.valid()) return;
  std::vector<int64_t> used;
  if (PipelinedSync()) {
    // The resolved prefix of the slots, in slot order, from where the last update ended: the
    // steps are the ones the whole iteration's update would take, in the same order.
    for (; sync_next_ < options_.slot_tasks.size(); ++sync_next_) {
      const auto it = sync_resolved_.find(options_.slot_tasks[sync_next_]);
      if (it == sync_resolved_.end()) break;
      if (it->second >= 0) used.push_back(it->second);
    }
    if (!used.empty()) {
      if (sync_next_ < options_.slot_tasks.size()) steps_overlapped_ += static_cast<long>(used.size());
      LaunchUpdate(used);
      return;
    }
    if (sync_next_ < options_.slot_tasks.size()) return;
    if (!sync_steps_.empty()) {  // the last slot resolved by a drop after the last step
      CommitSteps(std::move(sync_steps_));
      return;
    }
  } else {
    for (int t : options_.slot_tasks)
      if (!sync_resolved_.count(t)) return;
    for (int t : options_.slot_tasks)
      if (sync_resolved_.at(t) >= 0) used.push_back(sync_resolved_.at(t));
  }
  if (used.empty()) {  // every slot dropped: nothing to learn this iteration
    ++sync_iteration_;
    sync_resolved_.clear();
    sync_next_ = 0;
    WriteState();
    KeepIterationWeights();
    PublishStatus();
    return;
  }
  LaunchUpdate(used);
}

void LearnerNode::LaunchUpdate(std::vector<int64_t> ids) {
  // One Adam step (or `epochs`) per groups_per_step groups (0: all of them), in the order
  // given, on the worker thread; a step's loss is the mean over its groups' tokens.
  const size_t per = options_.groups_per_step > 0 ? static_cast<size_t>(options_.groups_per_step) : ids.size();
  std::vector<std::pair<std::vector<GroupMember>, float>> batches;
  updating_steps_.clear();
  for (size_t i = 0; i < ids.size(); ++i) {
    const Group& g = groups_.at(ids[i]);
    if (i % per == 0 || g.temperature != batches.back().second) {
      batches.emplace_back(std::vector<GroupMember>(), g.temperature);
      updating_steps_.emplace_back();
    }
    size_t k = 0;
    for (const auto& [j, m] : g.members)
      batches.back().first.push_back({&m.rollout, g.advantages[k++], static_cast<int>(i)});
    updating_steps_.back().push_back(ids[i]);
  }
  update_ = std::async(std::launch::async, [this, batches] {
    const auto start = TimeShares::Clock::now();
    update_trust_ = {};
    update_surgery_ = {};
    for (const auto& [members, temperature] : batches) {
      // The trust region's rollouts: every group of this update sampled at this temperature.
      std::vector<GroupMember> guard;
      for (const auto& [other, t] : batches)
        if (t == temperature) guard.insert(guard.end(), other.begin(), other.end());
      // GrpoUpdate adds to the stats it is given: update_trust_ sums this update's steps.
      GrpoUpdate(policy_, &params_, &adam_, members, temperature, options_.epochs, &ws_, {.kl_beta = options_.kl_beta,
                  .frozen_params = options_.freeze_encoder ? policy_.encoder_params() : 0,
                  .max_kl = options_.trust_region_kl,
                  .threads = options_.update_threads,
                  .gradient_surgery = options_.gradient_surgery},
                 ref_params_.data(), &guard, &update_trust_, anchor_.get(), &update_surgery_);
    }
    update_seconds_ = std::chrono::duration<double>(TimeShares::Clock::now() - start).count();
  });
}

void LearnerNode::FinishUpdate() {
  if (!update_.valid() || update_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
  update_.get();  // rethrows a failure of the update
  times_.Add("update", update_seconds_);
  trust_.Add(update_trust_);
  surgery_.Add(update_surgery_);
  if (options_.trust_region_kl > 0 && (update_trust_.backtracked || update_trust_.undone))
    std::fprintf(stderr, "%s: trust region: %d of %d steps halved back, %d undone (largest KL %.4g, bound %.4g)\n",
                 options_.sender.c_str(), update_trust_.backtracked, update_trust_.steps, update_trust_.undone,
                 update_trust_.kl_max, options_.trust_region_kl);
  std::vector<std::vector<int64_t>> steps = std::move(updating_steps_);
  updating_steps_.clear();
  if (PipelinedSync()) {
    // The iteration's weights are published once, after its last slot: until then the
    // steps applied so far stay unannounced (the version, the checkpoint and the broadcast
    // are those of the iteration's start).
    sync_steps_.insert(sync_steps_.end(), steps.begin(), steps.end());
    if (sync_next_ < options_.slot_tasks.size()) return;
    steps = std::move(sync_steps_);
  }
  CommitSteps(std::move(steps));
}

void LearnerNode::CommitSteps(std::vector<std::vector<int64_t>> steps) {
  for (const std::vector<int64_t>& step : steps) {
    ++version_;
    for (int64_t id : step) {
      Group& g = groups_.at(id);
      double sum = 0;
      int calls = 0;
      for (const auto& [i, m] : g.members) {
        sum += m.reward;
        calls += m.critic_calls;
      }
      done_.push_back({id, true, sum, static_cast<int>(g.members.size()), calls, version_, g.iteration, NowMicros()});
      if (done_.size() > kDoneKept) done_.pop_front();
      groups_.erase(id);
    }
  }
  sync_steps_.clear();
  if (options_.synchronous) {
    ++sync_iteration_;
    sync_resolved_.clear();
    sync_next_ = 0;
  }
  WriteCheckpoint();  // before anyone sees the version: a restart resumes exactly here
  if (options_.synchronous) KeepIterationWeights();
  Broadcast();
  PublishStatus();
}

void LearnerNode::Broadcast() {
  auto t = times_.Measure("broadcast");
  const std::vector<uint8_t> bytes = EncodeWeights(policy_.architecture(), params_);
  weight_chunks_ = std::make_shared<const std::vector<chunk_t>>(
      SplitIntoChunks({options_.run_id, options_.sender, next_seq_++, "weights", version_}, bytes, options_.chunk_bytes));
  checksum_ = weight_chunks_->front().checksum;
  resends_.NewVersion(version_, static_cast<int>(weight_chunks_->size()), Clock::now());
  sender_->Enqueue(weights_channel_, weight_chunks_);  // paced on the sender thread, never here
}

void LearnerNode::OnResend(const resend_t& m) {
  if (m.target != options_.sender || m.kind != "weights" || !weight_chunks_) return;
  // Coalesced: answered with every other request of the interval (ServeResends). Only the
  // newest version is kept: an actor asking for an older one gets the newest whole.
  resends_.Request(m.object_id, m.missing, Clock::now());
}

void LearnerNode::ServeResends() {
  std::vector<int> indices;
  if (weight_chunks_ && resends_.Due(Clock::now(), &indices)) sender_->Enqueue(weights_channel_, weight_chunks_, indices);
}

void LearnerNode::OnStage(const stage_t& m) {
  if (m.done) run_done_ = true;
}

void LearnerNode::OnHeartbeat(const heartbeat_t& m) {
  if (m.role != "actor") return;
  if (m.state == "stopping") {
    actor_seen_.erase(m.sender);
    return;
  }
  actor_versions_[m.sender] = m.weight_version;
  actor_seen_[m.sender] = Clock::now();
}

void LearnerNode::PublishStatus() {
  learner_status_t s{};
  s.utime = NowMicros();
  s.run_id = options_.run_id;
  s.sender = options_.sender;
  s.weight_version = version_;
  s.weight_checksum = checksum_;
  s.weight_chunks = weight_chunks_ ? static_cast<int32_t>(weight_chunks_->size()) : 0;
  s.updates = adam_.steps();
  s.rollouts_accepted = accepted_;
  s.rollouts_duplicate = duplicate_;
  s.rollouts_stale = stale_;
  s.rollouts_invalid = invalid_ + rollouts_.rejected();
  for (const auto& [id, g] : groups_)
    for (const auto& [i, m] : g.members) s.open_jobs.push_back(m.job_id);
  s.num_open = static_cast<int32_t>(s.open_jobs.size());
  for (const FinishedGroup& d : done_) AppendFinished(&s, d);
  s.rejected_jobs.assign(rejected_.begin(), rejected_.end());
  s.num_rejected = static_cast<int32_t>(s.rejected_jobs.size());
  PublishSigned(lcm_, status_channel_, s);
  last_status_ = Clock::now();
}

nlohmann::json LearnerNode::StateJson() const {
  nlohmann::json done = nlohmann::json::array();
  for (const FinishedGroup& d : done_)
    done.push_back({d.group, d.used, d.reward_sum, d.rollouts, d.critic_calls, d.version, d.iteration, d.utime});
  // Jobs of groups still open are left out: their rollouts die with this process, and a
  // restarted learner must take them again.
  std::set<int64_t> open;
  for (const auto& [id, g] : groups_)
    for (const auto& [i, m] : g.members) open.insert(m.job_id);
  std::vector<int64_t> accepted;
  for (int64_t id : accepted_order_)
    if (!open.count(id)) accepted.push_back(id);
  // Synchronous runs: slots this iteration resolved by a drop at the last refill (the held
  // used groups are open, so their jobs run again after a restart).
  std::vector<int> dropped;
  for (const auto& [task, group] : sync_resolved_)
    if (group < 0) dropped.push_back(task);
  return {{"done", done}, {"accepted_jobs", accepted}, {"rollouts_accepted", static_cast<long>(accepted.size())},
          {"sync_iteration", sync_iteration_}, {"sync_dropped", dropped}};
}

void LearnerNode::WriteState() {
  if (options_.out_dir.empty()) return;
  auto t = times_.Measure("checkpoint");
  const nlohmann::json j = {{"run_id", options_.run_id}, {"weight_version", version_}, {"learner_state", StateJson()}};
  std::string error;
  if (!nn::AtomicWriteFile(options_.out_dir + "/learner_state.json", j.dump() + "\n", &error))
    std::fprintf(stderr, "%s: learner state not written: %s\n", options_.sender.c_str(), error.c_str());
}

void LearnerNode::WriteCheckpoint() {
  if (options_.out_dir.empty()) return;
  if (!sync_steps_.empty()) {  // the weights are part way through an iteration: keep its start
    std::fprintf(stderr, "%s: checkpoint not written: %zu steps of iteration %d applied, the iteration unfinished\n",
                 options_.sender.c_str(), sync_steps_.size(), sync_iteration_);
    return;
  }
  {
    auto t = times_.Measure("checkpoint");
    nlohmann::json meta = {{"kind", "policy"},
                           {"run_id", options_.run_id},
                           {"weight_version", version_},
                           {"updates", adam_.steps()},
                           {"learner_state", StateJson()}};
    std::string error;
    // One file, written to a temporary name and renamed: a reader (or a restarted learner)
    // never sees half of it, nor weights without the state that produced them.
    if (!nn::SaveCheckpoint(options_.out_dir + "/policy_latest.ckpt",
                            {policy_.architecture(), params_, {adam_.State()}, meta.dump()}, &error))
      std::fprintf(stderr, "%s: checkpoint not written: %s\n", options_.sender.c_str(), error.c_str());
  }
  WriteState();  // the same state: an older learner_state.json must not outlive these weights
}

void LearnerNode::KeepIterationWeights() {
  const int every = options_.checkpoint_every;
  if (options_.out_dir.empty() || every <= 0 || sync_iteration_ % every != 0) return;
  auto t = times_.Measure("checkpoint");
  const nlohmann::json meta = {{"kind", "policy"}, {"run_id", options_.run_id}, {"weight_version", version_},
                               {"ttt_iterations", sync_iteration_}};
  const std::string path = options_.out_dir + "/" + nn::IterationCheckpointName(sync_iteration_);
  std::string error;
  if (!nn::SaveCheckpoint(path, {policy_.architecture(), params_, {}, meta.dump()}, &error))
    std::fprintf(stderr, "%s: %s not written: %s\n", options_.sender.c_str(), path.c_str(), error.c_str());
}

bool LearnerNode::Resume(std::string* error) {
  const std::string path = options_.out_dir + "/policy_latest.ckpt";
  nn::Checkpoint ckpt;
  if (options_.out_dir.empty() || !nn::LoadCheckpoint(path, policy_.architecture(), &ckpt, error)) return false;
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(ckpt.metadata);
  } catch (const nlohmann::json::exception& e) {
    *error = path + ": metadata is not JSON";
    return false;
  }
  if (!meta.contains("learner_state") || ckpt.extra.size() != 1 || ckpt.params.size() != params_.size()) {
    *error = path + ": not a learner checkpoint (no learner state or optimizer state)";
    return false;
  }
  if (meta.contains("run_id") && meta["run_id"].get<std::string>() != options_.run_id) {
    *error = path + " belongs to run '" + meta["run_id"].get<std::string>() + "', not to this run '" + options_.run_id + "'";
    return false;
  }
  params_ = ckpt.params;
  adam_.SetState(ckpt.extra[0]);
  version_ = meta["weight_version"].get<int64_t>();
  // Between updates the state moves on without new weights (groups dropped, slots
  // resolved): learner_state.json holds the newest state for these weights.
  nlohmann::json side;
  {
    std::ifstream f(options_.out_dir + "/learner_state.json");
    std::stringstream text;
    text << f.rdbuf();
    side = nlohmann::json::parse(text.str(), nullptr, false);
  }
  const bool fresh = side.is_object() && side.value("run_id", "") == options_.run_id &&
                     side.value("weight_version", int64_t{-1}) == version_ && side.contains("learner_state");
  const auto& st = fresh ? side["learner_state"] : meta["learner_state"];
  done_.clear();
  // A checkpoint written before groups kept their iteration and finish time: -1 and 0.
  for (const auto& d : st["done"])
    done_.push_back({d[0].get<int64_t>(), d[1].get<bool>(), d[2].get<double>(), d[3].get<int>(), d[4].get<int>(),
                     d[5].get<int64_t>(), d.size() > 7 ? d[6].get<int>() : -1,
                     d.size() > 7 ? d[7].get<int64_t>() : int64_t{0}});
  accepted_order_ = st["accepted_jobs"].get<std::vector<int64_t>>();
  for (int64_t id : accepted_order_) accepted_jobs_.Insert(id);
  accepted_ = st["rollouts_accepted"].get<long>();
  sync_iteration_ = st.value("sync_iteration", 0);
  sync_resolved_.clear();
  for (int task : st.value("sync_dropped", std::vector<int>())) sync_resolved_[task] = -1;
  // Cut off between the iteration's checkpoint and its kept copy: these are its weights.
  if (options_.synchronous && sync_iteration_ > 0 &&
      access((options_.out_dir + "/" + nn::IterationCheckpointName(sync_iteration_)).c_str(), F_OK) != 0)
    KeepIterationWeights();
  return true;
}

bool LearnerNode::Run(const std::function<bool()>& stop) {
  Broadcast();  // the actors' starting weights (version 0, or the resumed one)
  PublishStatus();
  auto service = [&](int timeout_ms) {
    lcm_->handleTimeout(timeout_ms);
    ServeResends();
    FinishUpdate();
    if (!estop_->stopped()) StartUpdateIfReady();
    if (std::chrono::duration<double>(Clock::now() - last_status_).count() >= options_.status_period_s) PublishStatus();
    heartbeat_.Maybe(estop_->stopped() ? "paused" : update_.valid() ? "busy" : "idle", version_,
                     update_.valid() ? 1.0f : 0.0f, Counters());
  };
  while (!stop() && !run_done_) service(10);
  if (update_.valid()) update_.wait();
  FinishUpdate();
  if (!run_done_) return false;
  WriteCheckpoint();
  // Serve the final weights until every live actor holds them.
  const auto start = Clock::now();
  while (!stop() && std::chrono::duration<double>(Clock::now() - start).count() < options_.finish_timeout_s) {
    bool all = true;
    for (const auto& [a, seen] : actor_seen_)
      if (std::chrono::duration<double>(Clock::now() - seen).count() < 3.0 && actor_versions_[a] < version_) all = false;
    if (all && std::chrono::duration<double>(Clock::now() - start).count() > 0.5) break;
    service(10);
  }
  heartbeat_.Maybe("stopping", version_, 0.0f, Counters(), true);
  return true;
}

}  // namespace evolve
