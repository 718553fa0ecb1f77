// The per-sample arithmetic of the kalman_filter node for one pair of sizes (n states, m
// measurements): fixed-size Eigen types for the small models most pipelines use (n ≤ 6, m ≤ 2;
// 3–4× faster than dynamic sizes), dynamic sizes otherwise. The operations are those of
// kalman::KalmanWorkspace (ALGORITHM §4.1, Joseph form) in either case, so both give the same
// numbers to rounding (test_kalman_filter_node checks a fixed-size model against the same model
// run on the dynamic path).
#pragma once

#include <Eigen/Core>
#include <memory>

#include "fusegraph/kalman.hpp"

namespace fusegraph::kalman_filter {

/// The interface the node calls once per sample.
class FilterCore {
 public:
  virtual ~FilterCore() = default;
  virtual void reset(const Eigen::VectorXd& x0, const Eigen::MatrixXd& p0) = 0;
  /// x = Φx (+ Γu when `u` is given), P = ΦPΦᵀ + Q.
  virtual void predict(const Eigen::VectorXd* u) = 0;
  /// Update with y − d (− D u when `u` is given). Returns false if refused.
  virtual bool update(const Eigen::Ref<const Eigen::VectorXd>& y, const Eigen::VectorXd& d,
                      const Eigen::VectorXd* u) = 0;
  virtual void skip() = 0;
  virtual Eigen::Map<const Eigen::VectorXd> state() const = 0;
  virtual Eigen::Map<const Eigen::VectorXd> covariance() const = 0;  // column-major n·n
  virtual Eigen::Map<const Eigen::VectorXd> innovation() const = 0;
  virtual Eigen::Map<const Eigen::VectorXd> innovation_covariance() const = 0;  // m·m
  virtual double nis() const = 0;
};

template <int N, int M>
class SizedFilterCore final : public FilterCore {
 public:
  SizedFilterCore(const Eigen::MatrixXd& phi, const Eigen::MatrixXd& gamma,
                  const Eigen::MatrixXd& h, const Eigen::MatrixXd& d_mat, const Eigen::MatrixXd& q,
                  const Eigen::MatrixXd& r)
      : phi_(phi), gamma_(gamma), h_(h), d_mat_(d_mat), q_(q), r_(r), ws_(phi.rows(), h.rows()) {
    x_.resize(phi.rows());
    p_.resize(phi.rows(), phi.rows());
    y_.resize(h.rows());
  }
  void reset(const Eigen::VectorXd& x0, const Eigen::MatrixXd& p0) override {
    x_ = x0;
    p_ = p0;
  }
  void predict(const Eigen::VectorXd* u) override {
    if (u) {
      ws_.predict(x_, p_, phi_, gamma_, *u, q_);
    } else {
      ws_.predict(x_, p_, phi_, q_);
    }
  }
  bool update(const Eigen::Ref<const Eigen::VectorXd>& y, const Eigen::VectorXd& d,
              const Eigen::VectorXd* u) override {
    y_ = y - d;
    if (u) y_.noalias() -= d_mat_ * *u;
    return ws_.update(x_, p_, y_, h_, r_);
  }
  void skip() override { ws_.skip(); }
  Eigen::Map<const Eigen::VectorXd> state() const override { return {x_.data(), x_.size()}; }
  Eigen::Map<const Eigen::VectorXd> covariance() const override { return {p_.data(), p_.size()}; }
  Eigen::Map<const Eigen::VectorXd> innovation() const override {
    return {ws_.innovation().data(), ws_.innovation().size()};
  }
  Eigen::Map<const Eigen::VectorXd> innovation_covariance() const override {
    return {ws_.S().data(), ws_.S().size()};
  }
  double nis() const override { return ws_.nis(); }

 private:
  Eigen::Matrix<double, N, N> phi_;
  Eigen::Matrix<double, N, Eigen::Dynamic> gamma_;
  Eigen::Matrix<double, M, N> h_;
  Eigen::Matrix<double, M, Eigen::Dynamic> d_mat_;
  Eigen::Matrix<double, N, N> q_;
  Eigen::Matrix<double, M, M> r_;
  Eigen::Matrix<double, N, 1> x_;
  Eigen::Matrix<double, N, N> p_;
  Eigen::Matrix<double, M, 1> y_;
  kalman::KalmanWorkspace<N, M> ws_;
};

/// The core for n states and m measurements: fixed sizes for n ≤ 6, m ≤ 2 unless `dynamic`.
std::unique_ptr<FilterCore> make_filter_core(const Eigen::MatrixXd& phi,
                                             const Eigen::MatrixXd& gamma, const Eigen::MatrixXd& h,
                                             const Eigen::MatrixXd& d_mat, const Eigen::MatrixXd& q,
                                             const Eigen::MatrixXd& r, bool dynamic = false);

}  // namespace fusegraph::kalman_filter
