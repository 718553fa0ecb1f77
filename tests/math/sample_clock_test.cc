// Tests of fusegraph::SampleClock (framework/include/fusegraph/math/sample_clock.hpp): the dt every
// node integrates, the running median dt and the stamp classification (DESIGN "Time and
// scheduling"). Reference: a plain second implementation of the same rules (a std::deque of the
// last 31 regular dts, the median by std::nth_element, the rounding to 28 significant bits by
// frexp/ldexp), run on the same stamps; closed-form expectations for the counters.
#include "fusegraph/math/sample_clock.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace fusegraph {
namespace {

using Step = SampleClock::Step;

// 28 significant bits, round half up, by frexp/ldexp (independent of the bit manipulation).
double round28(double x) {
  int e = 0;
  const double m = std::frexp(x, &e);  // x = m·2^e, m ∈ [0.5, 1)
  return std::ldexp(std::floor(std::ldexp(m, 28) + 0.5), e - 28);
}

// The same rules as SampleClock, written plainly.
class ReferenceClock {
 public:
  explicit ReferenceClock(double max_gap, double ratio = 1.5) : max_gap_(max_gap), ratio_(ratio) {}
  Step tick(double t) {
    if (!std::isfinite(t)) return Step::kNonFinite;
    if (!started_) {
      started_ = true;
      last_ = t;
      return Step::kFirst;
    }
    const double dt = t - last_;
    if (dt == 0.0) return Step::kRepeated;
    if (dt < 0.0) return Step::kBackward;
    last_ = t;
    if (dt > max_gap_) return Step::kLongGap;
    if (!window_.empty() && dt > ratio_ * median()) {
      if (++gaps_in_a_row_ >= SampleClock::kRestartGaps) {
        window_.clear();
        gaps_in_a_row_ = 0;
        window_.push_back(round28(dt));
      }
      return Step::kGap;
    }
    gaps_in_a_row_ = 0;
    window_.push_back(round28(dt));
    if (window_.size() > static_cast<std::size_t>(SampleClock::kWindow)) window_.pop_front();
    return Step::kRegular;
  }
  double median() const {
    if (window_.empty()) return 0.0;
    std::vector<double> v(window_.begin(), window_.end());
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>((v.size() - 1) / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  }

 private:
  double max_gap_, ratio_;
  bool started_ = false;
  double last_ = 0.0;
  std::deque<double> window_;
  int gaps_in_a_row_ = 0;
};

// Runs both clocks over `stamps`; every step must agree, dt must be the stamp difference and
// the median the reference's. Returns the steps.
std::vector<Step> run_against_reference(const std::vector<double>& stamps, double max_gap) {
  SampleClock clock(max_gap);
  ReferenceClock ref(max_gap);
  std::vector<Step> steps;
  double last = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < stamps.size(); ++k) {
    const Step s = clock.tick(stamps[k]);
    const Step r = ref.tick(stamps[k]);
    EXPECT_EQ(static_cast<int>(s), static_cast<int>(r)) << "stamp " << k;
    if (SampleClock::has_dt(s)) {
      EXPECT_EQ(clock.dt(), stamps[k] - last) << "stamp " << k;  // never rounded
    }
    if (SampleClock::accepted(s)) last = stamps[k];
    EXPECT_EQ(clock.median_dt(), ref.median()) << "stamp " << k;
    steps.push_back(s);
  }
  return steps;
}

int count(const std::vector<Step>& steps, Step which) {
  return static_cast<int>(std::count(steps.begin(), steps.end(), which));
}

TEST(SampleClock, QuantizeRoundsToTwentyEightSignificantBits) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(1e-6, 10.0);
  for (int i = 0; i < 10000; ++i) {
    const double x = u(rng);
    EXPECT_EQ(SampleClock::quantize(x), round28(x));
    EXPECT_LE(std::abs(SampleClock::quantize(x) - x), 0x1p-28 * x);
  }
  EXPECT_EQ(SampleClock::quantize(0.005), round28(0.005));
  EXPECT_EQ(SampleClock::quantize(0x1p-8), 0x1p-8);  // exact values stay
  EXPECT_EQ(SampleClock::quantize(std::nextafter(1.0, 2.0)), 1.0);
}

