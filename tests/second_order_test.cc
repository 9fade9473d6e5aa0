// The reduced Hessian's eigenvalues (src/check/second_order.h) on small problems whose
// tangent spaces and curvatures are known.
#include "src/check/second_order.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace ttc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Rows over three columns; row k is the unit row of column `unit[k]`.
ActiveConstraints UnitRows(const std::vector<int>& unit, double* values) {
  ActiveConstraints rows;
  for (int c = 0; c < 3; ++c) rows.columns.push_back({values + c, 1.0, -kInf, kInf});
  rows.row_start = {0};
  for (int c : unit) {
    rows.column.push_back(c);
    rows.value.push_back(1.0);
    rows.row_start.push_back(static_cast<int>(rows.column.size()));
    rows.residual.push_back(0.0);
    rows.lower.push_back(0.0);
    rows.upper.push_back(kInf);
    rows.active.push_back(-1);
    rows.names.push_back("row");
  }
  rows.rows = static_cast<int>(unit.size());
  return rows;
}

Eigen::SparseMatrix<double> Diagonal(double a, double b, double c) {
  Eigen::SparseMatrix<double> h(3, 3);
  h.insert(0, 0) = a;
  h.insert(1, 1) = b;
  h.insert(2, 2) = c;
  return h;
}

// H = diag(1, -2, 3): held on x1 the tangent space is {x0, x2} (eigenvalues 1 and 3, a
// minimum); held on x0 it is {x1, x2} and x1 is a direction of negative curvature.
TEST(ReducedHessianCurvature, FindsTheNegativeCurvatureOnlyInTheTangentSpace) {
  double values[3] = {0, 0, 0};
  const Eigen::SparseMatrix<double> h = Diagonal(1, -2, 3);
  const ReducedCurvature on_x1 = ReducedHessianCurvature(UnitRows({1}, values), {1}, h);
  EXPECT_EQ(on_x1.dimension, 2);
  EXPECT_NEAR(on_x1.smallest, 1, 1e-12);
  EXPECT_NEAR(on_x1.largest, 3, 1e-12);
  EXPECT_EQ(on_x1.negative, 0);
  const ReducedCurvature on_x0 = ReducedHessianCurvature(UnitRows({0}, values), {1}, h);
  EXPECT_EQ(on_x0.dimension, 2);
  EXPECT_NEAR(on_x0.smallest, -2, 1e-12);
  EXPECT_EQ(on_x0.negative, 1);
  ASSERT_EQ(on_x0.direction.size(), 3u);
  EXPECT_NEAR(std::abs(on_x0.direction[1]), 1, 1e-12);
  EXPECT_NEAR(on_x0.direction[0], 0, 1e-12);
}

// Rows flagged inactive are not held; a repeated row counts once in the rank.
TEST(ReducedHessianCurvature, HoldsOnlyActiveRowsAndCountsTheirRank) {
  double values[3] = {0, 0, 0};
  const Eigen::SparseMatrix<double> h = Diagonal(1, -2, 3);
  const ReducedCurvature free_x1 =
      ReducedHessianCurvature(UnitRows({0, 1}, values), {1, 0}, h);
  EXPECT_EQ(free_x1.active_rows, 1);
  EXPECT_EQ(free_x1.negative, 1);
  const ReducedCurvature repeated =
      ReducedHessianCurvature(UnitRows({1, 1}, values), {1, 1}, h);
  EXPECT_EQ(repeated.active_rows, 2);
  EXPECT_EQ(repeated.rank, 1);
  EXPECT_EQ(repeated.dimension, 2);
  EXPECT_EQ(repeated.negative, 0);
  EXPECT_THROW(ReducedHessianCurvature(UnitRows({1}, values), {1, 1}, h),
               std::invalid_argument);
}

}  // namespace
}  // namespace ttc
