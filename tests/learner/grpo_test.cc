// GRPO: group advantages with dynamic sampling, and the clipped surrogate's value and
// gradient.
#include "learner/grpo.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace evolve {
namespace {

TEST(Grpo, AdvantagesAreGroupNormalised) {
  const auto a = GroupAdvantages({0.0, 1.0, 0.5, 0.5});
  ASSERT_TRUE(a.has_value());
  double mean = 0, var = 0;
  for (double x : *a) mean += x / 4;
  for (double x : *a) var += (x - mean) * (x - mean) / 4;
  EXPECT_NEAR(mean, 0.0, 1e-12);
  EXPECT_NEAR(var, 1.0, 1e-5);
  EXPECT_NEAR((*a)[1], 0.5 / std::sqrt(0.125), 1e-4);
}

TEST(Grpo, GroupsOfEqualRewardsAreDropped) {
  EXPECT_FALSE(GroupAdvantages({0.3, 0.3, 0.3}).has_value());
  EXPECT_FALSE(GroupAdvantages({1.0}).has_value());
  EXPECT_THROW(GroupAdvantages({}), std::invalid_argument);
}

TEST(Grpo, SurrogateOnPolicyIsMinusTheMeanAdvantage) {
  std::vector<double> d;
  const double loss = ClippedSurrogate({-1.0, -2.0}, {-1.0, -2.0}, {1.0, -0.5}, &d);
  EXPECT_NEAR(loss, -(1.0 - 0.5) / 2, 1e-12);
  EXPECT_NEAR(d[0], -0.5, 1e-12);
  EXPECT_NEAR(d[1], 0.25, 1e-12);
}

TEST(Grpo, ClippingStopsTheGradientOutsideTheTrustRegion) {
  std::vector<double> d;
  // rho = e^0.5 > 1.28 with a positive advantage: clipped, no gradient.
  ClippedSurrogate({0.5}, {0.0}, {1.0}, &d);
  EXPECT_EQ(d[0], 0.0);
  // rho = e^-0.5 < 0.8 with a negative advantage: clipped, no gradient.
  ClippedSurrogate({-0.5}, {0.0}, {-1.0}, &d);
  EXPECT_EQ(d[0], 0.0);
  // rho large but the advantage negative: the unclipped (pessimistic) term keeps its gradient.
  ClippedSurrogate({0.5}, {0.0}, {-1.0}, &d);
  EXPECT_NEAR(d[0], std::exp(0.5), 1e-12);
  // Asymmetric clip: rho = 1.25 is inside [0.8, 1.28] and keeps its gradient.
  ClippedSurrogate({std::log(1.25)}, {0.0}, {1.0}, &d);
  EXPECT_NEAR(d[0], -1.25, 1e-12);
}

TEST(Grpo, SurrogateGradientMatchesCentralDifferences) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 0.1);
  std::vector<double> logp(20), old(20), adv(20), d, dd;
  for (int i = 0; i < 20; ++i) {
    old[i] = -2.0 + n(rng);
    logp[i] = old[i] + n(rng);
    adv[i] = 10 * n(rng);
  }
  ClippedSurrogate(logp, old, adv, &d);
  for (int i = 0; i < 20; ++i) {
    auto x = logp;
    const double eps = 1e-6;
    x[i] += eps;
    const double up = ClippedSurrogate(x, old, adv, &dd);
    x[i] -= 2 * eps;
    const double down = ClippedSurrogate(x, old, adv, &dd);
    EXPECT_NEAR(d[i], (up - down) / (2 * eps), 1e-6) << i;
  }
}

}  // namespace
}  // namespace evolve
