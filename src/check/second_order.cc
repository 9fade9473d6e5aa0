#include "src/check/second_order.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ttc {

ReducedCurvature ReducedHessianCurvature(const ActiveConstraints& rows,
                                         const std::vector<int>& active,
                                         const Eigen::SparseMatrix<double>& hessian,
                                         double negative_tolerance) {
  const auto start = std::chrono::steady_clock::now();
  const int n = static_cast<int>(rows.columns.size());
  if (static_cast<int>(active.size()) != rows.rows || hessian.rows() != n ||
      hessian.cols() != n)
    throw std::invalid_argument("reduced curvature: sizes do not match");
  ReducedCurvature out;
  out.columns = n;
  std::vector<int> held;
  for (int r = 0; r < rows.rows; ++r)
    if (active[r] != 0) held.push_back(r);
  out.active_rows = static_cast<int>(held.size());
  // J_A^T, dense (columns x held rows); its full QR gives Z as Q's trailing columns.
  Eigen::MatrixXd jt = Eigen::MatrixXd::Zero(n, out.active_rows);
  for (int i = 0; i < out.active_rows; ++i) {
    const int r = held[i];
    for (int k = rows.row_start[r]; k < rows.row_start[r + 1]; ++k)
      jt(rows.column[k], i) += rows.value[k];
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(jt);
  out.rank = static_cast<int>(qr.rank());
  out.dimension = n - out.rank;
  if (out.dimension == 0) {
    out.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
  }
  const Eigen::MatrixXd q = qr.householderQ();
  const Eigen::MatrixXd z = q.rightCols(out.dimension);
  const Eigen::MatrixXd hz = hessian * z;
  Eigen::MatrixXd reduced = z.transpose() * hz;
  reduced = 0.5 * (reduced + reduced.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(reduced);
  if (eigen.info() != Eigen::Success)
    throw std::runtime_error("reduced curvature: the eigenvalues did not converge");
  const Eigen::VectorXd& values = eigen.eigenvalues();  // increasing
  out.smallest = values[0];
  out.largest = values[out.dimension - 1];
  const double floor =
      -negative_tolerance *
      std::max(1.0, std::max(std::abs(out.smallest), std::abs(out.largest)));
  for (int i = 0; i < out.dimension; ++i)
    if (values[i] < floor) ++out.negative;
  const Eigen::VectorXd d = z * eigen.eigenvectors().col(0);
  out.direction.assign(d.data(), d.data() + n);
  out.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::string DescribeCurvature(const ReducedCurvature& c) {
  char b[400];
  std::snprintf(b, sizeof b,
                "second order: reduced Hessian over a %d-dimensional tangent space (%d "
                "columns, %d active rows of rank %d): eigenvalues %.3e to %.3e, %d "
                "negative, %.1f s",
                c.dimension, c.columns, c.active_rows, c.rank, c.smallest, c.largest,
                c.negative, c.seconds);
  return b;
}

}  // namespace ttc
