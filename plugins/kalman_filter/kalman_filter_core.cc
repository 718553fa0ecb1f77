// Size dispatch of the kalman_filter node's arithmetic (see kalman_filter_core.hpp).
#include "kalman_filter_core.hpp"

#include <memory>

namespace fusegraph::kalman_filter {

namespace {

template <int N, int M>
std::unique_ptr<FilterCore> make_sized(const Eigen::MatrixXd& phi, const Eigen::MatrixXd& gamma,
                                       const Eigen::MatrixXd& h, const Eigen::MatrixXd& d_mat,
                                       const Eigen::MatrixXd& q, const Eigen::MatrixXd& r) {
  return std::make_unique<SizedFilterCore<N, M>>(phi, gamma, h, d_mat, q, r);
}

template <int M>
std::unique_ptr<FilterCore> by_states(int n, const Eigen::MatrixXd& phi,
                                      const Eigen::MatrixXd& gamma, const Eigen::MatrixXd& h,
                                      const Eigen::MatrixXd& d_mat, const Eigen::MatrixXd& q,
                                      const Eigen::MatrixXd& r) {
  switch (n) {
    case 1:
      return make_sized<1, M>(phi, gamma, h, d_mat, q, r);
    case 2:
      return make_sized<2, M>(phi, gamma, h, d_mat, q, r);
    case 3:
      return make_sized<3, M>(phi, gamma, h, d_mat, q, r);
    case 4:
      return make_sized<4, M>(phi, gamma, h, d_mat, q, r);
    case 5:
      return make_sized<5, M>(phi, gamma, h, d_mat, q, r);
    case 6:
      return make_sized<6, M>(phi, gamma, h, d_mat, q, r);
    default:
      return nullptr;
  }
}

}  // namespace

std::unique_ptr<FilterCore> make_filter_core(const Eigen::MatrixXd& phi,
                                             const Eigen::MatrixXd& gamma, const Eigen::MatrixXd& h,
                                             const Eigen::MatrixXd& d_mat, const Eigen::MatrixXd& q,
                                             const Eigen::MatrixXd& r, bool dynamic) {
  std::unique_ptr<FilterCore> core;
  const int n = static_cast<int>(phi.rows()), m = static_cast<int>(h.rows());
  if (!dynamic) {
    if (m == 1) core = by_states<1>(n, phi, gamma, h, d_mat, q, r);
    if (m == 2) core = by_states<2>(n, phi, gamma, h, d_mat, q, r);
  }
  if (!core) core = make_sized<Eigen::Dynamic, Eigen::Dynamic>(phi, gamma, h, d_mat, q, r);
  return core;
}

}  // namespace fusegraph::kalman_filter
