// A collocation scheme for a problem: segments per state group, coarse to fine.
#ifndef TTC_SRC_TRANSCRIPTION_SCHEME_H_
#define TTC_SRC_TRANSCRIPTION_SCHEME_H_

#include <memory>
#include <string>
#include <vector>

#include "src/transcription/cross_grid_map.h"
#include "src/transcription/problem_size.h"
#include "src/transcription/problem_spec.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

struct Scheme {
  std::string name;           // "standard" or "two-timescale" (or "multi-rate")
  std::vector<int> segments;  // one per state group, coarse to fine
  // A refined mesh: each group's segment edges (then segments[g] is their count).
  // Empty: every group on equal segments.
  std::vector<SegmentEdges> edges;
  bool refined() const { return !edges.empty(); }
  // e.g. "two-timescale 12/48"; a refined mesh adds " (unequal segments)".
  std::string Describe() const;
};

// The scheme of a layout's grids (edges only where some group is not uniform).
Scheme SchemeOfLayout(const std::string& name, const VariableLayout& layout);

// The paper's schemes for a two-group problem: standard puts every group on n segments;
// two-timescale puts group g on n * ratio^g segments.
Scheme StandardScheme(int num_groups, int segments);
Scheme TwoTimescaleScheme(int num_groups, int segments, int ratio);

// Throws std::invalid_argument with the reason when the scheme does not fit the problem.
std::unique_ptr<VariableLayout> MakeLayout(const ProblemSpec& spec, const Scheme& scheme);
std::unique_ptr<CrossGridMap> MakeCrossGridMap(const VariableLayout& layout);
// The paper's counting (model.md section 6), with spec.paper_path_constraints path
// constraints per point.
PaperSize CountPaperSize(const ProblemSpec& spec, const Scheme& scheme);

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_SCHEME_H_