TEST(SampleClock, RegularStampsGiveTheirPeriod) {
  const double period = 1.0 / 200.0;
  std::vector<double> stamps;
  for (int k = 0; k < 2000; ++k) stamps.push_back(12.5 + k * period);
  const std::vector<Step> steps = run_against_reference(stamps, 1.0);
  EXPECT_EQ(steps.front(), Step::kFirst);
  EXPECT_EQ(count(steps, Step::kRegular), 1999);
  SampleClock clock(1.0);
  for (double t : stamps) clock.tick(t);
  EXPECT_NEAR(clock.dt(), period, 1e-12);
  EXPECT_NEAR(clock.median_dt(), period, 1e-11);
  EXPECT_EQ(clock.samples_for(0.5), 100);
  EXPECT_EQ(clock.samples_for(0.05), 10);
  EXPECT_EQ(clock.samples_for(1e-6), 1);  // at least one
  EXPECT_EQ(clock.accepted(), 2000);
  EXPECT_EQ(clock.gaps() + clock.long_gaps() + clock.skipped(), 0);
}

TEST(SampleClock, BeforeAnyDtTheMedianIsUnknownAndWindowsAreOneSample) {
  SampleClock clock(1.0);
  EXPECT_EQ(clock.median_dt(), 0.0);
  EXPECT_EQ(clock.samples_for(0.5), 1);
  EXPECT_EQ(clock.tick(3.0), Step::kFirst);
  EXPECT_EQ(clock.dt(), 0.0);
  EXPECT_FALSE(clock.has_median());
  EXPECT_EQ(clock.tick(3.01), Step::kRegular);  // the first dt is regular by definition
  EXPECT_NEAR(clock.median_dt(), 0.01, 1e-9);
  EXPECT_EQ(clock.samples_for(0.5), 50);
}

TEST(SampleClock, JitteredStampsStayRegularAndTheMedianIsTheWindowMedian) {
  // dt = T (1 + u), u uniform in ±20 %: never a gap (1.2 < 1.5); the median equals the
  // brute-force median of the same 31 values at every step.
  const double period = 0.0035;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::vector<double> stamps{0.0};
  for (int k = 1; k < 5000; ++k) stamps.push_back(stamps.back() + period * (1.0 + u(rng)));
  const std::vector<Step> steps = run_against_reference(stamps, 1.0);
  EXPECT_EQ(count(steps, Step::kRegular), 4999);
  SampleClock clock(1.0);
  for (double t : stamps) clock.tick(t);
  EXPECT_NEAR(clock.median_dt(), period, 0.1 * period);  // a 31-sample median of ±20 % jitter
  EXPECT_EQ(clock.samples_for(0.35), static_cast<int>(std::round(0.35 / clock.median_dt())));
}

TEST(SampleClock, MedianOfExactValuesMatchesNthElement) {
  // Values with few significant bits are not changed by the rounding: the median is exactly the
  // std::nth_element median of the last 31 dts, checked here without the reference class.
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> ticks(800, 1200);  // dt = ticks · 2⁻¹⁸ s ≈ 3–4.6 ms
  SampleClock clock(1.0);
  double t = 0.0;
  clock.tick(t);
  std::deque<double> last;
  for (int k = 0; k < 3000; ++k) {
    const double previous = t;
    t += ticks(rng) * 0x1p-18;  // stamps stay multiples of 2⁻¹⁸: every difference is exact
    ASSERT_EQ(clock.tick(t), Step::kRegular);
    last.push_back(t - previous);
    if (last.size() > 31) last.pop_front();
    std::vector<double> v(last.begin(), last.end());
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>((v.size() - 1) / 2);
    std::nth_element(v.begin(), mid, v.end());
    ASSERT_EQ(clock.median_dt(), *mid) << k;
  }
}

TEST(SampleClock, ThirtyPercentDroppedKeepsTheNominalMedian) {
  const double period = 1.0 / 285.714;
  std::mt19937_64 rng(7);
  std::bernoulli_distribution keep(0.7);
  std::vector<double> stamps;
  int kept_first = -1, kept_last = -1;
  for (int k = 0; k < 20000; ++k) {
    if (k < 10 || keep(rng)) {  // the first samples are kept: the median exists before a drop
      stamps.push_back(k * period);
      if (kept_first < 0) kept_first = k;
      kept_last = k;
    }
  }
  const std::vector<Step> steps = run_against_reference(stamps, 1.0);
  SampleClock clock(1.0);
  int expected_gaps = 0;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    clock.tick(stamps[i]);
    if (i > 0 && stamps[i] - stamps[i - 1] > 1.5 * period) ++expected_gaps;
    if (i > 40) {
      ASSERT_NEAR(clock.median_dt(), period, 1e-8 * period) << i;  // never moved by the drops
    }
  }
  EXPECT_EQ(clock.gaps(), expected_gaps);
  EXPECT_EQ(count(steps, Step::kGap), expected_gaps);
  EXPECT_GT(expected_gaps, 3000);  // ≈ 0.7 · 0.3 · 20000 = 4200
  EXPECT_EQ(clock.long_gaps(), 0);
  const std::int64_t dropped = (kept_last - kept_first + 1) - static_cast<int>(stamps.size());
  EXPECT_EQ(clock.missing_estimate(), dropped);
  EXPECT_EQ(clock.samples_for(0.35), 100);
}

