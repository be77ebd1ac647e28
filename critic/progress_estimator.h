#pragma once
/// @file
/// Accumulative progress estimation (DESIGN.md section 5.3, the paper's Algorithm 1) and
/// its baselines, as a pure library: no LCM, no MuJoCo, no critic model. A
/// ProgressEstimator follows one rollout. At every check step it names the frame pairs the
/// critic must score (as step indices, 0 = the first observation); the caller obtains the
/// critic's answers (c in [-100, 100]) however it likes — a local model, a batched LCM
/// worker pool — and feeds them back; the estimator updates its estimate, counts the calls
/// and says whether the rollout is finished. One rollout, one thread.
///
/// Strategies:
///  - kInterval: c = Critic(latest milestone, o_t); v_tent = clamp(v + (100 - v) c / 100);
///    milestones every delta_milestone steps commit v = v_tent; every check may stop when
///    v_tent / 100 > tau (then v = v_tent). R = v / 100.
///  - kIntervalPaperLiteral: the same, but only the committed v decides termination, so a
///    rollout can only stop at a milestone (the strict reading of the pseudo-code).
///  - kVanilla: progress = clip(Critic(o_0, o_t) / 100, 0, 1) at every check (the 2-frame
///    baseline). R = the last value.
///  - kUniformK: k frames uniformly spaced over [0, t] (the last is o_t); the k - 1
///    consecutive pairs are accumulated with the same formula. k - 1 calls per check.
///  - kBinary: kInterval's tracking; R = 1 if the estimate passed tau, else 0.
///  - kIntervalStartCheck: kInterval, with a second judgement of "done" (issue 16 §3): at a
///    check after one whose estimate passed tau, the critic is also asked about the pair
///    (o_0, o_t), the whole way from the start in one look, and the rollout ends as done
///    only when the accumulated estimate still passes tau and that answer does too. When
///    the look does not pass, it is believed: the estimate (committed and latest) becomes
///    its answer, and accumulation goes on from a milestone there. The accumulated
///    estimate can creep up past tau on small steps of false progress; the direct look does
///    not accumulate. One extra call per candidate finish; a finish takes at least two
///    checks (done_checks counts as for kInterval, at least 2). The look's threshold is tau,
///    or look_tau ("interval-start-check-80": 0.80).

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace evolve {

enum class ProgressStrategy { kInterval, kIntervalPaperLiteral, kVanilla, kUniformK, kBinary, kIntervalStartCheck };

/// "interval", "interval-paper-literal", "vanilla", "uniform-4" (any k >= 2), "binary",
/// "interval-start-check", "interval-start-check-80" (the look's threshold in percent).
/// Throws std::invalid_argument listing the accepted names.
struct ProgressOptions {
  ProgressStrategy strategy = ProgressStrategy::kInterval;
  int delta_check = 16;
  int delta_milestone = 64;
  double tau = 0.95;
  int k = 4;  ///< frames per check for kUniformK
  /// kUniformK picks frames on multiples of this stride (steps at which frames exist: a
  /// policy acting in 8-step chunks renders every 8th step).
  int frame_stride = 1;
  /// The estimate must pass tau on this many consecutive checks before the rollout ends as
  /// done (1: the first check that passes ends it). 2 asks the critic once more, delta_check
  /// steps later, before believing a finish: a hand still above the basket is not done.
  int done_checks = 1;
  /// kIntervalStartCheck: the threshold the look from the start must pass, (0, 1]; 0: tau.
  double look_tau = 0;
  static ProgressOptions FromName(const std::string& name);
  std::string Name() const;
};

class ProgressEstimator {
 public:
  /// Throws std::invalid_argument for non-positive intervals, a milestone interval that is
  /// not a multiple of the check interval, tau outside (0, 1], k < 2 or done_checks < 1.
  explicit ProgressEstimator(ProgressOptions options);

  /// The (earlier, later) step pairs the critic must score at step t (t >= 1); empty when
  /// t is not a check step or the rollout is done.
  std::vector<std::pair<int, int>> Queries(int t) const;
  /// Feeds the critic's answers to Queries(t), in order. Returns true when the rollout is
  /// finished (the estimate passed tau).
  bool Update(int t, const std::vector<double>& critic);

  /// The current estimate in [0, 1] (committed value for interval strategies).
  double progress() const;
  /// The rollout's reward R under the strategy.
  double reward() const;
  /// The estimate of the last check in [0, 1]: for the interval strategies the tentative
  /// value past the last milestone (what reward() leaves out until a milestone commits it).
  double latest() const { return latest_ / 100.0; }
  bool done() const { return done_; }
  int critic_calls() const { return calls_; }
  /// The estimate after each check (for plots), in [0, 1].
  const std::vector<double>& trace() const { return trace_; }
  /// The highest estimate of any check so far, in [0, 1] (0 before the first): the best
  /// state the rollout reached in the critic's eyes, even when it went on to undo it.
  double peak() const { return peak_ / 100.0; }
  /// The step of the first check that reached peak() (0 before the first check).
  int peak_step() const { return peak_step_; }
  const ProgressOptions& options() const { return options_; }

 private:
  static double Accumulate(double v, double c);
  /// The interval strategies' step: the tentative value from the latest milestone's
  /// committed one and the critic's answer c (kept as latest_), committed at a milestone.
  double Track(int t, double c);
  ProgressOptions options_;
  std::vector<int> milestones_{0};
  double v_ = 0;          // committed, [0, 100]
  double latest_ = 0;     // last value seen (tentative or vanilla), [0, 100]
  double peak_ = 0;       // the highest latest_ or v_ of any check, [0, 100]
  int peak_step_ = 0;     // the step of the first check that reached peak_
  bool done_ = false;
  int passed_ = 0;        // consecutive checks that passed tau
  int calls_ = 0;
  std::vector<double> trace_;
};

/// Runs an estimator over a rollout of `horizon` steps with a critic function of two step
/// indices (a test and offline-evaluation helper). Returns the number of steps taken.
int RunProgressEstimator(ProgressEstimator* estimator, int horizon,
                         const std::function<double(int, int)>& critic);

}  // namespace evolve
