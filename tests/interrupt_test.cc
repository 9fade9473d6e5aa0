// SIGINT and SIGTERM while a ScopedInterruptHandler is alive: recorded, not fatal, the
// first one kept; the previous handlers come back afterwards.
#include "src/solve/interrupt.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>

#include "src/solve/homotopy.h"

namespace ttc {
namespace {

void (*CurrentHandler(int signal))(int) {
  struct sigaction now = {};
  sigaction(signal, nullptr, &now);
  return now.sa_handler;
}

TEST(Interrupt, SignalsAreRecordedAndTheFirstIsKept) {
  {
    const ScopedInterruptHandler handler;
    EXPECT_FALSE(InterruptRequested());
    std::raise(SIGINT);  // would end the test process without the handler
    EXPECT_TRUE(InterruptRequested());
    EXPECT_EQ(InterruptSignal(), SIGINT);
    std::raise(SIGTERM);
    EXPECT_EQ(InterruptSignal(), SIGINT);
  }
  EXPECT_EQ(CurrentHandler(SIGINT), SIG_DFL);
  EXPECT_EQ(CurrentHandler(SIGTERM), SIG_DFL);
  {
    const ScopedInterruptHandler handler;  // a new one starts clean
    EXPECT_FALSE(InterruptRequested());
    std::raise(SIGTERM);
    EXPECT_EQ(InterruptSignal(), SIGTERM);
  }
}

TEST(Interrupt, OneHandlerAtATime) {
  const ScopedInterruptHandler handler;
  EXPECT_THROW(ScopedInterruptHandler(), std::logic_error);
}

TEST(Interrupt, SignalNames) {
  EXPECT_EQ(SignalName(SIGINT), "SIGINT");
  EXPECT_EQ(SignalName(SIGTERM), "SIGTERM");
  EXPECT_EQ(SignalName(SIGHUP), "signal 1");
}

struct ExpMinusFive {
  template <typename T>
  bool operator()(const T* x, T* r) const {
    r[0] = exp(x[0]) - 5.0;
    return true;
  }
};

// Solves exp(x) = 5 from x = 1, stopped by `callback` after three iterations.
struct StoppedSolve {
  double x;
  ceres::Solver::Summary summary;
  double BestCost() const {
    double best = summary.iterations[0].cost;
    for (const ceres::IterationSummary& i : summary.iterations) {
      if (i.step_is_successful) best = std::min(best, i.cost);
    }
    return best;
  }
  double Cost() const { return 0.5 * (std::exp(x) - 5.0) * (std::exp(x) - 5.0); }
};
StoppedSolve SolveStoppedBy(ceres::IterationCallback* callback) {
  StoppedSolve s{1.0, {}};
  ceres::Problem problem;
  problem.AddResidualBlock(
      new ceres::AutoDiffCostFunction<ExpMinusFive, 1, 1>(new ExpMinusFive), nullptr,
      &s.x);
  ceres::Solver::Options options = MakeSolverOptions({});
  options.callbacks.push_back(callback);
  options.update_state_every_iteration = true;
  ceres::Solve(options, &problem, &s.summary);
  return s;
}

// What the homotopy relies on: a solve ended by StopRequest leaves the best iterate
// reached so far in the parameter block, not the starting point, nor the solution.
TEST(Interrupt, AStoppedSolveLeavesTheBestIterateInTheParameters) {
  int polls = 0;
  const std::function<bool()> after_three = [&polls] { return ++polls > 3; };
  internal::StopRequest stop(after_three);
  const StoppedSolve s = SolveStoppedBy(&stop);
  EXPECT_EQ(s.summary.termination_type, ceres::USER_SUCCESS);
  ASSERT_EQ(s.summary.iterations.size(), 4u);  // iterations 0..3
  EXPECT_LT(s.BestCost(), s.summary.iterations[0].cost);
  EXPECT_DOUBLE_EQ(s.Cost(), s.BestCost());
  EXPECT_GT(std::abs(std::log(5.0) - s.x), 1e-6);
}

// Why StopRequest does not return SOLVER_ABORT: Ceres 2.1 then restores the start,
// although update_state_every_iteration is set. If a Ceres update changes this, the
// test says so and StopRequest may use either.
class AbortAfterThree : public ceres::IterationCallback {
 public:
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return ++polls_ > 3 ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
  }

 private:
  int polls_ = 0;
};
TEST(Interrupt, CeresAbortLeavesTheStartingPoint) {
  AbortAfterThree abort;
  const StoppedSolve s = SolveStoppedBy(&abort);
  EXPECT_EQ(s.summary.termination_type, ceres::USER_FAILURE);
  EXPECT_LT(s.BestCost(), s.summary.iterations[0].cost);
  EXPECT_EQ(s.x, 1.0);
}

}  // namespace
}  // namespace ttc
