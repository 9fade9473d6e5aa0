#include "src/transcription/variable_layout.h"

#include <gtest/gtest.h>

#include <set>

#include "src/transcription/problem_size.h"

namespace ttc {
namespace {

VariableLayout Hl20Layout(int slow, int fast) {
  return VariableLayout(
      {{"translational", {"h", "phi", "lambda", "V", "gamma", "psi"}, slow},
       {"rotational", {"wx", "wy", "wz", "e1", "e2", "e3", "e4"}, fast}},
      {"d_bful", "d_bfur", "d_bfll", "d_bflr", "d_wfl", "d_wfr", "d_r"});
}

TEST(VariableLayout, ParameterCountMatchesThePaper) {
  for (auto [slow, fast] : {std::pair{12, 48}, std::pair{48, 48}, std::pair{24, 96}}) {
    const VariableLayout layout = Hl20Layout(slow, fast);
    const PaperSize paper = CountPaperSize({{6, slow}, {7, fast}}, 7, 3, 1);
    EXPECT_EQ(layout.num_parameters(), paper.nlp_parameters) << slow << "/" << fast;
    EXPECT_EQ(layout.num_parameter_blocks(),
              (2 * slow + 1) + (2 * fast + 1) + 4 * slow + 2);
  }
}

// Every parameter belongs to exactly one block.
TEST(VariableLayout, BlocksTileTheParameterVector) {
  VariableLayout layout = Hl20Layout(3, 6);
  std::vector<int> owner(layout.num_parameters(), 0);
  auto mark = [&](const double* block, int size) {
    const int first = static_cast<int>(block - layout.state(0, 0));
    for (int k = 0; k < size; ++k) ++owner[first + k];
  };
  for (int g = 0; g < layout.num_groups(); ++g) {
    for (int n = 0; n < layout.grid(g).num_nodes(); ++n)
      mark(layout.state(g, n), layout.num_states(g));
  }
  for (int p = 0; p < layout.num_control_points(); ++p)
    mark(layout.control(p), layout.num_controls());
  mark(layout.final_time(), 1);
  for (int count : owner) EXPECT_EQ(count, 1);
}

TEST(VariableLayout, RejectsBadSchemes) {
  EXPECT_THROW(Hl20Layout(12, 30), std::invalid_argument);
  EXPECT_THROW(Hl20Layout(0, 48), std::invalid_argument);
  EXPECT_THROW(Hl20Layout(48, 12), std::invalid_argument);
  EXPECT_THROW(VariableLayout({{"empty", {}, 4}}, {"u"}), std::invalid_argument);
}

}  // namespace
}  // namespace ttc
