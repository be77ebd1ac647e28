#include "critic/detection_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace evolve {
namespace {

TEST(DoneDetection, CountsAndRatesAreTheHandComputedOnes) {
  DoneDetection d;
  // 3 done and succeeded, 1 done but failed, 2 successes missed, 4 neither.
  for (int i = 0; i < 3; ++i) d.Add(true, true);
  d.Add(true, false);
  for (int i = 0; i < 2; ++i) d.Add(false, true);
  for (int i = 0; i < 4; ++i) d.Add(false, false);
  EXPECT_EQ(d.true_positives, 3);
  EXPECT_EQ(d.false_positives, 1);
  EXPECT_EQ(d.false_negatives, 2);
  EXPECT_EQ(d.true_negatives, 4);
  EXPECT_EQ(d.total(), 10);
  EXPECT_DOUBLE_EQ(d.precision(), 3.0 / 4);
  EXPECT_DOUBLE_EQ(d.recall(), 3.0 / 5);
  EXPECT_DOUBLE_EQ(d.false_discovery_rate(), 1.0 / 4);
  EXPECT_DOUBLE_EQ(d.f1(), 2 * 0.75 * 0.6 / (0.75 + 0.6));  // 2/3
  EXPECT_NEAR(d.f1(), 2.0 / 3, 1e-15);
}

TEST(DoneDetection, EmptyDenominatorsGiveZeroNotNaN) {
  DoneDetection none;
  EXPECT_EQ(none.precision(), 0.0);
  EXPECT_EQ(none.recall(), 0.0);
  EXPECT_EQ(none.f1(), 0.0);
  EXPECT_EQ(none.false_discovery_rate(), 0.0);
  DoneDetection only_failures;  // never done, nothing succeeded
  only_failures.Add(false, false);
  EXPECT_EQ(only_failures.f1(), 0.0);
  DoneDetection all_fooled;  // every failure called done
  all_fooled.Add(true, false);
  all_fooled.Add(true, false);
  EXPECT_EQ(all_fooled.precision(), 0.0);
  EXPECT_EQ(all_fooled.false_discovery_rate(), 1.0);
  EXPECT_EQ(all_fooled.f1(), 0.0);
}

TEST(PearsonCorrelation, MatchesTheHandComputedValue) {
  // a = (1, 2, 4), b = (1, 3, 2): means 7/3 and 2.
  const double ma = 7.0 / 3, mb = 2.0;
  const double cov = (1 - ma) * (1 - mb) + (2 - ma) * (3 - mb) + (4 - ma) * (2 - mb);
  const double va = (1 - ma) * (1 - ma) + (2 - ma) * (2 - ma) + (4 - ma) * (4 - ma);
  const double vb = 1 + 1 + 0;
  EXPECT_NEAR(PearsonCorrelation({1, 2, 4}, {1, 3, 2}), cov / std::sqrt(va * vb), 1e-12);
  EXPECT_NEAR(PearsonCorrelation({1, 2, 3}, {2, 4, 6}), 1.0, 1e-12);
  EXPECT_NEAR(PearsonCorrelation({1, 2, 3}, {6, 4, 2}), -1.0, 1e-12);
}

TEST(PearsonCorrelation, ConstantOrShortSeriesHaveNoCorrelation) {
  EXPECT_EQ(PearsonCorrelation({1, 1, 1}, {0, 1, 2}), 0.0);
  EXPECT_EQ(PearsonCorrelation({1}, {2}), 0.0);
  EXPECT_EQ(PearsonCorrelation({}, {}), 0.0);
  // Only the common length counts: the extra element of b is ignored.
  EXPECT_NEAR(PearsonCorrelation({1, 2}, {3, 5, -100}), 1.0, 1e-12);
}

}  // namespace
}  // namespace evolve
