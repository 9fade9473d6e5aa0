// The infeasibility diagnosis on a problem whose boundary conditions the dynamics cannot
// meet: x'' = u with |u| <= 1 over T = 2 from rest reaches at most x(T) = 1 (full
// thrust for 1 s, full brake for 1 s), so asking x(T) = 10 at rest is infeasible, and
// the diagnosis must name the boundary conditions and by how much they conflict.
#include "src/solve/infeasibility.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "src/solve/homotopy.h"
#include "src/transcription/scheme.h"

namespace ttc {
namespace {

class BoundedPush {
 public:
  explicit BoundedPush(double target) {
    spec_.name = "bounded push";
    spec_.groups = {{"motion", {{"x", {-100, 100}, 1.0}, {"v", {-100, 100}, 1.0}}}};
    spec_.controls = {{"u", {-1, 1}, 1.0}};
    spec_.initial_conditions = {{0, 0.0}, {1, 0.0}};
    spec_.final_conditions = {{0, target}, {1, 0.0}};
    spec_.final_time = {"T", {2.0, 2.0}, 1.0};
    spec_.objective_state = 0;  // fixed by the final condition: feasibility is the test
  }
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T* x, const T* u, const T&, T* xdot) const {
    xdot[0] = x[1];
    xdot[1] = u[0];
  }
  template <typename T>
  void PathConstraints(const T*, const T*, const T&, T*) const {}
  template <typename T>
  void TerminalConstraints(const T*, T*) const {}

 private:
  ProblemSpec spec_;
};

struct PushRun {
  std::unique_ptr<VariableLayout> layout;
  std::unique_ptr<CrossGridMap> map;
  HomotopyResult result;
};

PushRun Solve(const BoundedPush& problem) {
  PushRun r;
  r.layout = MakeLayout(problem.spec(), StandardScheme(1, 8));
  r.map = MakeCrossGridMap(*r.layout);
  *r.layout->final_time() = 2.0;
  ApplyBoundaryConditions(problem.spec(), r.layout.get());
  HomotopySettings settings;
  settings.max_steps = 1;
  r.result = RunHomotopy(problem, *r.map, r.layout.get(), settings, nullptr);
  return r;
}

TEST(Infeasibility, NamesTheBoundaryConditionsAndHowFarEachMustMove) {
  const BoundedPush problem(10.0);
  const PushRun r = Solve(problem);
  ASSERT_FALSE(r.result.feasible);
  const InfeasibilityDiagnosis& d = r.result.diagnosis;
  ASSERT_TRUE(d.ran);
  EXPECT_TRUE(d.dynamics_met) << d.max_scaled_defect << " at " << d.worst_defect;
  ASSERT_FALSE(d.findings.empty());
  // The dynamics and |u| <= 1 hold, and the four boundary conditions move as little as
  // they can together (least squares): moving x(0) by a, v(0) and v(T) by b (equal, by
  // time-reversal symmetry) and x(T) by d, full thrust then full brake covers 2b + 1, so
  // a + 2b + d = 9 with a^2 + 2 b^2 + d^2 least: a = b = d = 2.25. The control bound is
  // met (not a finding): the boundary conditions carry the whole conflict.
  ASSERT_EQ(d.findings.size(), 4u) << d.Summary(5);
  for (const InfeasibilityFinding& f : d.findings) {
    EXPECT_TRUE(f.kind == "initial condition" || f.kind == "final condition") << f.text;
    EXPECT_NEAR(std::abs(f.needed - f.limit), 2.25, 0.02) << f.text;
  }
  // The message says it, in the quantities' own terms.
  EXPECT_NE(r.result.message.find("x(T) would need 7.75"), std::string::npos)
      << r.result.message;
  EXPECT_NE(r.result.message.find("it is fixed at 10"), std::string::npos)
      << r.result.message;
  // The stalled point the caller gets back is not the relaxed one: x(T) is still 10.
  EXPECT_EQ(r.layout->state(0, r.layout->grid(0).num_nodes() - 1)[0], 10.0);
}

TEST(Infeasibility, TheMessageShowsValuesInTheUnitsTheProblemFormatsThem) {
  const BoundedPush problem(10.0);
  PushRun r;
  r.layout = MakeLayout(problem.spec(), StandardScheme(1, 8));
  r.map = MakeCrossGridMap(*r.layout);
  *r.layout->final_time() = 2.0;
  ApplyBoundaryConditions(problem.spec(), r.layout.get());
  HomotopySettings settings;
  settings.max_steps = 1;
  std::vector<std::string> formatted;  // the quantities it was asked about
  settings.diagnosis.format_value = [&formatted](const std::string& q, double v) {
    formatted.push_back(q);
    char b[32];
    std::snprintf(b, sizeof b, "%.3g %s", v / 1000, q == "x" ? "km" : "km/s");
    return std::string(b);
  };
  r.result = RunHomotopy(problem, *r.map, r.layout.get(), settings, nullptr);
  ASSERT_FALSE(r.result.feasible);
  EXPECT_NE(r.result.message.find("x(T) would need 0.00775 km; it is fixed at 0.01 km"),
            std::string::npos)
      << r.result.message;
  // The finding's numbers stay in the problem's units.
  bool x_end = false;
  for (const InfeasibilityFinding& f : r.result.diagnosis.findings) {
    if (f.quantity != "x(T)") continue;
    x_end = true;
    EXPECT_NEAR(f.needed, 7.75, 0.02);
    EXPECT_EQ(f.limit, 10.0);
  }
  EXPECT_TRUE(x_end);
  // Asked by the spec's name, not the finding's "x(T)".
  for (const std::string& q : formatted)
    EXPECT_TRUE(q == "x" || q == "v" || q == "u" || q == "T") << q;
}

TEST(Infeasibility, AFeasibleProblemIsNotDiagnosed) {
  const BoundedPush problem(0.5);
  const PushRun r = Solve(problem);
  EXPECT_TRUE(r.result.feasible) << r.result.message;
  EXPECT_FALSE(r.result.diagnosis.ran);
}

TEST(Infeasibility, AHigherPriceMovesTheBoundaryConditionLess) {
  const BoundedPush problem(10.0);
  const PushRun r = Solve(problem);
  ASSERT_FALSE(r.result.feasible);
  auto x_end_needed = [&](double price) {
    InfeasibilitySettings s;
    s.price = price;
    const InfeasibilityDiagnosis d =
        DiagnoseInfeasibility(problem, *r.map, *r.layout, SolverSettings{}, s);
    for (const InfeasibilityFinding& f : d.findings)
      if (f.quantity == "x(T)") return f.needed;
    return 10.0;
  };
  // Priced higher, x(T) is held nearer 10 at the expense of the dynamics and the bound.
  EXPECT_LT(x_end_needed(1e-3), x_end_needed(1.0));
}

}  // namespace
}  // namespace ttc
