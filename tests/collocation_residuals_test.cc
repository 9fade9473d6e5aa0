// Every residual type's Jacobian (taped reverse mode, and once the autodiff reference)
// against numeric differentiation
// (ceres::GradientChecker), for the HL-20 problem in both schemes, at random points; and
// the smoothing blocks' second-difference coefficients on unequal spacing.
#include "residuals/collocation_residuals.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/hl20_transcription.h"

namespace ttc {
namespace {

using Setup = Hl20Transcription;

// The guess, perturbed so that no point sits on a symmetry (beta = 0, zero deflection
// combinations) where the smoothed |x| kinks would defeat central differences.
std::unique_ptr<Setup> MakeSetup(const Scheme& scheme, unsigned seed,
                                 CollocationJacobian jacobian) {
  // The smoothing blocks too, at a weight of order one so that their entries are not
  // lost against the others'.
  static const double kSmoothingWeight = 0.7;
  TranscriptionOptions options;
  options.smoothing_weight = &kSmoothingWeight;
  options.jacobian = jacobian;
  return MakeHl20Transcription(scheme, seed, options);
}

void CheckAllKinds(const Scheme& scheme,
                   CollocationJacobian jacobian = CollocationJacobian::kTape) {
  for (unsigned seed : {1u, 2u}) {
    auto s = MakeSetup(scheme, seed, jacobian);
    // GradientChecker differentiates with Ridders' method, whose first step is 1e-2 of
    // each parameter by default: wide enough to straddle the smoothed |beta| and |ddf|
    // kinks somewhere along a trajectory. Start it at 1e-6 instead.
    ceres::NumericDiffOptions numeric;
    numeric.ridders_relative_initial_step_size = 1e-6;
    std::map<std::string, int> checked;
    for (const ResidualLabel& label : s->transcription.residuals) {
      // Every defect and path block would take long; check a spread of them.
      if (label.kind != "terminal" && label.index % 5 != seed % 5) continue;
      const ceres::CostFunction* cost =
          s->transcription.problem->GetCostFunctionForResidualBlock(label.id);
      std::vector<double*> blocks;
      s->transcription.problem->GetParameterBlocksForResidualBlock(label.id, &blocks);
      // Jacobians are compared in the ambient space (no manifolds), as Ceres computes
      // them.
      const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
      ceres::GradientChecker checker(cost, no_manifolds, numeric);
      ceres::GradientChecker::ProbeResults results;
      checker.Probe(blocks.data(), 1e-5, &results);
      // GradientChecker's own verdict is per entry, relative to that entry; entries 1e-9
      // of their row's size then fail on rounding alone (central differences carry
      // ~1e-16 |r| / h absolute error). Judge each entry against its row's largest entry.
      const int rows = cost->num_residuals();
      double worst = 0;
      for (int r = 0; r < rows; ++r) {
        double row_scale = 1e-12;
        for (const auto& j : results.jacobians)
          row_scale = std::max(row_scale, j.row(r).cwiseAbs().maxCoeff());
        for (size_t b = 0; b < results.jacobians.size(); ++b) {
          const double diff =
              (results.jacobians[b].row(r) - results.numeric_jacobians[b].row(r))
                  .cwiseAbs()
                  .maxCoeff();
          worst = std::max(worst, diff / row_scale);
        }
      }
      EXPECT_LT(worst, 1e-6) << scheme.Describe() << " " << label.Name() << "\n"
                             << results.error_log;
      ++checked[label.kind];
    }
    for (const char* kind : {"defect", "path", "terminal", "bound", "smoothing"}) {
      EXPECT_GT(checked[kind], 0) << kind;
    }
  }
}

TEST(CollocationResiduals, GradientsTwoTimescale) {
  CheckAllKinds(TwoTimescaleScheme(2, 3, 4));
}
TEST(CollocationResiduals, GradientsStandard) { CheckAllKinds(StandardScheme(2, 6)); }
// A refined mesh: 3 slow segments (the first split), 8 fast ones of three widths.
TEST(CollocationResiduals, GradientsUnequalSegments) {
  CheckAllKinds(Scheme{"multi-rate",
                       {3, 8},
                       {SegmentEdges{32, {0, 8, 16, 32}},
                        SegmentEdges{32, {0, 2, 4, 8, 12, 16, 20, 24, 32}}}});
}
// The autodiff reference path too (TranscriptionOptions::jacobian).
TEST(CollocationResiduals, GradientsTwoTimescaleAutoDiff) {
  CheckAllKinds(TwoTimescaleScheme(2, 3, 4), CollocationJacobian::kAutoDiff);
}

// The taped Jacobian (the default) against the 104-wide autodiff one over
// the same layout: the same residual blocks, Jacobian pattern and residuals (bit for
// bit), and every Jacobian entry equal to rounding relative to its row's largest.
void CheckTapeEqualsAutoDiff(const Scheme& scheme, BoundsMode bounds,
                             bool objective_bound) {
  hl20::Hl20Problem problem;
  std::unique_ptr<VariableLayout> layout = MakeLayout(problem.spec(), scheme);
  std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(*layout);
  hl20::FillGuess(hl20::Hl20Guess{}, layout.get());
  ApplyBoundaryConditions(problem.spec(), layout.get());
  PerturbByScales(problem.spec(), 3, layout.get());
  // Below the guess's objective, so that the bound is active.
  static const double kTarget = -1e6;
  TranscriptionOptions options;
  options.bounds = bounds;
  if (objective_bound) options.objective_upper_bound = &kTarget;
  TranscriptionOptions reference_options = options;
  reference_options.jacobian = CollocationJacobian::kAutoDiff;
  Transcription sparse = BuildTranscription(problem, *map, layout.get(), options);
  Transcription reference =
      BuildTranscription(problem, *map, layout.get(), reference_options);
  ASSERT_EQ(sparse.residuals.size(), reference.residuals.size());
  for (size_t b = 0; b < sparse.residuals.size(); ++b)
    ASSERT_EQ(sparse.residuals[b].Name(), reference.residuals[b].Name());
  EXPECT_EQ(sparse.residuals.back().kind == "objective_bound", objective_bound);

  std::vector<double> r_sparse, r_reference;
  ceres::CRSMatrix j_sparse, j_reference;
  ASSERT_TRUE(sparse.problem->Evaluate({}, nullptr, &r_sparse, nullptr, &j_sparse));
  ASSERT_TRUE(
      reference.problem->Evaluate({}, nullptr, &r_reference, nullptr, &j_reference));
  EXPECT_EQ(r_sparse, r_reference);
  ASSERT_EQ(j_sparse.num_rows, j_reference.num_rows);
  ASSERT_EQ(j_sparse.num_cols, j_reference.num_cols);
  ASSERT_EQ(j_sparse.rows, j_reference.rows);
  ASSERT_EQ(j_sparse.cols, j_reference.cols);
  double worst = 0;
  int64_t differing = 0;
  for (int row = 0; row < j_reference.num_rows; ++row) {
    double row_scale = 1e-300;
    for (int k = j_reference.rows[row]; k < j_reference.rows[row + 1]; ++k)
      row_scale = std::max(row_scale, std::abs(j_reference.values[k]));
    for (int k = j_reference.rows[row]; k < j_reference.rows[row + 1]; ++k) {
      const double diff = std::abs(j_sparse.values[k] - j_reference.values[k]);
      if (diff != 0) ++differing;
      worst = std::max(worst, diff / row_scale);
    }
  }
  EXPECT_LT(worst, 1e-12) << scheme.Describe() << ": " << differing << " of "
                          << j_reference.values.size() << " entries differ";
}

const Scheme kUnequalMultiRate{"multi-rate",
                               {3, 8},
                               {SegmentEdges{32, {0, 8, 16, 32}},
                                SegmentEdges{32, {0, 2, 4, 8, 12, 16, 20, 24, 32}}}};
const Scheme kUnequalStandard{
    "standard",
    {3, 3},
    {SegmentEdges{32, {0, 8, 12, 32}}, SegmentEdges{32, {0, 8, 12, 32}}}};

TEST(CollocationResiduals, TapeJacobianEqualsAutoDiffTwoTimescale) {
  CheckTapeEqualsAutoDiff(TwoTimescaleScheme(2, 3, 4), BoundsMode::kHingeResiduals, true);
  CheckTapeEqualsAutoDiff(TwoTimescaleScheme(2, 3, 4), BoundsMode::kCeresBounds, false);
}
TEST(CollocationResiduals, TapeJacobianEqualsAutoDiffStandard) {
  CheckTapeEqualsAutoDiff(StandardScheme(2, 4), BoundsMode::kHingeResiduals, true);
  CheckTapeEqualsAutoDiff(StandardScheme(2, 4), BoundsMode::kCeresBounds, false);
}
TEST(CollocationResiduals, TapeJacobianEqualsAutoDiffUnequalSegments) {
  for (const Scheme& scheme : {kUnequalMultiRate, kUnequalStandard}) {
    CheckTapeEqualsAutoDiff(scheme, BoundsMode::kHingeResiduals, true);
    CheckTapeEqualsAutoDiff(scheme, BoundsMode::kCeresBounds, false);
  }
}

// r = w (c_a x_a - 2 x_b + c_c x_c) / scale: zero on any straight line (whatever the
// spacing), w (x_a - 2 x_b + x_c) / scale on equal spacing.
TEST(CollocationResiduals, SecondDifferenceVanishesOnLinesAndScales) {
  const double weight = 0.5;
  std::unique_ptr<ceres::CostFunction> cost(
      SecondDifferenceCost::Create(2, {{0, 2.0}, {1, 1.0}}, 0.1, 0.3, 0.8, &weight));
  // Component 0 linear in tau (slope 3), component 1 a parabola tau^2.
  double a[] = {0.3, 0.01}, b[] = {0.9, 0.09}, c[] = {2.4, 0.64};
  const double* blocks[] = {a, b, c};
  double r[2];
  ASSERT_TRUE(cost->Evaluate(blocks, r, nullptr));
  EXPECT_NEAR(r[0], 0.0, 1e-15);
  // h_ab h_bc x'' = 0.2 x 0.5 x 2 for x = tau^2.
  EXPECT_NEAR(r[1], weight * 0.2 * 0.5 * 2.0, 1e-14);
  std::unique_ptr<ceres::CostFunction> equal(
      SecondDifferenceCost::Create(1, {{0, 4.0}}, 0.0, 0.5, 1.0, &weight));
  double x0[] = {1.0}, x1[] = {-1.0}, x2[] = {1.0};
  const double* alternating[] = {x0, x1, x2};
  ASSERT_TRUE(equal->Evaluate(alternating, r, nullptr));
  EXPECT_DOUBLE_EQ(r[0], weight * 4.0 / 4.0);
}

TEST(CollocationResiduals, HingeIsZeroInsideAndSignedOutside) {
  const ScalarBounds b{-1.0, 2.0};
  EXPECT_EQ(Hinge(0.5, b), 0.0);
  EXPECT_EQ(Hinge(-3.0, b), -2.0);
  EXPECT_EQ(Hinge(5.0, b), 3.0);
  EXPECT_EQ(Hinge(5.0, ScalarBounds{}), 0.0);
  EXPECT_EQ(Hinge(-1.0, b), 0.0);  // on a bound is inside
  EXPECT_EQ(Hinge(2.0, b), 0.0);
}

// A value that is not a number is not inside its bounds: the hinge (and so the bound
// block) passes it on rather than reading it as satisfied.
TEST(CollocationResiduals, HingeOfNotANumberIsNotANumber) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(Hinge(nan, ScalarBounds{-1.0, 2.0})));
  EXPECT_TRUE(std::isnan(Hinge(nan, ScalarBounds{})));
  const ceres::Jet<double, 2> jet(nan, 0);
  EXPECT_TRUE(ceres::isnan(Hinge(jet, ScalarBounds{-1.0, 2.0})));

  BoundViolationCost bound(2, {{0, {-1.0, 2.0}, 0.5}, {1, {0.0, 1.0}, 1.0}});
  const double x[] = {nan, 0.5};
  const double* parameters[] = {x};
  double r[2], jacobian[4];
  double* jacobians[] = {jacobian};
  ASSERT_TRUE(bound.Evaluate(parameters, r, jacobians));
  EXPECT_TRUE(std::isnan(r[0]));
  EXPECT_EQ(r[1], 0.0);
}

}  // namespace
}  // namespace ttc
