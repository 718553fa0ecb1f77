// FOAW over stamped samples (ALGORITHM §4.2, §5.4): the line fits of fusegraph/foaw.hpp over the
// true sample times when the stamps are irregular (jitter, dropped samples), and the fast
// uniform-spacing formulas of foaw.hpp when every dt inside the window is the median dt.
//
//   fusegraph::FoawRing<2> values(cap);   fusegraph::StampRing stamps(cap);   // same capacity
//   values.push(theta_a);                                                      // always together
//   stamps.push(clock.stamp(), uniform_spacing(clock.dt(), clock.median_dt()));
//   FoawOptions<2> opt{.fit = FoawFit::kBest, .band = d, .max_window = clock.samples_for(0.5),
//                      .period = clock.median_dt()};
//   FoawEstimate<2> est = foaw_estimate(values, stamps, opt);
//
// With τ_i = t_0 − t_i (> 0, newest first) and d_i = y_0 − y_i:
//   end fit   b_n = d_n / τ_n
//   best fit  b_n = ((n+1)·Σ τ_i d_i − Σ τ_i · Σ d_i) / ((n+1)·Σ τ_i² − (Σ τ_i)²)   (i = 0..n)
//             (the least-squares slope of y against t; for τ_i = i·T it is the §4.2 formula)
//   band test |d_j − b·τ_j| ≤ d for j = 1..n−1, i.e. b ∈ ∩_j [(d_j − d)/τ_j, (d_j + d)/τ_j]
//   (the line anchored at the newest sample, as in foaw.hpp), O(N) per call by the running
//   intersection, same decisions as the plain O(N²) form foaw_estimate_quadratic (tested).
// Slope variance for white noise σ² on y (ALGORITHM §4.2): end 2σ²/τ_n², best
// σ²·(n+1)/((n+1)Στ² − (Στ)²); both reduce to foaw_slope_variance_factor() for τ_i = i·T.
//
// A window is "uniform" when every dt inside it was pushed with uniform = true (the caller
// says so: |dt − median dt| ≤ kUniformTolerance·median dt); it then takes the foaw.hpp path with
// T = opt.period, whose result differs from the stamped formulas only by that tolerance.
// Invariants: stamps strictly increase (the caller pushes only accepted SampleClock stamps);
// values and stamps have the same size. No allocation after resize().
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "fusegraph/math/foaw.hpp"

namespace fusegraph {

/// |dt − median dt| ≤ this × median dt counts as uniform spacing (rounding of text stamps).
inline constexpr double kUniformTolerance = 1e-6;

/// True when dt is the median dt to within kUniformTolerance.
inline bool uniform_spacing(double dt, double median_dt) {
  return std::abs(dt - median_dt) <= kUniformTolerance * median_dt;
}

/// The stamps of a FoawRing's samples, newest first, contiguous like FoawRing's values.
class StampRing {
 public:
  StampRing() = default;
  explicit StampRing(int capacity) { resize(capacity); }
  void resize(int capacity) {
    if (capacity < 2) throw std::invalid_argument("StampRing: capacity must be at least 2");
    capacity_ = capacity;
    data_.assign(static_cast<std::size_t>(2 * capacity), 0.0);
    clear();
  }
  void clear() {
    head_ = 0;
    size_ = 0;
    uniform_run_ = 0;
  }
  /// `uniform`: the dt from the previous sample to this one is the median dt (ignored for the
  /// first sample after clear()).
  void push(double stamp, bool uniform) {
    uniform_run_ = size_ == 0 ? 0 : (uniform ? std::min(uniform_run_ + 1, capacity_) : 0);
    head_ = (head_ == 0 ? capacity_ : head_) - 1;
    data_[head_] = stamp;
    data_[head_ + capacity_] = stamp;
    if (size_ < capacity_) ++size_;
  }
  double operator[](int i) const {
    assert(i >= 0 && i < size_);
    return data_[head_ + i];
  }
  const double* newest() const { return data_.data() + head_; }
  int size() const { return size_; }
  int capacity() const { return capacity_; }
  /// Every dt among samples 0..n is uniform.
  bool uniform(int n) const { return n <= uniform_run_; }

