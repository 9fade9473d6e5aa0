#include "src/check/normal_equations.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <numeric>
#include <random>
#include <set>
#include <utility>

#include "problems/hl20/hl20_guess.h"
#include "problems/hl20/hl20_problem.h"
#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"

namespace ttc {
namespace {

ceres::CRSMatrix RandomCrs(int rows, int cols, double density, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0, 1);
  ceres::CRSMatrix crs;
  crs.num_rows = rows;
  crs.num_cols = cols;
  crs.rows.push_back(0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (u(*rng) < density) {
        crs.cols.push_back(c);
        // An explicit zero now and then: it is part of the pattern all the same.
        crs.values.push_back(u(*rng) < 0.1 ? 0.0 : u(*rng) - 0.5);
      }
    }
    crs.rows.push_back(static_cast<int>(crs.cols.size()));
  }
  return crs;
}

// Symbolic elimination on a dense boolean matrix: the definition of fill. Returns the
// nonzeros of each column of L.
std::vector<int64_t> DenseColumnCounts(const UpperMatrix& upper,
                                       const std::vector<int>& order) {
  const int n = static_cast<int>(upper.cols());
  std::vector<int> position(n);
  for (int k = 0; k < n; ++k) position[order[k]] = k;
  std::vector<std::vector<bool>> nz(n, std::vector<bool>(n, false));
  for (int c = 0; c < n; ++c) {
    for (UpperMatrix::InnerIterator it(upper, c); it; ++it) {
      const int a = position[it.row()], b = position[c];
      nz[a][b] = nz[b][a] = true;
    }
  }
  std::vector<int64_t> counts(n, 0);
  for (int k = 0; k < n; ++k) {
    nz[k][k] = true;
    for (int i = k; i < n; ++i) counts[k] += nz[i][k];
    for (int i = k + 1; i < n; ++i) {
      if (!nz[i][k]) continue;
      for (int j = k + 1; j < n; ++j) {
        if (nz[j][k]) nz[i][j] = true;
      }
    }
  }
  return counts;
}

int64_t DenseFactorNonzeros(const UpperMatrix& upper, const std::vector<int>& order) {
  const std::vector<int64_t> c = DenseColumnCounts(upper, order);
  return std::accumulate(c.begin(), c.end(), int64_t{0});
}

TEST(NormalEquations, NormalMatrixIsUpperTriangleOfJtJPlusLmDiagonal) {
  std::mt19937 rng(3);
  const ceres::CRSMatrix crs = RandomCrs(30, 12, 0.15, &rng);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(30, 12);
  std::set<std::pair<int, int>> pattern;  // (row, col) of J^T J's upper triangle
  for (int r = 0; r < 30; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) {
      j(r, crs.cols[k]) = crs.values[k];
      for (int q = crs.rows[r]; q < crs.rows[r + 1]; ++q) {
        if (crs.cols[q] <= crs.cols[k]) pattern.insert({crs.cols[q], crs.cols[k]});
      }
    }
  }
  for (int c = 0; c < 12; ++c) pattern.insert({c, c});
  Eigen::MatrixXd expected = j.transpose() * j;
  for (int c = 0; c < 12; ++c) {
    expected(c, c) += std::max(j.col(c).squaredNorm(), 1e-6) / 1e4;
  }

  const UpperMatrix upper = NormalMatrixUpper(crs);
  ASSERT_EQ(upper.rows(), 12);
  EXPECT_EQ(upper.nonZeros(), static_cast<int64_t>(pattern.size()));
  for (int c = 0; c < 12; ++c) {
    for (UpperMatrix::InnerIterator it(upper, c); it; ++it) {
      EXPECT_LE(it.row(), c);
      EXPECT_TRUE(pattern.count({static_cast<int>(it.row()), c}));
      EXPECT_NEAR(it.value(), expected(it.row(), c), 1e-14);
    }
  }
}

TEST(NormalEquations, FactorNonzerosMatchDenseSymbolicElimination) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 5 + trial * 2;
    const UpperMatrix upper = NormalMatrixUpper(RandomCrs(n, n, 2.0 / n, &rng));
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    EXPECT_EQ(CholeskyFactorNonzeros(upper, order), DenseFactorNonzeros(upper, order));
    std::shuffle(order.begin(), order.end(), rng);
    EXPECT_EQ(CholeskyFactorNonzeros(upper, order), DenseFactorNonzeros(upper, order));
    EXPECT_EQ(CholeskyColumnCounts(upper, order), DenseColumnCounts(upper, order));
    double flops = 0;
    for (int64_t c : DenseColumnCounts(upper, order)) flops += double(c) * double(c);
    EXPECT_EQ(CholeskyFactorFlops(upper, order), flops);
  }
}

TEST(NormalEquations, AmdFillMatchesEigenSimplicialFactor) {
  std::mt19937 rng(11);
  const UpperMatrix upper = NormalMatrixUpper(RandomCrs(300, 120, 0.03, &rng));
  Eigen::SimplicialLLT<UpperMatrix, Eigen::Upper, Eigen::AMDOrdering<int>> llt(upper);
  ASSERT_EQ(llt.info(), Eigen::Success);
  EXPECT_EQ(CholeskyFactorNonzeros(upper, AmdOrder(upper)),
            llt.matrixL().nestedExpression().nonZeros());
}

TEST(NormalEquations, RejectsAnOrderThatIsNoPermutation) {
  std::mt19937 rng(1);
  const UpperMatrix upper = NormalMatrixUpper(RandomCrs(6, 4, 0.5, &rng));
  EXPECT_THROW(CholeskyFactorNonzeros(upper, {0, 1, 1, 3}), std::invalid_argument);
  EXPECT_THROW(CholeskyFactorNonzeros(upper, {0, 1, 2}), std::invalid_argument);
}

// The HL-20 Jacobian's structure at the smallest mesh: J^T J's upper triangle has one
// entry per pair of columns that share a row of the structural pattern.
TEST(NormalEquations, Hl20NormalMatrixPatternIsThePairsOfColumnsSharingARow) {
  const hl20::Hl20Problem problem;
  std::unique_ptr<VariableLayout> layout =
      MakeLayout(problem.spec(), TwoTimescaleScheme(2, 3, 4));
  std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(*layout);
  hl20::FillGuess(hl20::Hl20Guess{}, layout.get());
  ApplyBoundaryConditions(problem.spec(), layout.get());
  TranscriptionOptions options;
  options.constraint_functions = true;
  Transcription probe = BuildTranscription(problem, *map, layout.get(), options);
  const JacobianStructure s = ProbeJacobianStructure(
      &probe, layout.get(), ParameterScales(problem.spec(), *layout), 3, 1);

  const ceres::CRSMatrix crs = ToCrs(s);
  EXPECT_EQ(static_cast<int64_t>(crs.values.size()), s.nonzeros());
  std::set<std::pair<int, int>> pairs;
  for (const std::vector<int>& row : s.columns) {
    for (int a : row) {
      for (int b : row) {
        if (a <= b) pairs.insert({a, b});
      }
    }
  }
  for (int c = 0; c < s.cols; ++c) pairs.insert({c, c});
  const UpperMatrix upper = NormalMatrixUpper(crs);
  EXPECT_EQ(upper.nonZeros(), static_cast<int64_t>(pairs.size()));
  const std::vector<int> order = AmdOrder(upper);
  const int64_t lnz = CholeskyFactorNonzeros(upper, order);
  EXPECT_GE(lnz, upper.nonZeros());
  EXPECT_EQ(lnz, DenseFactorNonzeros(upper, order));
}

}  // namespace
}  // namespace ttc
