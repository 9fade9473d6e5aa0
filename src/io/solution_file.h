// The solution file of shared/docs/solution-format.md and its CSVs, written atomically.
#ifndef TTC_SRC_IO_SOLUTION_FILE_H_
#define TTC_SRC_IO_SOLUTION_FILE_H_

#include <nlohmann/json.hpp>
#include <string>

#include "src/solve/homotopy.h"
#include "src/solve/mesh_refinement.h"
#include "src/transcription/problem_size.h"
#include "src/transcription/scheme.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

struct SolutionStatus {
  bool converged = false, feasible = false;
  double max_scaled_defect = 0, max_path_violation = 0, max_bound_violation = 0;
  int homotopy_steps = 0, solver_iterations = 0;
  double wall_time_s = 0;
  std::string message;
};

struct SolutionSize {
  PaperSize paper{};
  int64_t structural_nonzeros = 0;
  int solver_parameters = 0, solver_residuals = 0;
};

nlohmann::json SolutionJson(const ProblemSpec& spec, const Scheme& scheme,
                            const VariableLayout& layout, bool rate_damping,
                            const std::string& objective_name,
                            const SolutionStatus& status, const SolutionSize& size);

// Writes DIR/STEM.json and DIR/STEM_<group>.csv, DIR/STEM_controls.csv; angles in the
// CSVs in degrees (columns *_deg, body rates *_deg_s). Each file is written to a
// temporary in DIR and renamed into place (src/io/atomic_file.h), the JSON last.
// The optional sections of a refined solve (solution-format.md): `mesh`, how the mesh
// was reached (tolerance, whether it was met, the passes), and `accuracy`, the local
// error estimate of every segment of every group with its maximum.
nlohmann::json MeshSectionJson(const MeshOutcome& mesh);
nlohmann::json AccuracySectionJson(const LocalErrorReport& estimate, double tolerance);

void WriteSolution(const nlohmann::json& solution, const ProblemSpec& spec,
                   const VariableLayout& layout, const std::string& directory,
                   const std::string& stem);

}  // namespace ttc

#endif  // TTC_SRC_IO_SOLUTION_FILE_H_
