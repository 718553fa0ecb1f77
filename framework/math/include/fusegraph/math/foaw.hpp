// First-order adaptive windowing (FOAW) velocity estimator, ALGORITHM §4.2
// [L: Janabi-Sharifi, Hayward & Chen 2000; Sinclair's reference code].
//
// The slope of a sampled signal over the longest window (n ≤ N) whose samples all stay within a
// band ±d of a line anchored at the newest sample. Multichannel: all C channels share one window
// length, the first n at which *any* channel fails the band test ends the search, so the window
// is n = min(n_1, ..., n_C) (ALGORITHM §4.2 "use n = min(n_1, n_2) for both axes") and every
// channel's slope is its own fit over that window.
//
//   fusegraph::FoawRing<2> ring(100);                // capacity N + 1 samples, allocated here only
//   ring.push(theta_a);                              // no allocation per sample
//   auto est = fusegraph::foaw_estimate(ring, {.fit = FoawFit::kBest, .band = d, .max_window = 100,
//                                              .period = 1.0 / 200.0});
//   // est.slope (units of y per second), est.window (n, samples; 0 = no estimate yet)
//
// Two forms with identical results (tested against each other):
//   foaw_estimate            O(N) per sample: running intersection of the admissible slope
//                            intervals I_j = [(y0 − yj − d)/(jT), (y0 − yj + d)/(jT)] and running
//                            sums Σy, Σi·y for the best-fit slope (ALGORITHM §4.2 "Cost").
//   foaw_estimate_quadratic  the plain O(N²) pseudo-code of ALGORITHM §4.2, for tests.
// window_slope(ring, n, fit, T) is the slope of any buffered signal over a given window: the
// window-consistent drift measurement of ALGORITHM §5.4 (y_d = slope_n(φ_g − θ_a)).
//
// Conventions: y[0] is the newest sample, y[i] = y_{k−i}; time of y[i] is −i·T, so the slope is
// dy/dt (a rising signal gives a positive slope). Best fit: least-squares slope, band test
// against the line with that slope anchored at y[0] (the default of §4.2).
// Invariants: 0 ≤ window ≤ min(N, size − 1); window = 0 iff fewer than 2 samples.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace fusegraph {

enum class FoawFit { kEnd, kBest };

/// A fixed-capacity ring of C-channel samples; index 0 is the newest. Every window [0, n] is
/// contiguous in memory (each sample is stored twice), so scans need no modulo.
template <int C>
class FoawRing {
 public:
  using Sample = Eigen::Matrix<double, C, 1>;

  FoawRing() = default;
  /// Capacity in samples (= N + 1 for a window cap N). Allocates once.
  explicit FoawRing(int capacity) { resize(capacity); }
  void resize(int capacity) {
    if (capacity < 2) throw std::invalid_argument("FoawRing: capacity must be at least 2");
    capacity_ = capacity;
    data_.assign(static_cast<std::size_t>(2 * capacity), Sample::Zero());
    // Reciprocal tables (so that the O(N) scan needs no division): 1/n and 6/(n(n+1)(n+2)).
    inv_n_.assign(static_cast<std::size_t>(capacity), 0.0);
    inv_best_.assign(static_cast<std::size_t>(capacity), 0.0);
    for (int n = 1; n < capacity; ++n) {
      const double dn = n;
      inv_n_[n] = 1.0 / dn;
      inv_best_[n] = 6.0 / (dn * (dn + 1.0) * (dn + 2.0));
    }
    clear();
  }
  void clear() {
    head_ = 0;
    size_ = 0;
  }
  void push(const Sample& y) {
    head_ = (head_ == 0 ? capacity_ : head_) - 1;
    data_[head_] = y;
    data_[head_ + capacity_] = y;
    if (size_ < capacity_) ++size_;
  }
  /// Sample i (0 = newest); requires i < size().
  const Sample& operator[](int i) const {
    assert(i >= 0 && i < size_);
    return data_[head_ + i];
  }
  /// Pointer to sample 0; samples 0..size()-1 follow contiguously.
  const Sample* newest() const { return data_.data() + head_; }
  int size() const { return size_; }
  int capacity() const { return capacity_; }
  /// 1/n and the best-fit factor 6/(n(n+1)(n+2)) for 1 ≤ n < capacity().
  const double* inverse_n() const { return inv_n_.data(); }
  const double* inverse_best() const { return inv_best_.data(); }

 private:
  std::vector<Sample> data_;
  std::vector<double> inv_n_, inv_best_;
  int capacity_ = 0;
  int head_ = 0;
  int size_ = 0;
};

template <int C>
struct FoawOptions {
  FoawFit fit = FoawFit::kBest;
  Eigen::Matrix<double, C, 1> band =
      Eigen::Matrix<double, C, 1>::Constant(7.5e-3);  // d, units of y
  int max_window = 100;                               // N, samples
  double period = 1.0 / 200.0;                        // T, s
};

template <int C>
struct FoawEstimate {
  Eigen::Matrix<double, C, 1> slope = Eigen::Matrix<double, C, 1>::Zero();  // units of y per s
  int window = 0;                                                           // n, samples
};

