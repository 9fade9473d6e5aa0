// Uses the installed library: a problem of its own (a damped two-rate system), the
// transcription's residual blocks, and a GradientChecker on each defect block.
#include <ceres/ceres.h>

#include <cstdio>

#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"

namespace {

struct DampedTwoRate {
  ttc::ProblemSpec spec_;
  DampedTwoRate() {
    spec_.name = "damped-two-rate";
    spec_.groups = {{"slow", {{"x", {-5, 5}, 1.0}}},
                    {"fast", {{"y", {-5, 5}, 1.0}, {"z", {-5, 5}, 1.0}}}};
    spec_.controls = {{"u", {-1, 1}, 1.0}};
    spec_.initial_conditions = {{0, 1.0}, {1, 0.0}, {2, 1.0}};
    spec_.final_time = {"T", {3.0, 3.0}, 1.0};
  }
  const ttc::ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T* x, const T* u, const T&, T* f) const {
    f[0] = -0.5 * x[0] + u[0] + 0.1 * x[1];
    f[1] = 15.0 * x[2] - 0.2 * x[1];
    f[2] = -15.0 * x[1] + x[0];
  }
  template <typename T>
  void PathConstraints(const T*, const T*, const T&, T*) const {}
  template <typename T>
  void TerminalConstraints(const T*, T*) const {}
};

}  // namespace

int main() {
  const DampedTwoRate problem;
  auto layout = ttc::MakeLayout(problem.spec(), ttc::TwoTimescaleScheme(2, 4, 3));
  auto map = ttc::MakeCrossGridMap(*layout);
  double* v = layout->state(0, 0);
  for (int k = 0; k < layout->num_parameters(); ++k) v[k] = 0.1 * ((k * 7) % 11) - 0.5;
  ttc::ApplyBoundaryConditions(problem.spec(), layout.get());
  ttc::Transcription t = ttc::BuildTranscription(problem, *map, layout.get(), {});
  int checked = 0, failed = 0;
  for (const ttc::ResidualLabel& label : t.residuals) {
    if (label.kind != "defect") continue;
    std::vector<double*> blocks;
    t.problem->GetParameterBlocksForResidualBlock(label.id, &blocks);
    ceres::NumericDiffOptions numeric;
    const std::vector<const ceres::Manifold*>* none = nullptr;
    ceres::GradientChecker checker(t.problem->GetCostFunctionForResidualBlock(label.id),
                                   none, numeric);
    ceres::GradientChecker::ProbeResults results;
    ++checked;
    if (!checker.Probe(blocks.data(), 1e-6, &results)) {
      ++failed;
      std::printf("%s: %s\n", label.Name().c_str(), results.error_log.c_str());
    }
  }
  std::printf("consumer: %d defect blocks checked, %d failed\n", checked, failed);
  return failed == 0 && checked == 4 + 12 ? 0 : 1;
}
