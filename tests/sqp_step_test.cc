// The finish's SQP step (src/solve/sqp_step.h): the primal active-set QP on a problem
// with a closed-form answer, and the Lagrangian's Hessian against differences of its
// gradient on the two-rate quadratic-cost problem.
#include "src/solve/sqp_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "src/transcription/scheme.h"
#include "tests/quadratic_cost_problem.h"

namespace ttc {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Rows over two columns, each a linear row with residual 0 at d = 0.
struct LinearRows {
  double values[2] = {0, 0};
  ActiveConstraints rows;
  LinearRows() {
    for (double& v : values) rows.columns.push_back({&v, 1.0, -kInf, kInf});
    rows.row_start = {0};
  }
  void Add(std::vector<int> columns, std::vector<double> coefficients, double lower,
           double upper, int active = 0) {
    for (size_t k = 0; k < columns.size(); ++k) {
      rows.column.push_back(columns[k]);
      rows.value.push_back(coefficients[k]);
    }
    rows.row_start.push_back(static_cast<int>(rows.column.size()));
    rows.residual.push_back(0.0);
    rows.lower.push_back(lower);
    rows.upper.push_back(upper);
    rows.active.push_back(active);
    rows.names.push_back("row " + std::to_string(rows.rows++));
  }
};

// min -d1 - d2 + |d|^2 / 2  s.t.  d1 + d2 <= 1,  d1 <= 0.2,  d2 >= 0 (active at d = 0).
// KKT: d = (0.2, 0.8), lambda = (0.2, 0.6, 0): the step leaves d2 >= 0 (its multiplier
// is wrong-signed at d = 0), meets d1 <= 0.2, then d1 + d2 <= 1.
TEST(SolveQpStep, PrimalActiveSetReachesTheKktPointOfASmallQp) {
  LinearRows q;
  q.Add({0, 1}, {1, 1}, -kInf, 1);
  q.Add({0}, {1}, -kInf, 0.2);
  q.Add({1}, {1}, 0, kInf, -1);
  const Eigen::SparseMatrix<double> zero(2, 2);
  SqpStepSettings settings;
  settings.delta = 1;
  const SqpStep s = SolveQpStep(q.rows, zero, {-1, -1}, settings);
  ASSERT_TRUE(s.converged) << s.stopped_by;
  EXPECT_NEAR(s.d[0], 0.2, 1e-9);
  EXPECT_NEAR(s.d[1], 0.8, 1e-9);
  EXPECT_NEAR(s.lambda[0], 0.2, 1e-8);
  EXPECT_NEAR(s.lambda[1], 0.6, 1e-8);
  EXPECT_EQ(s.lambda[2], 0.0);
  EXPECT_EQ(s.added, 2);
  EXPECT_EQ(s.dropped, 1);
  EXPECT_NEAR(s.model_change, -1 + 0.5 * (0.04 + 0.64), 1e-9);
}

// The same QP with its first row twice (a degenerate working set) and an equality
// d1 - d2 = -0.6 that holds at the answer: the same d, the duplicated rows' multipliers
// summing to what one row had.
TEST(SolveQpStep, DegenerateRowsAndEqualitiesKeepTheAnswer) {
  LinearRows q;
  q.Add({0, 1}, {1, 1}, -kInf, 1);
  q.Add({0, 1}, {1, 1}, -kInf, 1);
  q.Add({0}, {1}, -kInf, 0.2);
  q.Add({0, 1}, {1, -1}, -0.6, -0.6, 2);
  const Eigen::SparseMatrix<double> zero(2, 2);
  const SqpStep s = SolveQpStep(q.rows, zero, {-1, -1}, SqpStepSettings{});
  ASSERT_TRUE(s.converged) << s.stopped_by;
  EXPECT_NEAR(s.d[0], 0.2, 1e-8);
  EXPECT_NEAR(s.d[1], 0.8, 1e-8);
  // Stationarity: g + d + J^T lambda = 0, whatever the split between the duplicates.
  const double r0 = -1 + s.d[0] + s.lambda[0] + s.lambda[1] + s.lambda[2] + s.lambda[3];
  const double r1 = -1 + s.d[1] + s.lambda[0] + s.lambda[1] - s.lambda[3];
  EXPECT_NEAR(r0, 0.0, 1e-7);
  EXPECT_NEAR(r1, 0.0, 1e-7);
  EXPECT_GE(s.lambda[0], -1e-9);
  EXPECT_GE(s.lambda[1], -1e-9);
  EXPECT_GE(s.lambda[2], -1e-9);
}

// A QP whose active set changes many times (40 random box-and-pair rows over 30
// columns, a random convex Hessian): carrying the changes by the Schur complement gives
// the answer of a KKT matrix factorized at every iteration (max_schur_changes 0), with
// fewer factorizations.
TEST(SolveQpStep, SchurComplementUpdatesGiveTheRefactorizedAnswer) {
  constexpr int kColumns = 30;
  std::vector<double> values(kColumns, 0.0);
  ActiveConstraints rows;
  for (double& v : values) rows.columns.push_back({&v, 1.0, -kInf, kInf});
  rows.row_start = {0};
  unsigned state = 12345;
  const auto uniform = [&state] {  // in [-1, 1)
    state = state * 1664525u + 1013904223u;
    return static_cast<double>(state >> 8) / (1u << 23) - 1.0;
  };
  for (int r = 0; r < 40; ++r) {
    const int a = r % kColumns, b = (7 * r + 3) % kColumns;
    rows.column.insert(rows.column.end(), {a, b});
    rows.value.insert(rows.value.end(), {1.0, 0.5 * uniform()});
    rows.row_start.push_back(static_cast<int>(rows.column.size()));
    rows.residual.push_back(0.0);
    const double width = 0.05 + 0.1 * std::abs(uniform());
    rows.lower.push_back(r % 3 == 0 ? 0.0 : -width);  // every third active at d = 0
    rows.upper.push_back(width);
    rows.active.push_back(r % 3 == 0 ? -1 : 0);
    rows.names.push_back("row " + std::to_string(rows.rows++));
  }
  std::vector<Eigen::Triplet<double>> entries;
  for (int c = 0; c < kColumns; ++c) {
    entries.emplace_back(c, c, 1.0 + std::abs(uniform()));
    if (c + 1 < kColumns) {
      const double off = 0.2 * uniform();
      entries.emplace_back(c, c + 1, off);
      entries.emplace_back(c + 1, c, off);
    }
  }
  Eigen::SparseMatrix<double> hessian(kColumns, kColumns);
  hessian.setFromTriplets(entries.begin(), entries.end());
  std::vector<double> gradient(kColumns);
  for (double& g : gradient) g = 2 * uniform();
  SqpStepSettings refactorized;
  refactorized.delta = 0.1;
  refactorized.max_schur_changes = 0;
  SqpStepSettings updated = refactorized;
  updated.max_schur_changes = 100;
  const SqpStep a = SolveQpStep(rows, hessian, gradient, refactorized);
  const SqpStep b = SolveQpStep(rows, hessian, gradient, updated);
  ASSERT_TRUE(a.converged) << a.stopped_by;
  ASSERT_TRUE(b.converged) << b.stopped_by;
  EXPECT_GT(a.added + a.dropped, 5);  // the active set did change
  EXPECT_EQ(a.iterations, b.iterations);
  for (int c = 0; c < kColumns; ++c) EXPECT_NEAR(a.d[c], b.d[c], 1e-10) << c;
  for (int r = 0; r < rows.rows; ++r) EXPECT_NEAR(a.lambda[r], b.lambda[r], 1e-9) << r;
  EXPECT_NEAR(a.model_change, b.model_change, 1e-12);
  EXPECT_EQ(a.factorizations, a.iterations + 1);  // one per working set
  EXPECT_LT(b.factorizations, a.factorizations);
  std::printf("%d iterations (%d added, %d dropped): %d factorizations, %d with updates\n",
              a.iterations, a.added, a.dropped, a.factorizations, b.factorizations);
}

// H v against the central difference of the Lagrangian's gradient along v, at a point
// off the optimum with multipliers of both signs on every row.
TEST(LagrangianHessian, MatchesDifferencesOfTheLagrangianGradient) {
  const QuadraticCost problem;
  auto layout = MakeLayout(problem.spec(), TwoTimescaleScheme(2, 3, 2));
  auto map = MakeCrossGridMap(*layout);
  double* values = layout->state(0, 0);
  for (int i = 0; i < layout->num_parameters(); ++i)
    values[i] = 0.3 + 0.2 * std::sin(1.7 * i);
  *layout->final_time() = 1.0;
  ApplyBoundaryConditions(problem.spec(), layout.get());
  TranscriptionOptions options;
  options.constraint_functions = true;
  const Transcription probe = BuildTranscription(problem, *map, layout.get(), options);
  const ActiveConstraints rows =
      ActiveConstraintsAt(probe, problem.spec(), *layout, 1e-6);
  MultiplierEstimate m;
  m.column_refs = rows.columns;
  m.objective_column = rows.objective_column;
  m.row_lambda.resize(rows.rows);
  for (int r = 0; r < rows.rows; ++r) m.row_lambda[r] = std::cos(0.9 * r + 0.4);
  const Eigen::SparseMatrix<double> h = LagrangianHessian(probe, rows, m.row_lambda);
  const int n = static_cast<int>(rows.columns.size());
  ASSERT_EQ(h.rows(), n);
  EXPECT_LT((Eigen::MatrixXd(h) - Eigen::MatrixXd(h).transpose()).cwiseAbs().maxCoeff(),
            1e-12);
  Eigen::VectorXd v(n);
  for (int c = 0; c < n; ++c) v[c] = std::sin(2.3 * c + 0.1);
  const auto gradient_at = [&](double step) {
    std::vector<double> saved(n);
    for (int c = 0; c < n; ++c) {
      saved[c] = *rows.columns[c].value;
      *rows.columns[c].value += step * v[c] * rows.columns[c].scale;
    }
    const std::vector<double> g = LagrangianGradientAt(probe, problem.spec(), m);
    for (int c = 0; c < n; ++c) *rows.columns[c].value = saved[c];
    return Eigen::Map<const Eigen::VectorXd>(g.data(), n).eval();
  };
  const double step = 1e-5;
  const Eigen::VectorXd differenced =
      (gradient_at(step) - gradient_at(-step)) / (2 * step);
  const Eigen::VectorXd hv = h * v;
  ASSERT_GT(hv.lpNorm<Eigen::Infinity>(), 1e-3);  // the rates are nonlinear in x, u
  EXPECT_LT((hv - differenced).lpNorm<Eigen::Infinity>(),
            1e-6 * hv.lpNorm<Eigen::Infinity>());
}

}  // namespace
}  // namespace ttc
