// F2 drift filter, ALGORITHM §5.4 (see drift_filter.hpp).
#include "drift_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fusegraph::hybrid {

void DriftFilter::reset() {
  x_.setZero();
  p_ = config_.p0 * Eigen::Matrix3d::Identity();
  if (config_.state == DriftState::kEulerRate) {
    p_(2, 2) = 0.0;  // unused third state
  }
  off_time_ = 0.0;
  innovation_.setZero();
  s_.setZero();
  gain_.setZero();
  nis_ = 0.0;
  ok_ = true;
  refused_ = 0;
  consistency_refused_ = 0;
  reinflations_ = 0;
  first_refusal_ = std::numeric_limits<double>::quiet_NaN();
}

void DriftFilter::set_initial(const Eigen::Vector3d& body_bias, const Matrix23& e12) {
  if (!body_bias.allFinite()) return;
  if (config_.state == DriftState::kBodyBias) {
    x_ = body_bias;
  } else {
    x_.head<2>() = e12 * body_bias;  // x̂_d,0 = E_12·(mean gyro at rest), §5.4
    x_(2) = 0.0;
  }
}

void DriftFilter::predict(bool gamma_f, bool qri, double dt) {
  const int n = dimension();
  double inflation = config_.q_d * dt;  // Q = q_d·dt·I
  double forget = 0.0;
  if (!gamma_f) {
    switch (config_.forgetting) {
      case Forgetting::kNone:
        break;
      case Forgetting::kSeed:  // Q_F = σ_f² I, ALGORITHM §5.4 [S]
        forget = config_.sigma_f * config_.sigma_f;
        break;
      case Forgetting::kMild:  // Q_F = q_dyn·T·L_off·I = q_dyn·T_off·I, ALGORITHM §5.4 [E]
        forget = config_.mild_factor * config_.q_d * off_time_;
        break;
    }
  }
  off_time_ = qri ? 0.0 : off_time_ + dt;
  for (int i = 0; i < n; ++i) {
    double add = inflation;
    if (forget > 0.0) {
      // Bounded inflation (ALGORITHM §13.5): never push P_ii above p_max through forgetting.
      const double room = std::max(0.0, config_.p_max - p_(i, i) - inflation);
      add += std::min(forget, room);
    }
    p_(i, i) += add;
  }
}

bool DriftFilter::update(const Eigen::Vector2d& y_d, const Eigen::Matrix2d& r_d,
                         const Matrix23& e12, double stamp) {
  const Eigen::Vector3d x_prior = x_;
  const Eigen::Matrix3d p_prior = p_;
  if (config_.state == DriftState::kEulerRate) {
    Eigen::Vector2d x = x_.head<2>();
    Eigen::Matrix2d p = p_.topLeftCorner<2, 2>();
    ok_ = ws2_.update(x, p, y_d, Eigen::Matrix2d::Identity(), r_d);
    innovation_ = ws2_.innovation();
    s_ = ws2_.S();
    if (ok_) {
      x_.head<2>() = x;
      p_.topLeftCorner<2, 2>() = p;
      gain_.topRows<2>() = ws2_.gain();
      gain_.row(2).setZero();
      nis_ = ws2_.nis();
    }
  } else {
    ok_ = ws3_.update(x_, p_, y_d, e12, r_d);
    innovation_ = ws3_.innovation();
    s_ = ws3_.S();
    if (ok_) {
      gain_ = ws3_.gain();
      nis_ = ws3_.nis();
    }
  }
  if (!ok_) {
    ++refused_;
    nis_ = 0.0;
    return ok_;
  }
  // Consistency guard (see the header): an innovation far outside S, or a bias no MEMS gyro has.
  const bool consistent =
      !(nis_ > config_.nis_max) && !(x_.head(dimension()).cwiseAbs().maxCoeff() > config_.bias_max);
  if (consistent) {
    first_refusal_ = std::numeric_limits<double>::quiet_NaN();
    return ok_;
  }
  x_ = x_prior;
  p_ = p_prior;
  gain_.setZero();
  ok_ = false;
  ++consistency_refused_;
  if (std::isnan(first_refusal_)) first_refusal_ = stamp;
  if (stamp - first_refusal_ >= config_.reinflate_s) {
    // Refused for so long that the state, not the data, is what is inconsistent: re-learn.
    p_ = config_.p0 * Eigen::Matrix3d::Identity();
    if (config_.state == DriftState::kEulerRate) p_(2, 2) = 0.0;
    first_refusal_ = std::numeric_limits<double>::quiet_NaN();
    ++reinflations_;
  }
  return ok_;
}

}  // namespace fusegraph::hybrid
