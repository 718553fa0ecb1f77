// SampleClock: the one way a node turns the stamps of its input port into the dt it integrates
// (DESIGN "Time and scheduling": estimators take time from the stamps, no config needs a sample
// rate, counts of samples come from the running median dt, gaps are counted and bridged).
//
//   fusegraph::SampleClock clock(/*max_gap_s=*/1.0);          // gap_ratio 1.5 by default
//   switch (clock.tick(gyro_in.stamp())) {
//     case SampleClock::Step::kFirst:    initialise(); break;   // no dt yet
//     case SampleClock::Step::kRegular:                         // dt ≤ 1.5 × median dt
//     case SampleClock::Step::kGap:      propagate(clock.dt()); break;   // ≥ 1 sample missing
//     case SampleClock::Step::kLongGap:  reacquire(); break;    // dt > max_gap_s
//     default: break;   // repeated, backward or non-finite stamp: skipped, counted, no dt
//   }
//   int n = clock.samples_for(0.5);   // a 0.5 s window in samples, from the median dt
//
// Classification of a stamp t against the last accepted stamp t⁻ (dt = t − t⁻):
//   kNonFinite  t is NaN or ±∞                                  skipped, counted
//   kFirst      the first finite stamp (after construction or reset())   accepted, dt() = 0
//   kRepeated   dt == 0                                         skipped, counted
//   kBackward   dt < 0                                          skipped, counted
//   kLongGap    dt > max_gap_s                                  accepted, counted
//   kGap        gap_ratio · median < dt ≤ max_gap_s            accepted, counted
//   kRegular    otherwise (also every dt before a median exists) accepted
// A skipped stamp leaves the clock as it was: the next dt is taken from the last accepted stamp.
//
// Running median: of the last kWindow (31) regular dts, each rounded to 28 significant bits
// (quantize(): the rounding noise of the stamps of a regular log vanishes, so the window usually
// takes the value it drops and costs nothing; dt() itself is never rounded), kept sorted
// incrementally (O(kWindow) at most, no allocation); before kWindow regular dts exist, of those
// seen so far (the lower middle value for an even count). Gap dts do not enter it, so drop-outs do
// not move it: with 30 % of the samples dropped at random it stays the nominal dt. A rate that
// really drops (every dt now a "gap") restarts it after kRestartGaps consecutive gaps, from the dt
// of the last one; a rate that rises enters as regular dts and takes the median over within
// kWindow/2 samples. Long gaps never touch the median.
//
// Invariants: dt() > 0 after every accepted step except kFirst; median_dt() > 0 once any dt has
// been accepted (0 before); samples_for() ≥ 1. No allocation, no exceptions in tick().
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace fusegraph {

class SampleClock {
 public:
  enum class Step : std::uint8_t {
    kFirst,
    kRegular,
    kGap,
    kLongGap,
    kRepeated,
    kBackward,
    kNonFinite,
  };
  static constexpr int kWindow = 31;       // regular dts in the running median
  static constexpr int kRestartGaps = 16;  // consecutive gaps that restart the median
  static constexpr double kDefaultGapRatio = 1.5;
  static constexpr double kDefaultMaxGap = 1.0;  // s

  SampleClock() { reset(); }
  explicit SampleClock(double max_gap_s, double gap_ratio = kDefaultGapRatio) {
    configure(max_gap_s, gap_ratio);
  }
  /// Sets the bounds and resets. Throws std::invalid_argument unless max_gap_s > 0 and
  /// gap_ratio > 1 (both finite).
  void configure(double max_gap_s, double gap_ratio = kDefaultGapRatio) {
    if (!(std::isfinite(max_gap_s) && max_gap_s > 0.0))
      throw std::invalid_argument("SampleClock: max_gap_s must be finite and > 0");
    if (!(std::isfinite(gap_ratio) && gap_ratio > 1.0))
      throw std::invalid_argument("SampleClock: gap_ratio must be finite and > 1");
    max_gap_ = max_gap_s;
    gap_ratio_ = gap_ratio;
    reset();
  }
  /// Forgets every stamp, the median and the counters.
  void reset() {
    have_stamp_ = false;
    stamp_ = 0.0;
    dt_ = 0.0;
    last_ = Step::kFirst;
    clear_median();
    accepted_ = gaps_ = long_gaps_ = repeated_ = backward_ = non_finite_ = 0;
    missing_ = 0;
  }

  /// Classifies `stamp` (s) and, if accepted, makes it the clock's current stamp.
  Step tick(double stamp) {
    // The common case first: a regular dt (a NaN stamp fails every comparison).
    const double dt = stamp - stamp_;
    if (have_stamp_ && dt > 0.0 && dt <= regular_max_) {
      stamp_ = stamp;
      dt_ = dt;
      ++accepted_;
      consecutive_gaps_ = 0;
      push_median(dt);
      return last_ = Step::kRegular;
    }
    return classify(stamp);
  }

  /// The value a dt has inside the median window: rounded to 28 significant bits (relative
  /// spacing 2⁻²⁷ ≈ 7.5e-9). The stamps of a regular log differ in their last bits (decimal text
  /// and t = k·T both round), which this absorbs, so that a regular log keeps the same value in
  /// the window and the median costs one comparison per tick. Exact for values with ≤ 28
  /// significant bits (multiples of 2⁻²⁰ s below 256 s, for instance).
  static double quantize(double dt) {
    constexpr std::uint64_t kLow = (std::uint64_t{1} << 25) - 1;  // 53 − 28 = 25 bits dropped
    const std::uint64_t bits = std::bit_cast<std::uint64_t>(dt);
    return std::bit_cast<double>((bits + (std::uint64_t{1} << 24)) & ~kLow);  // round half up
  }

  /// True for the steps whose stamp was accepted (the node runs its step).
  static constexpr bool accepted(Step s) { return s <= Step::kLongGap; }
  /// True for the steps that carry a dt to integrate (regular, gap, long gap).
  static constexpr bool has_dt(Step s) {
    return s == Step::kRegular || s == Step::kGap || s == Step::kLongGap;
  }
  /// The classification of the last tick().
  Step last_step() const { return last_; }
  /// dt of the last accepted stamp, s (0 after kFirst).
  double dt() const { return dt_; }
  /// The last accepted stamp, s (0 before any).
  double stamp() const { return stamp_; }
  bool started() const { return have_stamp_; }
  /// Running median of the recent regular dts, s; 0 before any dt was accepted.
  double median_dt() const { return count_ > 0 ? median() : 0.0; }
  bool has_median() const { return count_ > 0; }
  /// Regular dts in the median window (≤ kWindow).
  int median_count() const { return count_; }
  /// A duration in samples of the median dt: max(1, round(seconds / median dt)); 1 before a
  /// median exists (and for seconds ≤ 0 or not finite).
  int samples_for(double seconds) const {
    if (count_ == 0 || !(seconds > 0.0) || !std::isfinite(seconds)) return 1;
    const double n = std::round(seconds / median());
    return n >= 1.0 ? (n < 1e9 ? static_cast<int>(n) : 1000000000) : 1;
  }

  double gap_ratio() const { return gap_ratio_; }
  double max_gap_s() const { return max_gap_; }

  // Counters since construction or reset().
  std::int64_t accepted() const { return accepted_; }
  std::int64_t gaps() const { return gaps_; }            // gap_ratio · median < dt ≤ max_gap_s
  std::int64_t long_gaps() const { return long_gaps_; }  // dt > max_gap_s
  std::int64_t repeated() const { return repeated_; }
  std::int64_t backward() const { return backward_; }
  std::int64_t non_finite() const { return non_finite_; }
  std::int64_t skipped() const { return repeated_ + backward_ + non_finite_; }
  /// Samples missing inside the gaps and long gaps, estimated as Σ (round(dt / median) − 1).
  std::int64_t missing_estimate() const { return missing_; }

  /// Writes the counters into a run-summary report: any type with
  /// `count(std::string name, std::int64_t count, std::string note)` (fusegraph::Report).
  /// Gaps and long gaps are always listed; skipped stamps only when there were any.
  template <class R>
  void report(R& r, const std::string& prefix = {}) const {
    r.count(prefix + "stamp gaps", gaps_,
            "dt > " + number(gap_ratio_) + " × median dt " + number(median_dt() * 1e3) +
                " ms; bridged with the actual dt (≈ " + std::to_string(missing_) +
                " samples missing)");
    r.count(prefix + "long stamp gaps", long_gaps_,
            "dt > max_gap_s = " + number(max_gap_) + " s; re-acquired");
    if (repeated_ > 0) r.count(prefix + "stamps repeated", repeated_, "skipped");
    if (backward_ > 0) r.count(prefix + "stamps backward", backward_, "skipped");
    if (non_finite_ > 0) r.count(prefix + "stamps not finite", non_finite_, "skipped");
  }

 private:
  double median() const { return sorted_[(count_ - 1) / 2]; }
  // The largest regular dt: the gap threshold, never above max_gap_s (before any median:
  // max_gap_s).
  void update_regular_max() {
    regular_max_ = count_ > 0 ? std::min(max_gap_, gap_ratio_ * median()) : max_gap_;
  }
  // Every stamp that is not regular (tick() took the common case already).
  Step classify(double stamp) {
    if (!std::isfinite(stamp)) {
      ++non_finite_;
      return last_ = Step::kNonFinite;
    }
    if (!have_stamp_) {
      have_stamp_ = true;
      stamp_ = stamp;
      dt_ = 0.0;
      ++accepted_;
      return last_ = Step::kFirst;
    }
    const double dt = stamp - stamp_;
    if (dt == 0.0) {
      ++repeated_;
      return last_ = Step::kRepeated;
    }
    if (dt < 0.0) {
      ++backward_;
      return last_ = Step::kBackward;
    }
    stamp_ = stamp;
    dt_ = dt;
    ++accepted_;
    if (dt > max_gap_) {
      ++long_gaps_;
      if (count_ > 0) missing_ += estimated_missing(dt);
      return last_ = Step::kLongGap;
    }
    // dt > gap_ratio · median here (and a median exists: regular_max_ = max_gap_ without one).
    ++gaps_;
    missing_ += estimated_missing(dt);
    if (++consecutive_gaps_ >= kRestartGaps) {  // the rate itself has dropped
      clear_median();
      push_median(dt);
    }
    return last_ = Step::kGap;
  }
  void clear_median() {
    count_ = head_ = 0;
    consecutive_gaps_ = 0;
    std::fill(sorted_, sorted_ + kWindow, HUGE_VAL);
    update_regular_max();
  }
  std::int64_t estimated_missing(double dt) const {
    const double n = std::round(dt / median()) - 1.0;
    return n > 0.0 ? (n < 1e15 ? static_cast<std::int64_t>(n) : 0) : 0;
  }
  static std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
  }
  // Number of sorted values below x (the insertion index). The unused entries hold +∞, so the
  // loop has a fixed length and no branch (the compiler vectorises it).
  int rank(double x) const {
    int r = 0;
    for (int i = 0; i < kWindow; ++i) r += sorted_[i] < x ? 1 : 0;
    return r;
  }
  void push_median(double raw_dt) {
    const double dt = quantize(raw_dt);
    if (count_ < kWindow) {
      const int at = rank(dt);
      std::copy_backward(sorted_ + at, sorted_ + count_, sorted_ + count_ + 1);
      sorted_[at] = dt;
      ring_[head_] = dt;
      head_ = head_ + 1 == kWindow ? 0 : head_ + 1;
      ++count_;
      update_regular_max();
      return;
    }
    const double old = ring_[head_];
    ring_[head_] = dt;
    head_ = head_ + 1 == kWindow ? 0 : head_ + 1;
    if (old == dt) return;       // same value out and in: the sorted window is unchanged
    const int from = rank(old);  // sorted_[from] == old (the first of equal values)
    const int to = rank(dt);
    if (to > from) {  // dt > old: values (from, to) move down by one
      std::copy(sorted_ + from + 1, sorted_ + to, sorted_ + from);
      sorted_[to - 1] = dt;
    } else {  // dt < old: values [to, from) move up by one
      std::copy_backward(sorted_ + to, sorted_ + from, sorted_ + from + 1);
      sorted_[to] = dt;
    }
    update_regular_max();
  }

  double max_gap_ = kDefaultMaxGap;
  double gap_ratio_ = kDefaultGapRatio;
  bool have_stamp_ = false;
  double stamp_ = 0.0;
  double dt_ = 0.0;
  Step last_ = Step::kFirst;
  double ring_[kWindow] = {};    // regular dts in arrival order (head_ = the oldest when full)
  double sorted_[kWindow] = {};  // the same values, ascending (first count_ entries), then +∞
  int count_ = 0, head_ = 0;
  double regular_max_ = kDefaultMaxGap;  // dt ≤ this is regular (see update_regular_max)
  int consecutive_gaps_ = 0;
  std::int64_t accepted_ = 0, gaps_ = 0, long_gaps_ = 0, repeated_ = 0, backward_ = 0,
               non_finite_ = 0, missing_ = 0;
};

}  // namespace fusegraph