/// Best-fit denominator T·n(n+1)(n+2)/6 (ALGORITHM §4.2).
inline double foaw_best_fit_denominator(int n, double period) {
  const double dn = n;
  return period * dn * (dn + 1.0) * (dn + 2.0) / 6.0;
}

/// Slope of ring samples 0..n with the given fit (ALGORITHM §4.2 formulas, §5.4 y_d). O(n) for
/// the best fit, O(1) for the end fit. Requires 1 ≤ n < ring.size().
template <int C>
Eigen::Matrix<double, C, 1> window_slope(const FoawRing<C>& ring, int n, FoawFit fit,
                                         double period) {
  assert(n >= 1 && n < ring.size());
  const auto* y = ring.newest();
  if (fit == FoawFit::kEnd) return (y[0] - y[n]) / (n * period);
  Eigen::Matrix<double, C, 1> s0 = Eigen::Matrix<double, C, 1>::Zero();
  Eigen::Matrix<double, C, 1> s1 = Eigen::Matrix<double, C, 1>::Zero();
  for (int i = 0; i <= n; ++i) {
    s0 += y[i];
    s1 += static_cast<double>(i) * y[i];
  }
  return (static_cast<double>(n) * s0 - 2.0 * s1) / foaw_best_fit_denominator(n, period);
}

/// FOAW, O(N) per call: running intersection of the admissible slope intervals (§4.2 "Cost").
/// Same result as foaw_estimate_quadratic, decision for decision.
template <int C>
FoawEstimate<C> foaw_estimate(const FoawRing<C>& ring, const FoawOptions<C>& opt) {
  using Vec = Eigen::Matrix<double, C, 1>;
  FoawEstimate<C> out;
  const int n_max = std::min(opt.max_window, ring.size() - 1);
  if (n_max < 1) return out;
  const auto* y = ring.newest();
  const Vec& y0 = y[0];
  const double* inv_n = ring.inverse_n();
  const double* inv_best = ring.inverse_best();
  const double inv_t = 1.0 / opt.period;
  const bool best = opt.fit == FoawFit::kBest;
  const double inf = std::numeric_limits<double>::infinity();
  Vec lo = Vec::Constant(-inf), hi = Vec::Constant(inf);  // ∩ I_j over j = 1..n−1
  // Running sums of the differences d_i = y0 − y_i: Σ(n − 2i)·y_i = −Σ(n − 2i)·d_i because
  // Σ_{i=0..n}(n − 2i) = 0; differences avoid cancellation when |y| ≫ the window's spread.
  Vec s0 = Vec::Zero(), s1 = Vec::Zero();  // Σ_{i≤n} d_i, Σ_{i≤n} i·d_i
  Vec d_prev = Vec::Zero();                // d_{n−1}
  for (int n = 1; n <= n_max; ++n) {
    if (n >= 2) {  // add I_{n−1} = [(d_{n−1} − d)/((n−1)T), (d_{n−1} + d)/((n−1)T)]
      const double scale = inv_n[n - 1] * inv_t;
      lo = lo.cwiseMax(((d_prev - opt.band) * scale).eval());
      hi = hi.cwiseMin(((d_prev + opt.band) * scale).eval());
    }
    const Vec dn = y0 - y[n];
    s0 += dn;
    s1 += static_cast<double>(n) * dn;
    const Vec b = best ? Vec((2.0 * s1 - static_cast<double>(n) * s0) * (inv_best[n] * inv_t))
                       : Vec(dn * (inv_n[n] * inv_t));
    if (n >= 2 && ((b.array() < lo.array()).any() || (b.array() > hi.array()).any())) break;
    out.slope = b;
    out.window = n;
    d_prev = dn;
  }
  return out;
}

/// FOAW exactly as the O(N²) pseudo-code of ALGORITHM §4.2 (reference for tests).
template <int C>
FoawEstimate<C> foaw_estimate_quadratic(const FoawRing<C>& ring, const FoawOptions<C>& opt) {
  using Vec = Eigen::Matrix<double, C, 1>;
  FoawEstimate<C> out;
  const int n_max = std::min(opt.max_window, ring.size() - 1);
  for (int n = 1; n <= n_max; ++n) {
    Vec b;
    if (opt.fit == FoawFit::kBest) {
      Vec num = Vec::Zero();
      for (int i = 0; i <= n; ++i) num += static_cast<double>(n - 2 * i) * ring[i];
      b = num / foaw_best_fit_denominator(n, opt.period);
    } else {
      b = (ring[0] - ring[n]) / (n * opt.period);
    }
    for (int j = 1; j <= n - 1; ++j) {
      const Vec r = (ring[0] - b * (j * opt.period) - ring[j]).cwiseAbs();
      if ((r.array() > opt.band.array()).any()) return out;
    }
    out.slope = b;
    out.window = n;
  }
  return out;
}

/// Slope noise variance factors of ALGORITHM §4.2 / §5.4: var(slope) = c_fit(n)·σ_y².
inline double foaw_slope_variance_factor(FoawFit fit, int n, double period) {
  const double dn = n;
  if (fit == FoawFit::kEnd) return 2.0 / (dn * period * dn * period);
  return 12.0 / (period * period * dn * (dn + 1.0) * (dn + 2.0));
}

}  // namespace fusegraph
