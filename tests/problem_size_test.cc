#include "src/transcription/problem_size.h"

#include <gtest/gtest.h>

namespace ttc {
namespace {

// The paper's Table 1: 13 states (6 translational, 7 rotational), 7 controls, three path
// constraints per point (alpha, d(gamma)/dt, |e|) and one terminal constraint.
TEST(ProblemSize, PaperTable1Standard48) {
  const PaperSize s = CountPaperSize({{6, 48}, {7, 48}}, 7, 3, 1);
  EXPECT_EQ(s.nlp_parameters, 2613);
  EXPECT_EQ(s.nlp_constraints, 1828);
  EXPECT_EQ(s.jacobian_dense_elements, 4776564);
}

TEST(ProblemSize, PaperTable1TwoTimescale12Over48) {
  const PaperSize s = CountPaperSize({{6, 12}, {7, 48}}, 7, 3, 1);
  EXPECT_EQ(s.nlp_parameters, 1173);
  EXPECT_EQ(s.nlp_constraints, 1396);
  EXPECT_EQ(s.jacobian_dense_elements, 1637508);
}

TEST(ProblemSize, PaperReductions) {
  const PaperSize standard = CountPaperSize({{6, 48}, {7, 48}}, 7, 3, 1);
  const PaperSize two = CountPaperSize({{6, 12}, {7, 48}}, 7, 3, 1);
  // The paper quotes 55%, 22% and 66%; its own Table 1 gives 23.6% for constraints.
  EXPECT_NEAR(1.0 - double(two.nlp_parameters) / standard.nlp_parameters, 0.55, 0.005);
  EXPECT_NEAR(1.0 - double(two.nlp_constraints) / standard.nlp_constraints, 0.24, 0.01);
  EXPECT_NEAR(
      1.0 - double(two.jacobian_dense_elements) / standard.jacobian_dense_elements, 0.66,
      0.005);
}

}  // namespace
}  // namespace ttc
