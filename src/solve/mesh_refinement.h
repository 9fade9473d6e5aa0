// Error-controlled mesh refinement, each group on its own (solve-strategy.md; issue 14):
// solve, estimate the local error of every segment of every group (src/check/verify.h,
// EstimateLocalError: each group's own discretization error, charged to its own
// segments), bisect the segments above the tolerance (src/transcription/mesh_bisection.h:
// the finer groups split only where nesting needs it), carry the solution onto the new
// mesh with its own quintics and quartics (mesh_resample.h) and solve again, until the
// largest estimate is within the tolerance or a budget is spent.
#ifndef TTC_SRC_SOLVE_MESH_REFINEMENT_H_
#define TTC_SRC_SOLVE_MESH_REFINEMENT_H_

#include <chrono>
#include <cstdio>
#include <algorithm>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "src/check/verify.h"
#include "src/solve/staged_solve.h"
#include "src/transcription/mesh_bisection.h"
#include "src/transcription/mesh_resample.h"

namespace ttc {

// Which passes of a refinement run the homotopy's null-space smoothing
// (HomotopySettings::null_space_smoothing, when its max_steps > 0).
// Measured on the HL-20 main command (docs/smoothing.md, "Which passes smooth"): the
// first mesh's chatter is what the refinement otherwise carries to the end; smoothed
// there (24 steps), the refinement ends on a smaller, smoother mesh in less CPU. On the
// last mesh the steps were all rejected (the |x| kinks of the aero model make them
// nonlinear), and every pass costs ~2-3x.
enum class MeshSmoothing {
  kFirstMesh,  // only the first pass (the start mesh), where the chatter is largest
  // Only once a mesh is within the tolerance: that mesh is solved once more from its own
  // solution with the smoothing on and its bracket kept
  // (HomotopySettings::known_unreached_bound), and estimated again; if the smoothed
  // point is no longer within the tolerance, refinement goes on smoothing every pass.
  kLastMesh,
  kEveryPass,
};

struct MeshRefinementSettings {
  double tolerance =
      1e-4;            // local error / the state's scale, every segment of every group
  int max_passes = 8;  // solves, the first included
  int max_segments = 4000;      // finest group's segments after a bisection
  PropagationOptions estimate;  // integrator tolerances and comparison points
  // A-priori mesh size (docs/stiffness.md): after every solve, besides the segments
  // above the tolerance, split each segment of the finest group until the largest
  // |lambda| of its Jacobian block (src/check/stiffness.h, at that solve's nodes) times
  // its length is at most this (the coarser groups follow only where nesting needs
  // it). 0: off, the error estimate alone decides.
  double max_lambda_h = 0;
  MeshSmoothing smoothing = MeshSmoothing::kFirstMesh;
  // Once a mesh is within the local-error tolerance, the path constraints are checked
  // between its points too (CheckDensePath, estimate.points_per_segment per finest
  // segment, as `ttc verify` does), and the finest segment where each constraint is
  // worst is bisected while that worst exceeds this fraction of the constraint's scale
  // (VerifyTolerances::dense_path). 0: not checked. The local error alone does not bound
  // it: measured on an HL-20 variant within 1e-4, gamma_rate 1.06e-2 between the points
  // of its last segment (docs/approach-family.md).
  double dense_path_tolerance = 1e-2;
};

// One solve of the refinement and what its estimate said.
struct MeshPass {
  Scheme scheme;
  std::vector<double> group_max_error;  // coarse to fine
  double max_error = 0;
  double objective = 0;
  bool feasible = false;
  int iterations = 0;
  double seconds = 0;  // the solve and the estimate
  bool smoothed = false;  // null-space smoothing ran in this pass's solve...
  NullSpaceSmoothingOutcome smoothing;  // ... and what it did (empty steps if not)
};

// How a refinement went: what the solution file's `mesh` and `accuracy` sections hold.
struct MeshOutcome {
  LocalErrorReport local_error;   // the last pass's estimate
  std::vector<MeshPass> history;  // every pass, in order
  bool mesh_converged = false;    // largest estimate within the tolerance
  double tolerance = 0;
  std::string message;  // how the refinement ended
};

struct RefinedSolution : MeshOutcome {
  StagedSolution solution;  // the last pass's point
};

namespace internal {

inline MeshPass DescribePass(const Scheme& scheme, const LocalErrorReport& estimate,
                             const HomotopyResult& result, double seconds) {
  MeshPass pass;
  pass.scheme = scheme;
  for (const GroupLocalError& g : estimate.groups)
    pass.group_max_error.push_back(g.max_scaled);
  pass.max_error = estimate.max_scaled;
  pass.objective = result.objective;
  pass.feasible = result.feasible;
  pass.iterations = result.solver_iterations;
  pass.seconds = seconds;
  return pass;
}

// Bisects, each round, every segment of the finest group whose length times the
// largest |lambda| of the original segment holding its midpoint exceeds `limit` (the
// original segments' stiffness from `stiffness`, `before` their edges), until none does.
// `one_grid` (the standard scheme): a segment splits in every group when it must in any.
inline std::vector<SegmentEdges> SplitToStiffness(const std::vector<SegmentEdges>& before,
                                                  const StiffnessReport& stiffness,
                                                  double limit, bool one_grid,
                                                  std::vector<SegmentEdges> edges) {
  for (int round = 0; round < 64; ++round) {
    std::vector<std::vector<bool>> split(edges.size());
    bool any = false;
    for (size_t g = 0; g < edges.size(); ++g) {
      if (g + 1 < edges.size()) {  // a coarser group: split only for nesting
        split[g].assign(edges[g].segments(), false);
        continue;
      }
      const SegmentEdges& old = before[g];
      const std::vector<SegmentStiffness>& segments = stiffness.groups[g].segments;
      for (int i = 0; i < edges[g].segments(); ++i) {
        // Midpoint and width as fractions of the horizon, compared on the old lattice.
        const double mid =
            0.5 * (edges[g].edges[i] + edges[g].edges[i + 1]) / double(edges[g].units);
        const double width = edges[g].width(i) / double(edges[g].units);
        int k = 0;
        while (k + 1 < old.segments() && old.edges[k + 1] / double(old.units) <= mid) ++k;
        const double old_width = old.width(k) / double(old.units);
        const double lambda_h = segments[k].max_abs_lambda_h * width / old_width;
        split[g].push_back(lambda_h > limit);
        any = any || split[g].back();
      }
    }
    if (!any) return edges;
    if (one_grid) {
      for (size_t g = 1; g < split.size(); ++g) {
        for (size_t i = 0; i < split[0].size(); ++i)
          split[0][i] = split[0][i] || split[g][i];
      }
      for (size_t g = 1; g < split.size(); ++g) split[g] = split[0];
    }
    edges = BisectSegments(edges, split);
  }
  throw std::logic_error("SplitToStiffness: no mesh within 64 rounds");
}

inline std::string SegmentsText(const Scheme& scheme) {
  std::string s;
  for (size_t g = 0; g < scheme.segments.size(); ++g)
    s += (g ? "/" : "") + std::to_string(scheme.segments[g]);
  return s;
}

}  // namespace internal

// Solves p.scheme from `start` (nullptr: the guess, with SolveStaged's strategies), then
// refines. The result's solution.result is the last pass's homotopy, its iterations the
// sum over the passes; `message` says how the refinement ended, and the homotopy's own
// message follows it in solution.result.message. `pass_done` (optional) hears of each
// pass.
template <typename Problem>
RefinedSolution SolveRefined(const StagedProblem<Problem>& p,
                             std::unique_ptr<VariableLayout> start,
                             const HomotopySettings& settings,
                             const std::function<void(const HomotopyStep&)>& progress,
                             const MeshRefinementSettings& mesh,
                             const std::function<void(const MeshPass&)>& pass_done = {}) {
  using Clock = std::chrono::steady_clock;
  RefinedSolution out;
  out.tolerance = mesh.tolerance;
  StagedProblem<Problem> current = p;
  int iterations = 0;
  HomotopySettings pass_settings = settings;
  std::string first_start;
  const bool smooth_last = mesh.smoothing == MeshSmoothing::kLastMesh &&
                           settings.null_space_smoothing.max_steps > 0;
  if (smooth_last) pass_settings.null_space_smoothing.max_steps = 0;
  for (int pass = 0;; ++pass) {
    const auto began = Clock::now();
    if (mesh.smoothing == MeshSmoothing::kFirstMesh && pass > 0)
      pass_settings.null_space_smoothing.max_steps = 0;
    out.solution = SolveStaged(current, std::move(start), pass_settings, progress);
    iterations += out.solution.result.solver_iterations;
    if (pass == 0) first_start = out.solution.result.started_from;
    out.local_error = EstimateLocalError(p.problem, *out.solution.map,
                                         *out.solution.layout, mesh.estimate);
    const double seconds = std::chrono::duration<double>(Clock::now() - began).count();
    out.history.push_back(
        internal::DescribePass(SchemeOfLayout(p.scheme.name, *out.solution.layout),
                               out.local_error, out.solution.result, seconds));
    out.history.back().smoothed = pass_settings.null_space_smoothing.max_steps > 0;
    out.history.back().smoothing = out.solution.result.null_space_smoothing;
    if (pass_done) pass_done(out.history.back());

    char head[160];
    std::snprintf(head, sizeof head,
                  "mesh: %d pass%s, largest local error %.3g (tolerance %.3g)", pass + 1,
                  pass == 0 ? "" : "es", out.local_error.max_scaled, mesh.tolerance);
    out.message = head;
    if (out.solution.result.interrupted) {
      out.message += ", stopped: interrupted";
      break;
    }
    if (!out.solution.result.feasible) {
      out.message += ", stopped: this mesh's solve found no feasible point";
      break;
    }
    const bool within = out.local_error.max_scaled <= mesh.tolerance;
    if (within && smooth_last && pass_settings.null_space_smoothing.max_steps == 0 &&
        pass + 1 < mesh.max_passes) {
      // Smooth this mesh's solution: the same mesh again from it, its bracket kept.
      pass_settings.null_space_smoothing = settings.null_space_smoothing;
      pass_settings.known_unreached_bound = out.solution.result.lower_bracket;
      start = MakeLayout(p.problem.spec(), current.scheme);
      const double* from = out.solution.layout->state(0, 0);
      std::copy(from, from + out.solution.layout->num_parameters(), start->state(0, 0));
      continue;
    }
    pass_settings.known_unreached_bound = -std::numeric_limits<double>::infinity();
    // The finest segments where a path constraint is worst between the points, when it
    // is above the dense-path tolerance (checked on a mesh within the local error).
    std::vector<int> dense_splits;
    if (within && mesh.dense_path_tolerance > 0) {
      const DensePathReport dense =
          CheckDensePath(p.problem, *out.solution.map, *out.solution.layout,
                         mesh.estimate.points_per_segment);
      for (const PathPointViolation& v : dense.per_constraint)
        if (v.scaled > mesh.dense_path_tolerance) dense_splits.push_back(v.segment);
      if (!dense_splits.empty()) {
        char dense_text[200];
        std::snprintf(dense_text, sizeof dense_text,
                      ", the path between the points %.3g above %.3g (%s)",
                      dense.worst.scaled, mesh.dense_path_tolerance,
                      dense.worst.constraint.c_str());
        out.message += dense_text;
      }
    }
    if (within && dense_splits.empty()) {
      out.mesh_converged = true;
      out.message += ", within the tolerance";
      break;
    }
    if (pass + 1 >= mesh.max_passes) {
      out.message += ", NOT within the tolerance: budget of " +
                     std::to_string(mesh.max_passes) + " passes spent";
      break;
    }
    // Bisect every segment above the tolerance, each group on its own.
    std::vector<SegmentEdges> edges;
    std::vector<std::vector<bool>> split;
    for (int g = 0; g < out.solution.layout->num_groups(); ++g) {
      edges.push_back(out.solution.layout->grid(g).edges);
      split.emplace_back();
      for (const SegmentLocalError& s : out.local_error.groups[g].segments)
        split.back().push_back(!(s.max_scaled <= mesh.tolerance));
    }
    for (int segment : dense_splits) split.back()[segment] = true;
    // The standard scheme has one grid for every group: a segment splits when any
    // group's error there is above the tolerance, and every group gets the same edges.
    if (p.scheme.name == "standard") {
      for (size_t g = 1; g < split.size(); ++g) {
        if (!(edges[g] == edges[0]) || split[g].size() != split[0].size())
          throw std::logic_error("SolveRefined: a standard scheme's groups differ");
        for (size_t i = 0; i < split[0].size(); ++i)
          split[0][i] = split[0][i] || split[g][i];
      }
      for (size_t g = 1; g < split.size(); ++g) split[g] = split[0];
    }
    std::vector<SegmentEdges> refined = BisectSegments(edges, split);
    if (mesh.max_lambda_h > 0) {
      const StiffnessReport stiffness =
          EstimateStiffness(p.problem, *out.solution.map, *out.solution.layout);
      refined = internal::SplitToStiffness(edges, stiffness, mesh.max_lambda_h,
                                           p.scheme.name == "standard", refined);
    }
    if (refined.back().segments() > mesh.max_segments) {
      out.message += ", NOT within the tolerance: the next mesh would have " +
                     std::to_string(refined.back().segments()) +
                     " finest segments, over the budget of " +
                     std::to_string(mesh.max_segments);
      break;
    }
    current.scheme.edges = refined;
    current.scheme.segments.clear();
    for (const SegmentEdges& e : refined) current.scheme.segments.push_back(e.segments());
    start = MakeLayout(p.problem.spec(), current.scheme);
    ResampleLayout(p.problem, *out.solution.layout, *out.solution.map, start.get());
    ApplyBoundaryConditions(p.problem.spec(), start.get());
  }
  out.solution.result.solver_iterations = iterations;
  // How the first mesh was started, which the last pass's message no longer says.
  if (out.history.size() > 1 && !first_start.empty())
    out.message += "; first mesh: first stage stalled from the guess, restarted from " +
                   first_start;
  std::string meshes;
  for (const MeshPass& pass : out.history) {
    meshes += (meshes.empty() ? "" : " -> ") + internal::SegmentsText(pass.scheme);
  }
  out.message += " (segments " + meshes + ")";
  out.solution.result.message = out.message + "; " + out.solution.result.message;
  return out;
}

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_MESH_REFINEMENT_H_
