#include "src/check/normal_equations.h"

#include <Eigen/OrderingMethods>
#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace ttc {

ceres::CRSMatrix ToCrs(const JacobianStructure& s) {
  ceres::CRSMatrix crs;
  crs.num_rows = s.rows;
  crs.num_cols = s.cols;
  crs.rows.push_back(0);
  for (int r = 0; r < s.rows; ++r) {
    crs.cols.insert(crs.cols.end(), s.columns[r].begin(), s.columns[r].end());
    crs.values.insert(crs.values.end(), s.values[r].begin(), s.values[r].end());
    crs.rows.push_back(static_cast<int>(crs.cols.size()));
  }
  return crs;
}

UpperMatrix NormalMatrixUpper(const ceres::CRSMatrix& jacobian, double radius,
                              double min_diagonal) {
  // Column-compressed J^T is J's CRS arrays reinterpreted; Eigen then forms the product
  // structurally (no pruning of numerical zeros).
  Eigen::Map<const Eigen::SparseMatrix<double, Eigen::ColMajor, int>> jt(
      jacobian.num_cols, jacobian.num_rows, static_cast<int>(jacobian.values.size()),
      jacobian.rows.data(), jacobian.cols.data(), jacobian.values.data());
  const Eigen::SparseMatrix<double, Eigen::ColMajor, int> j = jt.transpose();
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> jtj = jt * j;
  UpperMatrix upper = jtj.triangularView<Eigen::Upper>();
  for (int c = 0; c < upper.cols(); ++c) {
    const double column_norm2 = j.col(c).squaredNorm();
    // coeffRef inserts the diagonal if J's column c is empty.
    upper.coeffRef(c, c) += std::max(column_norm2, min_diagonal) / radius;
  }
  upper.makeCompressed();
  return upper;
}

std::vector<int64_t> CholeskyColumnCounts(const UpperMatrix& upper,
                                          const std::vector<int>& order) {
  const int n = static_cast<int>(upper.cols());
  if (static_cast<int>(order.size()) != n || upper.rows() != n) {
    throw std::invalid_argument("CholeskyColumnCounts: order does not fit the matrix");
  }
  std::vector<int> position(n, -1);  // new index of each original column
  for (int k = 0; k < n; ++k) {
    if (order[k] < 0 || order[k] >= n || position[order[k]] >= 0) {
      throw std::invalid_argument("CholeskyColumnCounts: order is no permutation");
    }
    position[order[k]] = k;
  }
  // Upper triangle of the permuted matrix by (new) column: entries (i, k), i < k, are
  // row k of L's strictly lower part.
  std::vector<std::vector<int>> above(n);
  for (int c = 0; c < n; ++c) {
    for (UpperMatrix::InnerIterator it(upper, c); it; ++it) {
      const int a = position[it.row()], b = position[c];
      if (a == b) continue;
      above[std::max(a, b)].push_back(std::min(a, b));
    }
  }
  std::vector<int> parent(n, -1), mark(n, -1);
  std::vector<int64_t> counts(n, 1);
  for (int k = 0; k < n; ++k) {
    mark[k] = k;
    for (int i : above[k]) {
      // Climb the tree from i, counting L(k, j) != 0 for each new j, until a node this
      // row already reached; a root found on the way becomes a child of k.
      for (int j = i; mark[j] != k; j = parent[j]) {
        mark[j] = k;
        ++counts[j];
        if (parent[j] < 0) {
          parent[j] = k;
          break;
        }
      }
    }
  }
  return counts;
}

int64_t CholeskyFactorNonzeros(const UpperMatrix& upper, const std::vector<int>& order) {
  const std::vector<int64_t> counts = CholeskyColumnCounts(upper, order);
  return std::accumulate(counts.begin(), counts.end(), int64_t{0});
}

double CholeskyFactorFlops(const UpperMatrix& upper, const std::vector<int>& order) {
  double flops = 0;
  for (int64_t c : CholeskyColumnCounts(upper, order)) flops += double(c) * double(c);
  return flops;
}

std::vector<int> AmdOrder(const UpperMatrix& upper) {
  // Eigen's AMD wants the full symmetric pattern.
  const Eigen::SparseMatrix<double, Eigen::ColMajor, int> full =
      upper.selfadjointView<Eigen::Upper>();
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> p;
  Eigen::AMDOrdering<int>()(full, p);
  // Eigen's orderings give P^-1 as SimplicialCholesky uses it: indices()[new] = old.
  return std::vector<int>(p.indices().data(), p.indices().data() + p.size());
}

}  // namespace ttc
