// Accumulative progress estimation: exact recovery under a perfect critic, lower error than
// the 2-frame baseline under a noisy critic, termination at the threshold and never before,
// and the critic-call counts of the paper.
#include "critic/progress_estimator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace evolve {
namespace {

// The label of DESIGN.md section 5.3 for true progress p: c = 100 (p_j - p_i) / (1 - p_i).
double PerfectCritic(const std::function<double(int)>& p, int i, int j) {
  const double pi = p(i), pj = p(j);
  return pi >= 1.0 ? 0.0 : 100.0 * (pj - pi) / (1.0 - pi);
}

ProgressOptions Options(const std::string& name, double tau = 0.95) {
  ProgressOptions o = ProgressOptions::FromName(name);
  o.tau = tau;
  return o;
}

TEST(ProgressEstimator, PerfectCriticRecoversTheTrueProgressExactly) {
  const int T = 512;
  // Non-linear, with a regression in the middle, never reaching tau.
  auto p = [](int t) { return 0.9 * std::pow(std::sin(M_PI / 2 * t / 512.0), 2) - (t > 200 && t < 260 ? 0.05 : 0.0); };
  for (const char* name : {"interval", "interval-paper-literal", "vanilla", "uniform-4", "uniform-8", "binary"}) {
    ProgressEstimator e(Options(name));
    RunProgressEstimator(&e, T, [&](int i, int j) { return PerfectCritic(p, i, j); });
    ASSERT_FALSE(e.done()) << name;
    if (std::string(name) != "binary") {
      EXPECT_NEAR(e.progress(), p(T), 1e-9) << name;
    }
    for (size_t k = 0; k < e.trace().size(); ++k) {
      const int t = 16 * static_cast<int>(k + 1);
      if (e.options().strategy == ProgressStrategy::kInterval || e.options().strategy == ProgressStrategy::kBinary ||
          e.options().strategy == ProgressStrategy::kIntervalPaperLiteral) {
        if (t % 64 == 0) {
          EXPECT_NEAR(e.trace()[k], p(t), 1e-9) << name << " at milestone " << t;
        }
      } else {
        EXPECT_NEAR(e.trace()[k], std::max(0.0, p(t)), 1e-9) << name << " at check " << t;
      }
    }
  }
}

TEST(ProgressEstimator, IntervalBeatsVanillaUnderANoisyCritic) {
  // A critic whose error grows with the distance between the frames it compares (far-apart
  // frames are harder to judge): the regime the paper's interval estimate is built for.
  const int T = 512;
  auto p = [](int t) { return 0.85 * t / 512.0; };
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  double err_interval = 0, err_vanilla = 0;
  const int trials = 2000;
  for (int trial = 0; trial < trials; ++trial) {
    auto noisy = [&](int i, int j) { return PerfectCritic(p, i, j) + 20.0 * (j - i) / T * n(rng); };
    ProgressEstimator a(Options("interval")), b(Options("vanilla"));
    RunProgressEstimator(&a, T, noisy);
    RunProgressEstimator(&b, T, noisy);
    err_interval += std::abs(a.progress() - p(T));
    err_vanilla += std::abs(b.progress() - p(T));
  }
  EXPECT_LT(err_interval, 0.7 * err_vanilla) << "mean |error| interval " << err_interval / trials << " vanilla "
                                              << err_vanilla / trials;
}

TEST(ProgressEstimator, TerminationFiresAtTheThresholdAndNeverBefore) {
  const int T = 512;
  for (int finish : {100, 230, 333}) {
    auto p = [&](int t) { return std::min(1.0, static_cast<double>(t) / finish); };
    for (const char* name : {"interval", "vanilla", "uniform-4"}) {
      ProgressEstimator e(Options(name, 0.9));
      const int stopped = RunProgressEstimator(&e, T, [&](int i, int j) { return PerfectCritic(p, i, j); });
      int expected = 16;
      while (p(expected) <= 0.9) expected += 16;  // first check step past tau
      EXPECT_EQ(stopped, expected) << name << " finish " << finish;
      EXPECT_TRUE(e.done());
      EXPECT_GT(e.progress(), 0.9);
    }
  }
}

TEST(ProgressEstimator, DoneChecksWaitForTheFinishToBeConfirmed) {
  // A critic fooled at step 48 only (the hand above the target), then the truth again.
  auto p = [](int t) { return t == 48 ? 0.97 : std::min(1.0, t / 200.0); };
  for (const char* name : {"interval", "vanilla"}) {
    ProgressOptions one = Options(name, 0.95), two = one;
    two.done_checks = 2;
    ProgressEstimator e1(one), e2(two);
    EXPECT_EQ(RunProgressEstimator(&e1, 512, [&](int i, int j) { return PerfectCritic(p, i, j); }), 48) << name;
    // With two checks the blip is not believed; the real finish (past 0.95 at 192, confirmed at 208) is.
    EXPECT_EQ(RunProgressEstimator(&e2, 512, [&](int i, int j) { return PerfectCritic(p, i, j); }), 208) << name;
    EXPECT_TRUE(e2.done());
  }
  ProgressOptions bad = Options("interval", 0.9);
  bad.done_checks = 0;
  EXPECT_THROW(ProgressEstimator{bad}, std::invalid_argument);
}

// The second judgement of "done" (interval-start-check): a critic that sees +80% of the
// rest in every step past the first milestone (false progress) fools the accumulated
// estimate, which passes 0.95 at step 144 (32 committed at 64, then 32 + 68 x 0.8 = 86.4
// committed at 128, then 86.4 + 13.6 x 0.8 = 97.3); but its direct look from the start is
// honest (true progress t / 200). The candidate at 144 is looked at from the start at 160:
// 80 < 95, so the estimate becomes 80 there (a milestone); 80 + 20 x 0.8 = 96 makes a
// candidate again at 176, and the look at 192 (96 > 95) confirms it: 12 checks, 2 of them
// with the extra call, and the reward is the 96 committed at 192, not the fooled 97.3.
TEST(ProgressEstimator, TheLookFromTheStartDoesNotBelieveAccumulatedFalseProgress) {
  auto critic = [](int i, int j) { return i == 0 ? 100.0 * std::min(1.0, j / 200.0) : 80.0; };
  ProgressEstimator interval(Options("interval")), checked(Options("interval-start-check"));
  EXPECT_EQ(RunProgressEstimator(&interval, 512, critic), 144);
  EXPECT_EQ(interval.critic_calls(), 9);
  EXPECT_EQ(RunProgressEstimator(&checked, 512, critic), 192);
  EXPECT_TRUE(checked.done());
  EXPECT_EQ(checked.critic_calls(), 14);
  EXPECT_NEAR(interval.reward(), 0.9728, 1e-4);
  EXPECT_NEAR(checked.reward(), 0.96, 1e-9);
  // A look that disagrees is believed: the estimate falls to it.
  ProgressEstimator r(Options("interval-start-check"));
  for (int t = 16; t <= 144; t += 16) r.Update(t, {t == 64 ? 32.0 : t < 64 ? t / 2.0 : 80.0});
  EXPECT_FALSE(r.Update(160, {80.0, 40.0}));
  EXPECT_DOUBLE_EQ(r.progress(), 0.40);
  EXPECT_DOUBLE_EQ(r.latest(), 0.40);
  EXPECT_EQ(r.Queries(176), (std::vector<std::pair<int, int>>{{160, 176}})) << "accumulation goes on from the look";
  // A candidate is looked at with two pairs, the interval's first.
  ProgressEstimator q(Options("interval-start-check"));
  for (int t = 16; t <= 144; t += 16) q.Update(t, {t == 64 ? 32.0 : t < 64 ? t / 2.0 : 80.0});
  EXPECT_EQ(q.Queries(160), (std::vector<std::pair<int, int>>{{128, 160}, {0, 160}}));
  EXPECT_THROW(q.Update(160, {80.0}), std::invalid_argument) << "one answer for two pairs";
  // A lower threshold for the look: 0.75 believes the candidate at 160 (the look says 80).
  ProgressEstimator lenient(Options("interval-start-check-75"));
  EXPECT_EQ(RunProgressEstimator(&lenient, 512, critic), 160);
  EXPECT_NEAR(lenient.reward(), 0.9728, 1e-4);
  // An honest critic: the finish is believed one check after it is first seen.
  auto p = [](int t) { return std::min(1.0, t / 200.0); };
  ProgressEstimator honest(Options("interval-start-check"));
  EXPECT_EQ(RunProgressEstimator(&honest, 512, [&](int i, int j) { return PerfectCritic(p, i, j); }), 208);
}

TEST(ProgressEstimator, LatestHoldsTheTailPastTheLastMilestone) {
  // Progress t / 200 over a 112-step horizon: the milestone at 64 commits 0.32, the check at
  // 112 sees 0.56; the reward leaves the tail out, latest() (commit_final's reward) has it.
  auto p = [](int t) { return t / 200.0; };
  ProgressEstimator e(Options("interval"));
  RunProgressEstimator(&e, 112, [&](int i, int j) { return PerfectCritic(p, i, j); });
  EXPECT_FALSE(e.done());
  EXPECT_NEAR(e.reward(), 0.32, 1e-9);
  EXPECT_NEAR(e.latest(), 0.56, 1e-9);
}

TEST(ProgressEstimator, PeakIsTheBestCheckEvenWhenTheRolloutUndoesIt) {
  // Progress rises to 0.6 at step 96 and is undone after it (0 by step 160): the reward and
  // latest() see the fall, peak() keeps the 0.6.
  auto p = [](int t) { return t <= 96 ? t / 160.0 : std::max(0.0, 0.6 - (t - 96) / 64.0 * 0.6); };
  ProgressEstimator e(Options("interval"));
  EXPECT_EQ(e.peak(), 0.0) << "no check yet";
  RunProgressEstimator(&e, 176, [&](int i, int j) { return PerfectCritic(p, i, j); });
  EXPECT_FALSE(e.done());
  EXPECT_NEAR(e.peak(), 0.6, 1e-9);
  EXPECT_LT(e.latest(), 0.1);
  EXPECT_LT(e.reward(), 0.6);
  ProgressEstimator u(Options("uniform-4"));
  RunProgressEstimator(&u, 176, [&](int i, int j) { return PerfectCritic(p, i, j); });
  EXPECT_GT(u.peak(), u.latest() + 0.3);
}

TEST(ProgressEstimator, PaperLiteralStopsOnlyAtMilestones) {
  auto p = [](int t) { return std::min(1.0, t / 100.0); };
  ProgressEstimator e(Options("interval-paper-literal", 0.9));
  const int stopped = RunProgressEstimator(&e, 512, [&](int i, int j) { return PerfectCritic(p, i, j); });
  EXPECT_EQ(stopped, 128);  // interval stops at 96; the literal form waits for milestone 128
}

TEST(ProgressEstimator, StrongRegressionIsClampedAtZero) {
  ProgressEstimator e(Options("interval"));
  for (int t = 16; t <= 128; t += 16) e.Update(t, {-100.0});
  EXPECT_EQ(e.progress(), 0.0);
  ProgressEstimator v(Options("vanilla"));
  v.Update(16, {-50.0});
  EXPECT_EQ(v.progress(), 0.0);
}

TEST(ProgressEstimator, BinaryRewardIsOneOnlyPastTau) {
  ProgressEstimator e(Options("binary", 0.5));
  auto slow = [](int, int) { return 5.0; };
  RunProgressEstimator(&e, 64, slow);
  EXPECT_EQ(e.reward(), 0.0);
  ProgressEstimator f(Options("binary", 0.5));
  RunProgressEstimator(&f, 512, [](int, int) { return 30.0; });
  EXPECT_EQ(f.reward(), 1.0);
}

TEST(ProgressEstimator, CriticCallsMatchThePaperFor512Steps) {
  auto flat = [](int, int) { return 0.0; };
  const std::pair<const char*, int> expected[] = {{"interval", 32}, {"vanilla", 32}, {"uniform-4", 96}, {"uniform-8", 224}};
  for (const auto& [name, calls] : expected) {
    ProgressEstimator e(Options(name));
    RunProgressEstimator(&e, 512, flat);
    EXPECT_EQ(e.critic_calls(), calls) << name;
  }
}

TEST(ProgressEstimator, QueriesNameTheLatestMilestoneBeforeT) {
  ProgressEstimator e(Options("interval"));
  EXPECT_TRUE(e.Queries(15).empty());
  EXPECT_EQ(e.Queries(64), (std::vector<std::pair<int, int>>{{0, 64}}));
  e.Update(64, {10});
  EXPECT_EQ(e.Queries(80), (std::vector<std::pair<int, int>>{{64, 80}}));
  EXPECT_THROW(e.Update(80, {1, 2}), std::invalid_argument);
}

TEST(ProgressOptions, NamesRoundTripAndBadInputIsRejected) {
  for (const char* n : {"interval", "interval-paper-literal", "vanilla", "uniform-4", "binary", "interval-start-check",
                        "interval-start-check-80"})
    EXPECT_EQ(ProgressOptions::FromName(n).Name(), n);
  EXPECT_THROW(ProgressOptions::FromName("oracle2"), std::invalid_argument);
  EXPECT_THROW(ProgressOptions::FromName("uniform-1"), std::invalid_argument);
  EXPECT_DOUBLE_EQ(ProgressOptions::FromName("interval-start-check-80").look_tau, 0.80);
  for (const char* bad : {"interval-start-check-", "interval-start-check-0", "interval-start-check-101", "interval-start-check-8x"})
    EXPECT_THROW(ProgressOptions::FromName(bad), std::invalid_argument) << bad;
  ProgressOptions o;
  o.delta_milestone = 60;
  EXPECT_THROW(ProgressEstimator{o}, std::invalid_argument);
  o = ProgressOptions();
  o.tau = 1.5;
  EXPECT_THROW(ProgressEstimator{o}, std::invalid_argument);
}

}  // namespace
}  // namespace evolve

namespace evolve {
namespace {
TEST(ProgressEstimator, UniformKFramesFollowTheFrameStride) {
  ProgressOptions o = ProgressOptions::FromName("uniform-4");
  o.frame_stride = 8;
  ProgressEstimator e(o);
  const auto q = e.Queries(48);
  ASSERT_EQ(q.size(), 3u);
  for (const auto& [a, b] : q) {
    EXPECT_EQ(a % 8, 0);
    EXPECT_EQ(b % 8, 0);
  }
  EXPECT_EQ(q.back().second, 48);
}
}  // namespace
}  // namespace evolve
