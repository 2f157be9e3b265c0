// The statistics behind rate expectations, against values computed by hand.
#include "tools/stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace roverloop {
namespace {

TEST(Stats, BinomialAndPoissonTails) {
  EXPECT_NEAR(binomial_cdf(2, 10, 0.5), 56.0 / 1024.0, 1e-12);  // (1 + 10 + 45) / 2^10
  EXPECT_DOUBLE_EQ(binomial_cdf(10, 10, 0.3), 1.0);
  EXPECT_DOUBLE_EQ(binomial_cdf(-1, 10, 0.3), 0.0);
  EXPECT_NEAR(binomial_cdf(0, 5, 0.2), std::pow(0.8, 5), 1e-12);
  EXPECT_NEAR(poisson_cdf(0, 2.0), std::exp(-2.0), 1e-12);
  EXPECT_NEAR(poisson_cdf(1, 2.0), 3 * std::exp(-2.0), 1e-12);
}

TEST(Stats, OneSidedTestsFailOnlyWhatIsSignificantlyWorse) {
  // 7 of 20 against "at least 60 %": P(X <= 7 | 20, 0.6) = 0.021, significant at 5 %
  EXPECT_NEAR(p_below_min(7, 20, 0.6), 0.021, 0.001);
  EXPECT_LT(p_below_min(7, 20, 0.6), 0.05);
  // 10 of 20 is under 60 % too, but not significantly
  EXPECT_GT(p_below_min(10, 20, 0.6), 0.05);
  // 6 collisions in 20 against "at most 10 %": P(X >= 6 | 20, 0.1) = 0.011
  EXPECT_NEAR(p_above_max(6, 20, 0.1), 0.0113, 0.0005);
  EXPECT_DOUBLE_EQ(p_above_max(0, 20, 0.1), 1.0);
  // 9 false alarms over 100 m against "at most 0.5 per 10 m" (5 expected): P(X >= 9) = 0.068
  EXPECT_NEAR(p_count_above_max(9, 10.0, 0.5), 0.0681, 0.0005);
}

TEST(Stats, FisherDropTest) {
  // 8 of 8 before, 2 of 8 now: P = C(10,2) C(6,6) / C(16,8) + C(10,1)... = 0.0035
  EXPECT_NEAR(p_drop_fisher(8, 8, 2, 8), 0.0035, 0.0001);
  EXPECT_DOUBLE_EQ(p_drop_fisher(4, 8, 8, 8), 1.0);  // a rise is no drop
  EXPECT_GT(p_drop_fisher(7, 8, 6, 8), 0.05);        // one fewer is noise
}

TEST(Stats, PoissonRiseTest) {
  // the same rate on twice the distance: no rise
  EXPECT_GT(roverloop::p_rise_poisson(10, 100, 20, 200), 0.4);
  // 2 events in 100 m before, 12 in 100 m now: P(X >= 12 | 14, 1/2) = 106 / 2^14
  EXPECT_NEAR(roverloop::p_rise_poisson(2, 100, 12, 100), 106.0 / 16384, 1e-9);
  // fewer events now than before: nothing rose
  EXPECT_GT(roverloop::p_rise_poisson(12, 100, 2, 100), 0.99);
  EXPECT_EQ(roverloop::p_rise_poisson(5, 100, 0, 100), 1.0);
}

TEST(Stats, WilsonInterval) {
  const Wilson w = wilson_interval(8, 10);
  EXPECT_NEAR(w.low, 0.490, 0.001);
  EXPECT_NEAR(w.high, 0.943, 0.001);
  const Wilson none = wilson_interval(0, 0);
  EXPECT_EQ(none.low, 0.0);
  EXPECT_EQ(none.high, 1.0);
}

}  // namespace
}  // namespace roverloop
