// Reads the HL-20 problem file (problems/hl20/hl20.json): every value of the paper's
// problem, the initial guess and the scheme. Angles are in degrees where the key says
// so (`phi_deg`), everything else SI. Errors name the field's path.
#ifndef TTC_PROBLEMS_HL20_HL20_PROBLEM_FILE_H_
#define TTC_PROBLEMS_HL20_HL20_PROBLEM_FILE_H_

#include <stdexcept>
#include <string>
#include <vector>

#include "problems/hl20/hl20_guess.h"
#include "problems/hl20/hl20_problem.h"
#include "src/solve/homotopy.h"
#include "src/solve/mesh_refinement.h"
#include "src/transcription/scheme.h"

namespace ttc::hl20 {

class ProblemFileError : public std::runtime_error {
 public:
  ProblemFileError(const std::string& path, const std::string& what)
      : std::runtime_error(path + ": " + what), path_(path) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct Hl20Setup {
  Hl20Problem problem;
  Hl20Guess guess;
  Scheme scheme;
  double bracket = 0.1;
  double first_step = 0.1;
  // The file's `mesh` section: refine until the local error is within its tolerance.
  // Absent: the scheme's mesh is solved as it is.
  bool refine_mesh = false;
  // Also `mesh.bisect_within` (optional, default 0: every pass bisects): mesh first, then
  // the objective (MeshRefinementSettings::bisect_within).
  MeshRefinementSettings mesh;
  // `mesh.smooth_steps` (optional, default 0): null-space smoothing steps, on the passes
  // `mesh.smoothing` names (optional: "first" (default), "last" or "every";
  // MeshRefinementSettings::smoothing).
  int mesh_smooth_steps = 0;
  // `homotopy.abs_smoothing_continuation_deg` (optional, default none): model
  // continuation through the model with |x| smoothed to each e (deg, decreasing, in
  // (0, 10]) before the problem's own model (StagedProblem::easier_models;
  // docs/kinks.md).
  std::vector<double> abs_continuation_deg;
};

// Limits on a problem file's scheme (the command line's overrides use the same): beyond
// them a layout would not fit in memory, or the product would overflow an int.
constexpr int kMaxSegments = 100000;  // coarse segments, and finest-grid segments
constexpr int kMaxRatio = 1000;
// The largest |x| smoothing e (deg): vehicle.abs_smoothing_deg and each step of a model
// continuation. Wider, the smoothed model is no longer near TM-4302's.
constexpr double kMaxAbsSmoothingDeg = 10;

// Why `e` (deg) cannot come next in a model-continuation list that holds `before`, or ""
// when it can: each e in (0, kMaxAbsSmoothingDeg], each below the one before. The problem
// file and `ttc solve --abs-continuation` both check their lists with it.
std::string AbsContinuationStepError(const std::vector<double>& before, double e);

// The allowed range of e as messages spell it, from kMaxAbsSmoothingDeg: "(0, 10] deg"
// for a continuation step, "[0, 10] deg" for vehicle.abs_smoothing_deg (0: TM-4302's
// kinks).
std::string AbsSmoothingRange(bool zero_allowed);

// Parses the text of a problem file. Throws ProblemFileError, whose path() names the
// field (`state_bounds.h.lower`), for every bad content: invalid JSON, duplicate,
// unknown or missing keys, wrong types, numbers that overflow a double, lower above
// upper, a guess or boundary value outside its bounds, bad segment counts. Never
// throws anything else for any input text (fuzz/problem_file_fuzzer.cc checks that).
Hl20Setup ParseHl20Problem(const std::string& text);

// Throws ProblemFileError (bad content) or std::runtime_error (unreadable file).
Hl20Setup ReadHl20ProblemFile(const std::string& file);

}  // namespace ttc::hl20

#endif  // TTC_PROBLEMS_HL20_HL20_PROBLEM_FILE_H_
