#include "src/solve/feasibility.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"

namespace ttc {
namespace {

// x' = u on [0, 1] from x(0) = 0, path constraint x <= 2, terminal x(1) >= 0: the
// constant guess x = u = 0 is feasible.
class Glide {
 public:
  Glide() {
    spec_.name = "glide";
    spec_.groups = {{"motion", {{"x", {-10, 10}, 1.0}}}};
    spec_.controls = {{"u", {-5, 5}, 1.0}};
    spec_.path_constraints = {{"x_max", {-kUnbounded, 2.0}, 1.0}};
    spec_.terminal_constraints = {{"x_end", {0.0, kUnbounded}, 1.0}};
    spec_.initial_conditions = {{0, 0.0}};
    spec_.final_time = {"T", {1.0, 1.0}, 1.0};
    spec_.objective_state = 0;
  }
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T*, const T* u, const T&, T* xdot) const {
    xdot[0] = u[0];
  }
  template <typename T>
  void PathConstraints(const T* x, const T*, const T&, T* g) const {
    g[0] = x[0];
  }
  template <typename T>
  void TerminalConstraints(const T* x, T* g) const {
    g[0] = x[0];
  }

 private:
  ProblemSpec spec_;
};

struct GlideAtZero {
  Glide problem;
  std::unique_ptr<VariableLayout> layout =
      MakeLayout(problem.spec(), StandardScheme(1, 4));
  std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(*layout);
  GlideAtZero() {
    *layout->final_time() = 1.0;
    for (int n = 0; n < layout->grid(0).num_nodes(); ++n) layout->state(0, n)[0] = 0;
    for (int p = 0; p < layout->num_control_points(); ++p) layout->control(p)[0] = 0;
  }
};

TEST(CheckFeasibility, TheZeroGuessOfTheGlideIsFeasible) {
  GlideAtZero g;
  const Transcription t =
      BuildTranscription(g.problem, *g.map, g.layout.get(), TranscriptionOptions{});
  const FeasibilityReport r = CheckFeasibility(t);
  EXPECT_TRUE(r.feasible(1e-6, 1e-6)) << r.WorstViolation(1e-6, 1e-6);
  EXPECT_EQ(r.cost, 0);
}

// A row that does not evaluate to a number is not a row that holds: NaN compares false
// with every tolerance, so a max over the rows would skip it. The point is infeasible,
// the row is named, and its value is infinite.
TEST(CheckFeasibility, ARowThatIsNotANumberMakesThePointInfeasibleAndIsNamed) {
  for (const bool in_state : {false, true}) {
    GlideAtZero g;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (in_state) {
      g.layout->state(0, 2)[0] = nan;  // every kind of row that reads node 2
    } else {
      g.layout->control(3)[0] = nan;  // the defects and the control's bound row
    }
    const Transcription t =
        BuildTranscription(g.problem, *g.map, g.layout.get(), TranscriptionOptions{});
    const FeasibilityReport r = CheckFeasibility(t);
    EXPECT_FALSE(r.feasible(1e-6, 1e-6)) << (in_state ? "state" : "control");
    EXPECT_FALSE(r.feasible_under_bound(1e-6, 1e-6));
    EXPECT_TRUE(std::isinf(r.max_scaled_residual));
    EXPECT_TRUE(std::isinf(r.cost));
    EXPECT_TRUE(std::isinf(r.defect.value));
    EXPECT_NE(r.defect.where.find("defect/motion/"), std::string::npos) << r.defect.where;
    if (in_state) {
      EXPECT_TRUE(std::isinf(r.path.value)) << r.path.where;
      EXPECT_TRUE(std::isinf(r.bound.value)) << r.bound.where;
    } else {
      EXPECT_TRUE(std::isinf(r.bound.value)) << r.bound.where;
      EXPECT_NE(r.bound.where.find("bound/controls/3"), std::string::npos)
          << r.bound.where;
    }
    EXPECT_NE(r.WorstViolation(1e-6, 1e-6).find(" inf at "), std::string::npos)
        << r.WorstViolation(1e-6, 1e-6);
  }
}

// Each kind within its tolerance but one: that one is named, even when another kind's
// value is larger in absolute terms (defects are scaled, the others in their own units).
TEST(FeasibilityReport, WorstViolationNamesTheKindFurthestPastItsTolerance) {
  FeasibilityReport r;
  r.defect = {5e-7, "defect/rotational/3:wy@b"};  // half its tolerance 1e-6
  r.path = {2e-7, "path/7:gamma_rate"};
  r.terminal = {3e-6, "terminal/0:h_tf"};  // three times 1e-6: the worst
  r.bound = {0, "bound/translational/0:h[translational node 0]"};
  EXPECT_FALSE(r.feasible(1e-6, 1e-6));
  EXPECT_EQ(r.WorstViolation(1e-6, 1e-6), "terminal 3e-06 at terminal/0:h_tf");
  // With a defect tolerance ten times tighter, the defect is the worst (5x over).
  EXPECT_EQ(r.WorstViolation(1e-7, 1e-6), "defect 5e-07 at defect/rotational/3:wy@b");
}

TEST(FeasibilityReport, WorstViolationOfAFeasiblePointIsItsLargestRatio) {
  FeasibilityReport r;
  r.defect = {1e-8, "defect/translational/0:v@a"};
  r.bound = {5e-7, "bound/rotational/2:p"};
  EXPECT_TRUE(r.feasible(1e-6, 1e-6));
  EXPECT_EQ(r.WorstViolation(1e-6, 1e-6), "bound 5e-07 at bound/rotational/2:p");
}

}  // namespace
}  // namespace ttc
