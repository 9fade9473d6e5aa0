// The HL-20's side of the staged solve (problems/hl20/hl20_solve.h): the diagnosis'
// units, the paper's case as the neighbour of a variant, and a few variants of the
// approach family (bench/family_bench.py) from the guess on a small mesh.
#include "problems/hl20/hl20_solve.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "problems/hl20/hl20_problem_file.h"

namespace ttc::hl20 {
namespace {

Hl20Setup PaperSetup() {
  return ReadHl20ProblemFile(std::string(TTC_SOURCE_DIR) + "/problems/hl20/hl20.json");
}

// As bench/family_bench.py makes them: headings in deg, end-point offsets in deg.
Hl20Setup Variant(double psi0_deg, double psif_deg, double dphi_deg, double dlambda_deg) {
  Hl20Setup setup = PaperSetup();
  ProblemSpec& spec = setup.problem.mutable_spec();
  for (FixedState& f : spec.initial_conditions)
    if (f.state == kPsi) f.value = psi0_deg * kRadPerDeg;
  for (FixedState& f : spec.final_conditions) {
    if (f.state == kPsi) f.value = psif_deg * kRadPerDeg;
    if (f.state == kPhi) f.value += dphi_deg * kRadPerDeg;
    if (f.state == kLambda) f.value += dlambda_deg * kRadPerDeg;
  }
  return setup;
}

TEST(FormatHl20Value, AnglesInDegreesAltitudeInKmOrM) {
  EXPECT_EQ(FormatHl20Value("h", 35200.0), "35.2 km");
  EXPECT_EQ(FormatHl20Value("h", 10000.0), "10 km");
  EXPECT_EQ(FormatHl20Value("h", 12.5), "12.5 m");
  EXPECT_EQ(FormatHl20Value("psi", M_PI), "180 deg");
  EXPECT_EQ(FormatHl20Value("alpha", 15 * kRadPerDeg), "15 deg");
  EXPECT_EQ(FormatHl20Value("lambda", 0.348987), "19.99548 deg");
  EXPECT_EQ(FormatHl20Value("wx", 5 * kRadPerDeg), "5 deg/s");
  EXPECT_EQ(FormatHl20Value("V", 99.07), "99.07 m/s");
  EXPECT_EQ(FormatHl20Value("T", 142.5), "142.5 s");
  EXPECT_EQ(FormatHl20Value("e1", 0.5), "0.5");
}

TEST(MakeStagedProblem, TheNeighbourOfAVariantIsThePapersCase) {
  EXPECT_FALSE(MakeStagedProblem(PaperSetup()).neighbour.solve)
      << "the paper's case is its own neighbour";
  const StagedProblem<Hl20Problem> p = MakeStagedProblem(Variant(0, 180, 0, 0));
  ASSERT_TRUE(p.neighbour.solve);
  EXPECT_EQ(p.neighbour.name, "paper's case");
}

}  // namespace
}  // namespace ttc::hl20
