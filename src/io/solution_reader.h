// Strict reader of the solution file (shared/docs/solution-format.md): every key is
// known, every field present with its type, every number finite, every array as long
// as the scheme says, times increasing and on the scheme's grid. Any departure throws
// SolutionFileError naming the field's path (e.g. `nodes.rotational.x[3][2]`).
// `verify`, `plot` and a warm start read through here.
#ifndef TTC_SRC_IO_SOLUTION_READER_H_
#define TTC_SRC_IO_SOLUTION_READER_H_

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "src/io/solution_file.h"
#include "src/transcription/problem_spec.h"
#include "src/transcription/scheme.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

class SolutionFileError : public std::runtime_error {
 public:
  SolutionFileError(const std::string& path, const std::string& what)
      : std::runtime_error(path.empty() ? what : path + ": " + what), path_(path) {}
  // Where in the document ("" for the file as a whole).
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct SolutionGroup {
  std::string name;
  int segments = 0;
  SegmentEdges edges;  // from the node times (equal segments when they fit)
  std::vector<std::string> states;
  std::vector<double> t;               // 2n+1 node times, increasing
  std::vector<std::vector<double>> x;  // per node, in `states` order
};

struct SolutionData {
  std::string problem;
  std::string scheme_name;
  std::vector<SolutionGroup> groups;  // coarse to fine
  std::vector<std::string> controls;
  std::string control_grid;
  bool rate_damping = false;
  std::string aero, atmosphere;
  double final_time = 0;
  std::string objective_name;
  double objective_value = 0;
  SolutionStatus status;
  SolutionSize size;
  std::vector<double> control_t;               // 4n+1 of the control grid
  std::vector<std::vector<double>> control_u;  // per control point
  // The `mesh` section's tolerance: the local error the file was solved for; 0 when the
  // file has no `mesh` section (a fixed mesh).
  double mesh_tolerance = 0;
  // The `optimality` section's figures (src/check/multipliers.h), when present.
  bool has_optimality = false;
  double stationarity = 0, complementarity = 0;
  // The `multipliers` section as written (null when absent): the defects' multipliers
  // per group and segment, and the other constraint blocks', for a primal-dual start.
  nlohmann::json multipliers;

  Scheme scheme() const;
};

// Throws SolutionFileError: unreadable file or not JSON (path ""), bad content (path).
SolutionData ReadSolutionFile(const std::string& file);
SolutionData ParseSolution(const nlohmann::json& document);

// Checks that the file's problem, groups, states and controls are the spec's, then
// copies final time, node states and control points into `layout` (which must have
// been made for data.scheme()). Throws SolutionFileError naming the mismatch.
void LoadIntoLayout(const SolutionData& data, const ProblemSpec& spec,
                    VariableLayout* layout);

}  // namespace ttc

#endif  // TTC_SRC_IO_SOLUTION_READER_H_