TEST(SampleClock, RepeatedBackwardAndNonFiniteStampsAreSkippedAndCounted) {
  SampleClock clock(1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(clock.tick(nan), Step::kNonFinite);  // before the first: still not a first stamp
  EXPECT_EQ(clock.tick(1.00), Step::kFirst);
  EXPECT_EQ(clock.tick(1.01), Step::kRegular);
  EXPECT_EQ(clock.tick(1.01), Step::kRepeated);
  EXPECT_EQ(clock.tick(1.005), Step::kBackward);
  EXPECT_EQ(clock.tick(inf), Step::kNonFinite);
  EXPECT_EQ(clock.tick(-inf), Step::kNonFinite);
  EXPECT_NEAR(clock.dt(), 0.01, 1e-12);   // the last accepted dt is kept
  EXPECT_DOUBLE_EQ(clock.stamp(), 1.01);  // and the last accepted stamp
  EXPECT_EQ(clock.tick(1.02), Step::kRegular);
  EXPECT_NEAR(clock.dt(), 0.01, 1e-12);  // from 1.01, not from a skipped stamp
  EXPECT_EQ(clock.repeated(), 1);
  EXPECT_EQ(clock.backward(), 1);
  EXPECT_EQ(clock.non_finite(), 3);
  EXPECT_EQ(clock.skipped(), 5);
  EXPECT_EQ(clock.accepted(), 3);
  EXPECT_FALSE(SampleClock::accepted(Step::kRepeated));
  EXPECT_FALSE(SampleClock::accepted(Step::kBackward));
  EXPECT_FALSE(SampleClock::accepted(Step::kNonFinite));
  EXPECT_TRUE(SampleClock::accepted(Step::kFirst));
  EXPECT_FALSE(SampleClock::has_dt(Step::kFirst));
  // Mixed bad stamps within a regular log, against the reference.
  std::vector<double> stamps;
  for (int k = 0; k < 500; ++k) {
    stamps.push_back(k * 0.005);
    if (k % 37 == 5) stamps.push_back(k * 0.005);         // duplicate
    if (k % 53 == 7) stamps.push_back(k * 0.005 - 0.02);  // backward
    if (k % 61 == 9) stamps.push_back(nan);               // missing
  }
  const std::vector<Step> steps = run_against_reference(stamps, 1.0);
  EXPECT_EQ(count(steps, Step::kRepeated), 14);
  EXPECT_EQ(count(steps, Step::kBackward), 10);
  EXPECT_EQ(count(steps, Step::kNonFinite), 9);
  EXPECT_EQ(count(steps, Step::kGap), 0);
}

TEST(SampleClock, LongGapIsItsOwnStepAndLeavesTheMedian) {
  SampleClock clock(/*max_gap_s=*/0.5);
  std::vector<double> stamps;
  for (int k = 0; k <= 400; ++k) stamps.push_back(k * 0.005);        // 2 s at 200 Hz
  for (int k = 0; k <= 400; ++k) stamps.push_back(5.0 + k * 0.005);  // a 3 s hole
  run_against_reference(stamps, 0.5);
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    const Step s = clock.tick(stamps[i]);
    if (i == 401) {
      EXPECT_EQ(s, Step::kLongGap);
      EXPECT_NEAR(clock.dt(), 3.0, 1e-12);
      EXPECT_NEAR(clock.median_dt(), 0.005, 1e-10);
    } else if (i > 0) {
      EXPECT_EQ(s, Step::kRegular) << i;
    }
  }
  EXPECT_EQ(clock.long_gaps(), 1);
  EXPECT_EQ(clock.gaps(), 0);
  EXPECT_EQ(clock.missing_estimate(), 599);  // round(3 / 0.005) − 1
  // A gap between gap_ratio × median and max_gap_s is a (short) gap.
  EXPECT_EQ(clock.tick(clock.stamp() + 0.1), Step::kGap);
  EXPECT_EQ(clock.tick(clock.stamp() + 0.0074), Step::kRegular);  // 1.48 × median
  EXPECT_EQ(clock.tick(clock.stamp() + 0.0076), Step::kGap);      // 1.52 × median
}

