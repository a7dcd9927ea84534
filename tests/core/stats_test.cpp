#include "visnav/core/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "visnav/core/error.hpp"
#include "visnav/core/stage_clock.hpp"

namespace visnav {
namespace {

TEST(Stats, MedianOddEvenEmpty) {
  EXPECT_DOUBLE_EQ(median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_DOUBLE_EQ(median({4.0, 1.0, 3.0, 2.0}), 3.0);  // the upper median
  EXPECT_DOUBLE_EQ(median({}), 0.0);
  EXPECT_TRUE(std::isnan(median({}, std::nan(""))));
}

TEST(Stats, MedianInPlaceReordersOnly) {
  std::vector<double> v{5, 9, 1, 7, 3};
  EXPECT_DOUBLE_EQ(median_in_place(v), 5.0);
  std::sort(v.begin(), v.end());
  EXPECT_EQ(v, (std::vector<double>{1, 3, 5, 7, 9}));
}

TEST(Stats, PercentileInterpolates) {
  const std::vector<double> v{0, 10, 20, 30, 40};
  EXPECT_DOUBLE_EQ(percentile(v, 0), 0.0);
  EXPECT_DOUBLE_EQ(percentile(v, 100), 40.0);
  EXPECT_DOUBLE_EQ(percentile(v, 50), 20.0);
  EXPECT_DOUBLE_EQ(percentile(v, 62.5), 25.0);
  EXPECT_DOUBLE_EQ(percentile({}, 50), 0.0);
  EXPECT_DOUBLE_EQ(percentile(v, 150), 40.0);  // clamped
}

TEST(StageClock, LapsAreNonNegativeAndAdd) {
  const auto t0 = SteadyClock::now();  // before the clock: its laps add up to at most this
  StageClock clock;
  volatile double x = 0;
  for (int i = 0; i < 100000; ++i) x = x + std::sqrt(static_cast<double>(i));
  const double a = clock.lap_ms();
  const double a_cpu = clock.lap_cpu_ms();
  const double b = clock.lap_ms();
  EXPECT_GT(a, 0.0);
  EXPECT_GE(b, 0.0);
  EXPECT_LE(a + b, ms_since(t0) + 1e-6);
  // The busy loop cost CPU; a thread's CPU time does not outrun the wall clock (1 ms for the
  // two clocks' resolutions).
  EXPECT_GT(a_cpu, 0.0);
  EXPECT_LE(a_cpu, a + 1.0);
}

// Against tabulated chi-square quantiles.
TEST(Stats, ChiSquareQuantile) {
  EXPECT_NEAR(chi_square_quantile(0.975, 48), 69.023, 0.1);
  EXPECT_NEAR(chi_square_quantile(0.025, 48), 30.755, 0.1);
  EXPECT_NEAR(chi_square_quantile(0.95, 3), 7.815, 0.05);
  // The approximation's weak spot: the lower tail of few degrees of freedom (0.181 vs 0.216).
  EXPECT_NEAR(chi_square_quantile(0.025, 3), 0.216, 0.04);
  EXPECT_THROW(chi_square_quantile(1.0, 3), Error);
  EXPECT_THROW(chi_square_quantile(0.5, 0), Error);
}

}  // namespace
}  // namespace visnav
