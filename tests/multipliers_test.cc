// Multiplier estimates against a problem with closed-form costates, on two rates
// (tests/quadratic_cost_problem.h).
#include "src/check/multipliers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "src/solve/feasibility.h"
#include "src/solve/ipopt_solver.h"
#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"
#include "tests/quadratic_cost_problem.h"

namespace ttc {
namespace {

struct Solved {
  QuadraticCost problem;
  std::unique_ptr<VariableLayout> layout;
  std::unique_ptr<CrossGridMap> map;
  IpoptOutcome outcome;
  // mu_target > 0: IPOPT stops on that barrier problem (an interior-point optimum).
  Solved(int segments, double u_lower, bool two_rate, double scale = 0.0,
         double mu_target = 0.0)
      : problem(u_lower, scale) {
    layout = MakeLayout(problem.spec(), two_rate ? TwoTimescaleScheme(2, segments, 2)
                                                 : StandardScheme(2, segments));
    map = MakeCrossGridMap(*layout);
    std::fill(layout->state(0, 0), layout->state(0, 0) + layout->num_parameters(), 0.0);
    *layout->final_time() = 1.0;
    ApplyBoundaryConditions(problem.spec(), layout.get());
    TranscriptionOptions options;
    options.bounds = BoundsMode::kCeresBounds;
    options.constraint_functions = true;
    const Transcription t = BuildTranscription(problem, *map, layout.get(), options);
    IpoptSettings settings;
    // On a barrier problem (mu_target) IPOPT's error stalls near 1e-9: stop there.
    settings.tolerance = mu_target > 0 ? 1e-9 : 1e-12;
    settings.constraint_tolerance = 1e-12;
    settings.mu_target = mu_target;
    outcome = SolveWithIpopt(t, problem.spec(), layout.get(), settings);
  }
  MultiplierEstimate Estimate() {
    return EstimateMultipliersAt(problem, *map, layout.get());
  }
};

// Largest |p_x - closed form| over the fast group's segment centres, and over each
// pair of consecutive segments (the slow segment of the 2:1 two-rate scheme) of the mean
// of the two estimates against the exact mean of p_x over that pair; |p_y - 1|.
struct CostateErrors {
  double x = 0, x_pairs = 0, y = 0;
};
CostateErrors Errors(const std::vector<GroupCostates>& c) {
  CostateErrors e;
  for (size_t k = 0; k < c[0].t.size(); ++k)
    e.y = std::max(e.y, std::abs(c[0].p[k][0] - 1));
  const std::vector<double>& t = c[1].t;
  for (size_t k = 0; k < t.size(); ++k)
    e.x = std::max(e.x, std::abs(c[1].p[k][0] - QuadraticCost::Px(t[k])));
  const double h = 1.0 / t.size();  // equal segments, T = 1
  for (size_t k = 0; k + 1 < t.size(); k += 2) {
    const double t0 = t[k] - h / 2, width = 2 * h;
    const double mean =
        (std::cosh(1 - t0) - std::cosh(1 - t0 - width)) / (width * std::cosh(1.0));
    e.x_pairs =
        std::max(e.x_pairs, std::abs(0.5 * (c[1].p[k][0] + c[1].p[k + 1][0]) - mean));
  }
  return e;
}

std::vector<CostateErrors> Refine(bool two_rate) {
  std::vector<CostateErrors> errors;
  for (int segments : {2, 4, 8, 16}) {
    Solved s(segments, -10.0, two_rate);
    EXPECT_TRUE(s.outcome.succeeded) << s.outcome.status;
    const MultiplierEstimate m = s.Estimate();
    std::printf("%2d segments: %s\n", segments, DescribeOptimality(m).c_str());
    EXPECT_LT(m.stationarity, 1e-8) << segments;  // measured <= 2e-11
    EXPECT_EQ(m.active_inequalities, 0);          // |u| < 1 << 10
    const std::vector<GroupCostates> c =
        CostatesFromMultipliers(m, s.problem.spec(), *s.layout);
    EXPECT_EQ(c.size(), 2u);
    EXPECT_EQ(c[1].t.size(), static_cast<size_t>(two_rate ? 2 * segments : segments));
    errors.push_back(Errors(c));
    std::printf("  costate errors: p_x %.3e (pairs %.3e), p_y %.3e\n", errors.back().x,
                errors.back().x_pairs, errors.back().y);
    EXPECT_LT(errors.back().y, 1e-9);
  }
  return errors;
}

double Order(const std::vector<CostateErrors>& e, size_t k, double CostateErrors::*m) {
  return std::log2(e[k - 1].*m / e[k].*m);
}

TEST(EstimateMultipliers, StationaryAtTheOptimumCostatesConvergeAtSecondOrder) {
  // One rate: the segment-centre estimate against p_x at the centre, measured orders
  // 1.73, 1.88, 1.94 (errors 7.2e-3 at 2 segments to 1.5e-4 at 16).
  const std::vector<CostateErrors> e = Refine(false);
  for (size_t k = 1; k < e.size(); ++k) {
    std::printf("order of p_x: %.2f\n", Order(e, k, &CostateErrors::x));
    EXPECT_GT(Order(e, k, &CostateErrors::x), 1.6) << k;
  }
  EXPECT_GT(Order(e, e.size() - 1, &CostateErrors::x), 1.85);
}

TEST(EstimateMultipliers, TwoRatesFastCostatesConvergeOnTheSlowSegments) {
  // Two rates (fast = 2 x slow segments): the slow group's y enters the fast x's
  // costate equation through the slow quadrature, which weighs the fast nodes of a
  // slow segment unequally; the fast estimates alternate about p_x by O(h) (measured
  // orders 0.97, 0.98, 0.99) while their mean over each slow segment converges at
  // second order (measured 1.74, 1.88, 1.94).
  const std::vector<CostateErrors> e = Refine(true);
  for (size_t k = 1; k < e.size(); ++k) {
    std::printf("order of p_x: %.2f pointwise, %.2f over slow segments\n",
                Order(e, k, &CostateErrors::x), Order(e, k, &CostateErrors::x_pairs));
    EXPECT_GT(Order(e, k, &CostateErrors::x), 0.9) << k;
    EXPECT_GT(Order(e, k, &CostateErrors::x_pairs), 1.6) << k;
  }
  EXPECT_GT(Order(e, e.size() - 1, &CostateErrors::x_pairs), 1.85);
}

TEST(EstimateMultipliers, CostatesDoNotDependOnTheScales) {
  // The problem's characteristic sizes change the scaled rows and the multipliers, not
  // the costates in their own units.
  Solved plain(8, -10.0, true), scaled(8, -10.0, true, 1.7);
  ASSERT_TRUE(plain.outcome.succeeded && scaled.outcome.succeeded);
  const MultiplierEstimate a = plain.Estimate(), b = scaled.Estimate();
  EXPECT_LT(b.stationarity, 1e-8);
  const auto ca = CostatesFromMultipliers(a, plain.problem.spec(), *plain.layout);
  const auto cb = CostatesFromMultipliers(b, scaled.problem.spec(), *scaled.layout);
  for (int g = 0; g < 2; ++g) {
    ASSERT_EQ(ca[g].t.size(), cb[g].t.size());
    for (size_t k = 0; k < ca[g].t.size(); ++k)
      EXPECT_NEAR(ca[g].p[k][0], cb[g].p[k][0], 1e-7) << g << " " << k;
  }
}

TEST(EstimateMultipliers, NotStationaryAtAPerturbedFeasiblePoint) {
  Solved s(8, -10.0, true);
  ASSERT_TRUE(s.outcome.succeeded) << s.outcome.status;
  // Controls moved by 0.2 and held; the states solved back to feasibility.
  for (int p = 0; p < s.layout->num_control_points(); ++p) s.layout->control(p)[0] += 0.2;
  Transcription t = BuildTranscription(s.problem, *s.map, s.layout.get(), {});
  for (int p = 0; p < s.layout->num_control_points(); ++p)
    t.problem->SetParameterBlockConstant(s.layout->control(p));
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.function_tolerance = options.gradient_tolerance = 0;
  options.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(options, t.problem.get(), &summary);
  ASSERT_TRUE(CheckFeasibility(t).feasible(1e-10, 1e-10)) << summary.BriefReport();
  const MultiplierEstimate m = s.Estimate();
  std::printf("perturbed: %s\n", DescribeOptimality(m).c_str());
  // Measured 8.7e-3, against <= 2e-11 at the optimum: a control point's column carries
  // about h of the objective's sensitivity, so this figure scales like h |du|.
  EXPECT_GT(m.stationarity, 1e-3);
}

TEST(EstimateMultipliers, ActiveBoundsGetMultipliersOfTheirSign) {
  // u >= -0.5 cuts off the start of the free optimum's u = -p_x (u(0) = -0.76).
  Solved s(8, -0.5, true);
  ASSERT_TRUE(s.outcome.succeeded) << s.outcome.status;
  const MultiplierEstimate m = s.Estimate();
  std::printf("u >= -0.5: %s\n", DescribeOptimality(m).c_str());
  EXPECT_GT(m.active_inequalities, 0);
  EXPECT_LT(m.stationarity, 1e-6);
  EXPECT_LT(m.complementarity, 1e-6);
  int at_lower = 0;
  for (const BlockMultipliers& b : m.blocks) {
    for (size_t k = 0; k < b.rows.size(); ++k) {
      if (b.active[k] == -1) {
        ++at_lower;
        EXPECT_LE(b.lambda[k], 0.0) << b.kind << " " << b.index << " " << b.rows[k];
      }
      if (b.active[k] == 0) EXPECT_EQ(b.lambda[k], 0.0);
    }
  }
  EXPECT_GT(at_lower, 0);
  // Without the bound rows' multipliers the point is not stationary: they matter.
  double largest = 0;
  for (const BlockMultipliers& b : m.blocks)
    if (b.kind == "bound")
      for (double l : b.lambda) largest = std::max(largest, std::abs(l));
  EXPECT_GT(largest, 1e-3);
}

// An interior-point optimum: IPOPT stopped on the barrier problem of mu leaves each
// active row of u >= -0.5 at a slack mu / z inside its bound (here 1e-6-1e-4 scaled for
// mu = 1e-8), where a fixed active tolerance of 1e-6 counts most of them inactive and
// the point looks far from stationary. The certificate's tolerances (1e-6 to 1e-3, the
// smallest first-order error kept) admit them, charge complementarity for their
// distance (lambda s = mu), and certify the point to O(mu): measured 3.0e-7 at mu 1e-8
// and 3.0e-8 at 1e-9 against 8.4e-3 and 7.1e-4 at the fixed tolerance. At the same
// point with its controls moved it still finds no stationary point (1.0e-2).
TEST(EstimateMultipliers, CertificateAdmitsAnInteriorPointOptimum) {
  double previous_error = 0;
  for (const double mu : {1e-8, 1e-9}) {
    Solved s(8, -0.5, true, 0.0, mu);
    ASSERT_TRUE(s.outcome.succeeded) << s.outcome.status;
    const MultiplierEstimate fixed = s.Estimate();
    const MultiplierEstimate certificate = EstimateMultipliersAt(
        s.problem, *s.map, s.layout.get(), CertificateMultiplierOptions());
    std::printf("mu %.0e, tolerance 1e-6: %s\n", mu, DescribeOptimality(fixed).c_str());
    std::printf("certificate: %s\n", DescribeOptimality(certificate).c_str());
    for (const auto& [tolerance, error] : certificate.tolerances_tried)
      std::printf("  active tolerance %.0e: first-order error %.3e\n", tolerance, error);
    EXPECT_EQ(fixed.tolerances_tried.size(), 1u);
    ASSERT_EQ(certificate.tolerances_tried.size(), 4u);
    EXPECT_GT(fixed.first_order_error(), 1e4 * mu);
    EXPECT_LT(certificate.first_order_error(), 100 * mu);
    EXPECT_GT(certificate.active_tolerance, 1e-6);
    EXPECT_GT(certificate.active_inequalities, fixed.active_inequalities);
    EXPECT_GT(certificate.complementarity, 0.1 * mu);  // admitted rows are off the bound
    EXPECT_LT(certificate.complementarity, 10 * mu);
    for (const BlockMultipliers& b : certificate.blocks)
      for (size_t k = 0; k < b.rows.size(); ++k)
        if (b.active[k] == -1) EXPECT_LE(b.lambda[k], 0.0) << b.kind << " " << b.index;
    // First order in mu: ten times smaller mu, about ten times smaller error.
    if (previous_error > 0) {
      EXPECT_GT(previous_error / certificate.first_order_error(), 5.0);
      EXPECT_LT(previous_error / certificate.first_order_error(), 20.0);
    }
    previous_error = certificate.first_order_error();

    for (int p = 0; p < s.layout->num_control_points(); ++p)
      s.layout->control(p)[0] += 0.05;
    const MultiplierEstimate moved = EstimateMultipliersAt(
        s.problem, *s.map, s.layout.get(), CertificateMultiplierOptions());
    std::printf("moved: %s\n", DescribeOptimality(moved).c_str());
    EXPECT_GT(moved.first_order_error(), 1e-3);
  }
}

// The augmented LDL' solve (the default: it scales with the mesh) and SuiteSparseQR of
// J_A^T solve the same least squares: the same active set, multipliers and figures, at
// an optimum with active bounds and at a point that is not stationary.
TEST(EstimateMultipliers, AugmentedSolveAgreesWithSparseQr) {
  for (const double u_lower : {-0.5, -10.0}) {
    Solved s(8, u_lower, true);
    ASSERT_TRUE(s.outcome.succeeded) << s.outcome.status;
    if (u_lower < -1)  // not stationary: every control moved by 0.2
      for (int p = 0; p < s.layout->num_control_points(); ++p)
        s.layout->control(p)[0] += 0.2;
    MultiplierOptions qr_options;
    qr_options.solver = MultiplierSolver::kSparseQr;
    const MultiplierEstimate qr =
        EstimateMultipliersAt(s.problem, *s.map, s.layout.get(), qr_options);
    const MultiplierEstimate ldlt = s.Estimate();
    EXPECT_EQ(ldlt.active_rows, qr.active_rows) << u_lower;
    EXPECT_EQ(ldlt.dropped_wrong_sign, qr.dropped_wrong_sign) << u_lower;
    EXPECT_NEAR(ldlt.stationarity, qr.stationarity, 1e-9 * (1 + qr.stationarity));
    double largest = 0, difference = 0;
    for (size_t b = 0; b < qr.blocks.size(); ++b) {
      for (size_t k = 0; k < qr.blocks[b].lambda.size(); ++k) {
        largest = std::max(largest, std::abs(qr.blocks[b].lambda[k]));
        difference = std::max(
            difference, std::abs(ldlt.blocks[b].lambda[k] - qr.blocks[b].lambda[k]));
      }
    }
    EXPECT_GT(largest, 1e-3) << u_lower;
    EXPECT_LT(difference, 1e-8 * largest) << u_lower;
  }
}

// The estimate's tangent space (for the homotopy's second-order steps): P v has no
// first-order change of any row of the final active set, P is a projection (P r = r for
// the stationarity residual, which lies in it), and the Lagrangian's gradient at the
// point with the estimate's multipliers is that residual. At a point that is not
// stationary, with active bounds.
TEST(TangentProjector, ProjectsOnTheActiveSetsTangentSpace) {
  Solved s(8, -0.5, true);
  ASSERT_TRUE(s.outcome.succeeded) << s.outcome.status;
  for (int p = 0; p < s.layout->num_control_points(); ++p)
    s.layout->control(p)[0] += 0.05;
  TranscriptionOptions probe_options;
  probe_options.constraint_functions = true;
  const Transcription probe =
      BuildTranscription(s.problem, *s.map, s.layout.get(), probe_options);
  const MultiplierEstimate m = EstimateMultipliers(probe, s.problem.spec(), *s.layout);
  ASSERT_TRUE(m.tangent_space != nullptr);
  EXPECT_GT(m.stationarity, 1e-4);
  const ActiveConstraints a = ActiveConstraintsAt(probe, s.problem.spec(), *s.layout,
                                                  MultiplierOptions{}.active_tolerance);
  std::vector<int> final_active;
  for (const BlockMultipliers& b : m.blocks)
    final_active.insert(final_active.end(), b.active.begin(), b.active.end());
  ASSERT_EQ(static_cast<int>(final_active.size()), a.rows);
  std::vector<double> v(m.columns);
  for (int c = 0; c < m.columns; ++c) v[c] = std::sin(1.0 + 3.7 * c);
  const std::vector<double> pv = m.tangent_space->Project(v);
  int held = 0;
  double worst = 0, size = 0;
  for (int row = 0; row < a.rows; ++row) {
    double jv = 0, jpv = 0;
    for (int k = a.row_start[row]; k < a.row_start[row + 1]; ++k) {
      jv += a.value[k] * v[a.column[k]];
      jpv += a.value[k] * pv[a.column[k]];
    }
    if (final_active[row] == 0) continue;
    ++held;
    size = std::max(size, std::abs(jv));
    worst = std::max(worst, std::abs(jpv));
  }
  EXPECT_GT(held, 0);
  EXPECT_GT(size, 1e-2);  // v itself changes the active rows
  EXPECT_LT(worst, 1e-10 * size);
  const std::vector<double> ppv = m.tangent_space->Project(pv);
  const std::vector<double> pr = m.tangent_space->Project(m.stationarity_residual);
  const std::vector<double> gradient = LagrangianGradientAt(probe, s.problem.spec(), m);
  ASSERT_EQ(gradient.size(), m.stationarity_residual.size());
  for (int c = 0; c < m.columns; ++c) {
    EXPECT_NEAR(ppv[c], pv[c], 1e-10) << c;
    EXPECT_NEAR(pr[c], m.stationarity_residual[c], 1e-10) << c;
    EXPECT_NEAR(gradient[c], m.stationarity_residual[c], 1e-12) << c;
  }
}

TEST(IpoptDualStart, IpoptConvergesFromTheEstimatedDualsAndTheirSignsAreIpopts) {
  // The bound-constrained problem (u >= -0.5 active at the start), solved cold; then
  // IPOPT started at that point with the estimated multipliers, with them negated, and
  // without them. Measured: 9 iterations with them, 20 negated, 7 primal only (cold
  // 29): on this problem the duals do not beat IPOPT's own primal warm start.
  Solved s(8, -0.5, true);
  ASSERT_TRUE(s.outcome.succeeded) << s.outcome.status;
  const double optimum = s.outcome.objective;
  const MultiplierEstimate m = s.Estimate();
  const IpoptDuals duals = IpoptDualStart(m, s.problem.spec(), *s.layout);
  const std::vector<double> saved(s.layout->state(0, 0),
                                  s.layout->state(0, 0) + s.layout->num_parameters());
  auto run = [&](bool with_duals, double sign = 1.0) {
    std::copy(saved.begin(), saved.end(), s.layout->state(0, 0));
    TranscriptionOptions options;
    options.bounds = BoundsMode::kCeresBounds;
    options.constraint_functions = true;
    const Transcription t =
        BuildTranscription(s.problem, *s.map, s.layout.get(), options);
    IpoptSettings settings;
    settings.warm = true;
    settings.tolerance = 1e-10;
    if (with_duals) {
      settings.start_lambda = duals.lambda;
      for (double& l : settings.start_lambda) l *= sign;
      settings.start_z_lower = sign > 0 ? duals.z_lower : duals.z_upper;
      settings.start_z_upper = sign > 0 ? duals.z_upper : duals.z_lower;
    }
    return SolveWithIpopt(t, s.problem.spec(), s.layout.get(), settings);
  };
  const IpoptOutcome primal = run(false), dual = run(true), negated = run(true, -1.0);
  std::printf(
      "warm start: primal only %d iterations (%s), with duals %d (%s), negated duals %d "
      "(%s); cold %d\n",
      primal.iterations, primal.status.c_str(), dual.iterations, dual.status.c_str(),
      negated.iterations, negated.status.c_str(), s.outcome.iterations);
  ASSERT_TRUE(dual.succeeded) << dual.status;
  EXPECT_NEAR(dual.objective, optimum, 1e-8);
  EXPECT_LT(dual.iterations, negated.iterations);
}

TEST(WarmStartBarrier, ACertifiedStartBeginsWhereIpoptsBarrierEnds) {
  // At IPOPT's optimum of the bound-constrained problem the certificate holds, so the
  // barrier starts where IPOPT's ends (tol / 10), and IPOPT started there with the
  // estimated duals stays on the optimum. The same point with its controls moved is not
  // certified and keeps the setting's default, 1e-6. On this convex problem IPOPT takes
  // 3 iterations from either barrier; on HL-20 6/24 (smoothed), warm from IPOPT's own
  // optimum, 1 from the certified barrier against 282 from 1e-6
  // (docs/optimality-chain.md).
  Solved s(8, -0.5, true);
  ASSERT_TRUE(s.outcome.succeeded) << s.outcome.status;
  const MultiplierEstimate m = EstimateMultipliersAt(s.problem, *s.map, s.layout.get(),
                                                     CertificateMultiplierOptions());
  const double tolerance = 1e-8;
  const double uncertified = IpoptSettings{}.warm_mu_init;
  const double mu = WarmStartBarrier(m, tolerance, uncertified);
  std::printf("optimum: %s; barrier from %.1e\n", DescribeOptimality(m).c_str(), mu);
  ASSERT_LE(m.first_order_error(), 1e-6);
  EXPECT_EQ(mu, tolerance / 10);

  const IpoptDuals duals = IpoptDualStart(m, s.problem.spec(), *s.layout);
  const std::vector<double> saved(s.layout->state(0, 0),
                                  s.layout->state(0, 0) + s.layout->num_parameters());
  TranscriptionOptions options;
  options.bounds = BoundsMode::kCeresBounds;
  options.constraint_functions = true;
  const IpoptOutcome warm = [&] {
    const Transcription t =
        BuildTranscription(s.problem, *s.map, s.layout.get(), options);
    IpoptSettings settings;
    settings.warm = true;
    settings.warm_mu_init = mu;
    settings.tolerance = tolerance;
    settings.start_lambda = duals.lambda;
    settings.start_z_lower = duals.z_lower;
    settings.start_z_upper = duals.z_upper;
    return SolveWithIpopt(t, s.problem.spec(), s.layout.get(), settings);
  }();
  std::printf("warm from the optimum, barrier from %.1e: %s in %d iterations\n", mu,
              warm.status.c_str(), warm.iterations);
  EXPECT_EQ(warm.status, "Solve_Succeeded");
  EXPECT_NEAR(warm.objective, s.outcome.objective, 1e-7);

  std::copy(saved.begin(), saved.end(), s.layout->state(0, 0));
  for (int p = 0; p < s.layout->num_control_points(); ++p)
    s.layout->control(p)[0] += 0.05;
  const MultiplierEstimate moved = EstimateMultipliersAt(
      s.problem, *s.map, s.layout.get(), CertificateMultiplierOptions());
  EXPECT_GT(moved.first_order_error(), 1e-6);
  EXPECT_EQ(WarmStartBarrier(moved, tolerance, uncertified), 1e-6);
}

}  // namespace
}  // namespace ttc