TEST(SampleClock, FollowsARateThatChanges) {
  // 400 → 100 Hz: every dt is first a gap; after kRestartGaps of them the median restarts.
  std::vector<double> stamps;
  double t = 0.0;
  for (int k = 0; k < 200; ++k) stamps.push_back(t += 0.0025);
  for (int k = 0; k < 200; ++k) stamps.push_back(t += 0.01);
  for (int k = 0; k < 200; ++k) stamps.push_back(t += 0.0025);  // and back up
  const std::vector<Step> steps = run_against_reference(stamps, 1.0);
  EXPECT_EQ(count(steps, Step::kGap), SampleClock::kRestartGaps);
  SampleClock clock(1.0);
  for (int i = 0; i < 400; ++i) clock.tick(stamps[i]);
  EXPECT_NEAR(clock.median_dt(), 0.01, 1e-10);
  for (int i = 400; i < 400 + SampleClock::kWindow / 2 + 1; ++i) clock.tick(stamps[i]);
  EXPECT_NEAR(clock.median_dt(), 0.0025, 1e-10);  // a rising rate takes over within 16 dts
}

TEST(SampleClock, ResetForgetsEverything) {
  SampleClock clock(1.0);
  for (int k = 0; k < 50; ++k) clock.tick(k * 0.01);
  clock.tick(100.0);
  clock.tick(100.0);
  clock.reset();
  EXPECT_EQ(clock.accepted(), 0);
  EXPECT_EQ(clock.long_gaps() + clock.repeated(), 0);
  EXPECT_EQ(clock.median_dt(), 0.0);
  EXPECT_EQ(clock.tick(0.0), Step::kFirst);  // a stamp before the old ones is a new start
}

TEST(SampleClock, RejectsBadBounds) {
  EXPECT_THROW(SampleClock(0.0), std::invalid_argument);
  EXPECT_THROW(SampleClock(-1.0), std::invalid_argument);
  EXPECT_THROW(SampleClock{std::numeric_limits<double>::infinity()}, std::invalid_argument);
  EXPECT_THROW(SampleClock(1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(SampleClock(1.0, std::nan("")), std::invalid_argument);
  EXPECT_NO_THROW(SampleClock(1.0, 2.0));
  SampleClock wide(1.0, 2.5);
  wide.tick(0.0);
  wide.tick(0.01);
  EXPECT_EQ(wide.tick(0.034), Step::kRegular);  // 2.4 × median
  EXPECT_EQ(wide.tick(0.060), Step::kGap);      // 2.6 × median
}

struct Lines {
  struct Line {
    std::string name;
    std::int64_t count;
    std::string note;
  };
  std::vector<Line> lines;
  void count(std::string name, std::int64_t c, std::string note) {
    lines.push_back({std::move(name), c, std::move(note)});
  }
};

TEST(SampleClock, ReportListsGapsAlwaysAndSkippedStampsWhenAny) {
  SampleClock clock(0.5);
  for (int k = 0; k < 100; ++k) clock.tick(k * 0.005);
  Lines quiet;
  clock.report(quiet, "gyro: ");
  ASSERT_EQ(quiet.lines.size(), 2u);
  EXPECT_EQ(quiet.lines[0].name, "gyro: stamp gaps");
  EXPECT_EQ(quiet.lines[0].count, 0);
  EXPECT_NE(quiet.lines[0].note.find("5 ms"), std::string::npos) << quiet.lines[0].note;
  EXPECT_EQ(quiet.lines[1].name, "gyro: long stamp gaps");
  clock.tick(0.6);  // gap of 0.105 s
  clock.tick(0.6);  // repeated
  clock.tick(0.5);  // backward
  clock.tick(2.0);  // long gap
  Lines busy;
  clock.report(busy);
  ASSERT_EQ(busy.lines.size(), 4u);
  EXPECT_EQ(busy.lines[0].count, 1);
  EXPECT_EQ(busy.lines[1].count, 1);
  EXPECT_EQ(busy.lines[2].name, "stamps repeated");
  EXPECT_EQ(busy.lines[3].name, "stamps backward");
}

}  // namespace
}  // namespace fusegraph
