#include "fusegraph/sim/trajectory.hpp"

namespace fusegraph::sim {

Eigen::Vector3d body_rate_from_derivative(const Eigen::Quaterniond& q,
                                          const Eigen::Quaterniond& q_dot) {
  // q̇ = ½ q ⊗ [0, ω_b]  ⇒  ω_b = 2·vec(q* ⊗ q̇) for unit q.
  const Eigen::Quaterniond p = q.conjugate() * q_dot;
  return 2.0 * p.vec();
}

}  // namespace fusegraph::sim
