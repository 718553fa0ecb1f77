// Params::matrix: matrices from YAML (list of rows, scalar·I, or a flat vector) and their checks.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>

#include "fusegraph/params.hpp"
#include "params_state.hpp"

namespace fusegraph {

Eigen::MatrixXd Params::matrix(std::string_view key, std::string_view description,
                               const MatrixCheck& check, const std::optional<Eigen::MatrixXd>& def,
                               std::string_view unit) const {
  std::string shape = "matrix";
  if (check.rows > 0 && check.cols > 0) {
    shape += " " + std::to_string(check.rows) + "x" + std::to_string(check.cols);
  }
  if (check.spd) shape += ", SPD";
  record(state_->root, state_->doc_prefix,
         {std::string(key), shape, def ? "(given)" : "", std::string(unit),
          std::string(description), !def.has_value()});
  auto v = find(key);
  if (!v) {
    if (def) return *def;
    if (describing()) return Eigen::MatrixXd();
    fail(key, "required matrix is missing");
  }
  Eigen::MatrixXd m;
  if (v->kind == ConfigNode::Kind::kScalar) {
    const double s = as_number(*this, v, key);
    const int n = check.rows > 0 ? check.rows : 1;
    const bool square = check.square || check.symmetric || check.spd || check.spsd ||
                        (check.rows > 0 && check.rows == check.cols);
    m = square ? Eigen::MatrixXd(s * Eigen::MatrixXd::Identity(n, n))
               : Eigen::MatrixXd::Constant(n, check.cols > 0 ? check.cols : 1, s);
  } else if (v->kind == ConfigNode::Kind::kSequence) {
    const auto& rows = v->items;
    const bool nested = !rows.empty() && rows[0]->kind == ConfigNode::Kind::kSequence;
    if (!nested) {
      m.resize(static_cast<Eigen::Index>(rows.size()), 1);
      for (size_t i = 0; i < rows.size(); ++i)
        m(static_cast<Eigen::Index>(i), 0) = as_number(*this, rows[i], key);
    } else {
      const size_t cols = rows[0]->items.size();
      m.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols));
      for (size_t i = 0; i < rows.size(); ++i) {
        if (rows[i]->kind != ConfigNode::Kind::kSequence || rows[i]->items.size() != cols) {
          throw ConfigError(rows[i]->where, qualified(state_->scope, key),
                            "row " + std::to_string(i + 1) + " does not have " +
                                std::to_string(cols) + " entries");
        }
        for (size_t j = 0; j < cols; ++j) {
          m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
              as_number(*this, rows[i]->items[j], key);
        }
      }
    }
  } else {
    fail(key, std::string("expected a matrix (list of rows), got ") + v->kind_name());
  }
  if (!m.allFinite()) fail(key, "matrix has a non-finite entry");
  if ((check.rows > 0 && m.rows() != check.rows) || (check.cols > 0 && m.cols() != check.cols)) {
    fail(key, "expected " + (check.rows > 0 ? std::to_string(check.rows) : "n") + "x" +
                  (check.cols > 0 ? std::to_string(check.cols) : "m") + ", got " +
                  std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  }
  const bool needs_square = check.square || check.symmetric || check.spd || check.spsd;
  if (needs_square && m.rows() != m.cols()) {
    fail(key,
         "matrix must be square, got " + std::to_string(m.rows()) + "x" + std::to_string(m.cols()));
  }
  if (check.symmetric || check.spd || check.spsd) {
    const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
    if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
      fail(key, "matrix is not symmetric");
    }
  }
  if (check.spd) {
    Eigen::LLT<Eigen::MatrixXd> llt(m);
    if (llt.info() != Eigen::Success) fail(key, "matrix is not positive definite");
  }
  if (check.spsd) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
    const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
    if (es.eigenvalues().minCoeff() < -1e-12 * scale) {
      fail(key, "matrix is not positive semi-definite");
    }
  }
  return m;
}

}  // namespace fusegraph