 private:
  std::vector<double> data_;
  int capacity_ = 0, head_ = 0, size_ = 0;
  int uniform_run_ = 0;  // the newest dts that are uniform, counted from sample 0
};

namespace detail {
// Running least-squares sums over i = 0..n of τ_i and d_i (τ_0 = d_0 = 0).
template <int C>
struct StampedSums {
  using Vec = Eigen::Matrix<double, C, 1>;
  double s_t = 0.0, s_tt = 0.0;
  Vec s_d = Vec::Zero(), s_td = Vec::Zero();
  void add(double tau, const Vec& d) {
    s_t += tau;
    s_tt += tau * tau;
    s_d += d;
    s_td += tau * d;
  }
  // Least-squares slope over i = 0..n (n + 1 points).
  Vec slope(int n) const {
    const double m = n + 1.0;
    return (m * s_td - s_t * s_d) / (m * s_tt - s_t * s_t);
  }
  // (n + 1)/((n + 1)Στ² − (Στ)²): var(best-fit slope) / σ².
  double best_variance_factor(int n) const {
    const double m = n + 1.0;
    return m / (m * s_tt - s_t * s_t);
  }
};
}  // namespace detail

/// FOAW over stamped samples, O(N) per call (see the header comment). opt.period is the median
/// dt used for uniform windows. Windows are capped by opt.max_window samples and by `max_span`
/// seconds (t_0 − t_n ≤ max_span; with dropped samples the time cap is the one that binds).
template <int C>
FoawEstimate<C> foaw_estimate(const FoawRing<C>& ring, const StampRing& stamps,
                              const FoawOptions<C>& opt,
                              double max_span = std::numeric_limits<double>::infinity()) {
  using Vec = Eigen::Matrix<double, C, 1>;
  assert(ring.size() == stamps.size());
  const int n_max = std::min(opt.max_window, ring.size() - 1);
  if (n_max < 1) return {};
  if (stamps.uniform(n_max)) {  // τ_n = n·T: the time cap is a sample cap
    if (opt.period * n_max <= max_span) return foaw_estimate(ring, opt);
    FoawOptions<C> capped = opt;
    capped.max_window = static_cast<int>(std::floor(max_span / opt.period));
    return capped.max_window >= 1 ? foaw_estimate(ring, capped) : FoawEstimate<C>{};
  }
  FoawEstimate<C> out;
  const auto* y = ring.newest();
  const double* t = stamps.newest();
  const Vec& y0 = y[0];
  const bool best = opt.fit == FoawFit::kBest;
  const double inf = std::numeric_limits<double>::infinity();
  Vec lo = Vec::Constant(-inf), hi = Vec::Constant(inf);  // ∩ I_j over j = 1..n−1
  detail::StampedSums<C> sums;
  Vec d_prev = Vec::Zero();
  double inv_tau_prev = 0.0;
  for (int n = 1; n <= n_max; ++n) {
    if (n >= 2) {  // add I_{n−1} = [(d_{n−1} − d)/τ_{n−1}, (d_{n−1} + d)/τ_{n−1}]
      lo = lo.cwiseMax(((d_prev - opt.band) * inv_tau_prev).eval());
      hi = hi.cwiseMin(((d_prev + opt.band) * inv_tau_prev).eval());
    }
    const double tau = t[0] - t[n];
    if (tau > max_span) break;
    const double inv_tau = 1.0 / tau;
    const Vec dn = y0 - y[n];
    sums.add(tau, dn);
    const Vec b = best ? sums.slope(n) : Vec(dn * inv_tau);
    if (n >= 2 && ((b.array() < lo.array()).any() || (b.array() > hi.array()).any())) break;
    out.slope = b;
    out.window = n;
    d_prev = dn;
    inv_tau_prev = inv_tau;
  }
  return out;
}

/// FOAW over stamped samples as the plain O(N²) pseudo-code of ALGORITHM §4.2 (tests).
template <int C>
FoawEstimate<C> foaw_estimate_quadratic(const FoawRing<C>& ring, const StampRing& stamps,
                                        const FoawOptions<C>& opt,
                                        double max_span = std::numeric_limits<double>::infinity()) {
  using Vec = Eigen::Matrix<double, C, 1>;
  FoawEstimate<C> out;
  const int n_max = std::min(opt.max_window, ring.size() - 1);
  for (int n = 1; n <= n_max; ++n) {
    if (stamps[0] - stamps[n] > max_span) return out;
    Vec b;
    if (opt.fit == FoawFit::kBest) {  // least squares of y_i against t_i, i = 0..n
      double mt = 0.0;
      Vec my = Vec::Zero();
      for (int i = 0; i <= n; ++i) {
        mt += stamps[i];
        my += ring[i];
      }
      mt /= n + 1.0;
      my /= n + 1.0;
      double sxx = 0.0;
      Vec sxy = Vec::Zero();
      for (int i = 0; i <= n; ++i) {
        sxx += (stamps[i] - mt) * (stamps[i] - mt);
        sxy += (stamps[i] - mt) * (ring[i] - my);
      }
      b = sxy / sxx;
    } else {
      b = (ring[0] - ring[n]) / (stamps[0] - stamps[n]);
    }
    for (int j = 1; j <= n - 1; ++j) {
      const Vec r = (ring[0] - b * (stamps[0] - stamps[j]) - ring[j]).cwiseAbs();
      if ((r.array() > opt.band.array()).any()) return out;
    }
    out.slope = b;
    out.window = n;
  }
  return out;
}

/// Slope of samples 0..n over their stamps (ALGORITHM §5.4 y_d = slope_n(e)); `period` is the
/// median dt used when the window is uniform. Requires 1 ≤ n < ring.size().
template <int C>
Eigen::Matrix<double, C, 1> window_slope(const FoawRing<C>& ring, const StampRing& stamps, int n,
                                         FoawFit fit, double period) {
  assert(n >= 1 && n < ring.size() && ring.size() == stamps.size());
  if (stamps.uniform(n)) return window_slope(ring, n, fit, period);
  const auto* y = ring.newest();
  const double* t = stamps.newest();
  if (fit == FoawFit::kEnd) return (y[0] - y[n]) / (t[0] - t[n]);
  detail::StampedSums<C> sums;
  for (int i = 1; i <= n; ++i) sums.add(t[0] - t[i], (y[0] - y[i]).eval());
  return sums.slope(n);
}

/// var(slope over samples 0..n) / σ² for white noise σ² on y (ALGORITHM §4.2, §5.4 c_fit).
inline double foaw_slope_variance_factor(const StampRing& stamps, int n, FoawFit fit,
                                         double period) {
  assert(n >= 1 && n < stamps.size());
  if (stamps.uniform(n)) return foaw_slope_variance_factor(fit, n, period);
  const double* t = stamps.newest();
  if (fit == FoawFit::kEnd) {
    const double span = t[0] - t[n];
    return 2.0 / (span * span);
  }
  detail::StampedSums<1> sums;
  for (int i = 1; i <= n; ++i) sums.add(t[0] - t[i], Eigen::Matrix<double, 1, 1>::Zero());
  return sums.best_variance_factor(n);
}

/// Time spanned by samples 0..n, s (n·period when uniform).
inline double window_span(const StampRing& stamps, int n, double period) {
  assert(n >= 0 && n < stamps.size());
  return stamps.uniform(n) ? n * period : stamps[0] - stamps[n];
}

}  // namespace fusegraph
