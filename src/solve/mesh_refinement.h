// Error-controlled mesh refinement, each group on its own (solve-strategy.md; issue 14):
// solve, estimate the local error of every segment of every group (src/check/verify.h,
// EstimateLocalError: each group's own discretization error, charged to its own
// segments), bisect the segments above the tolerance (src/transcription/mesh_bisection.h:
// the finer groups split only where nesting needs it), carry the solution onto the new
// mesh with its own quintics and quartics (mesh_resample.h) and solve again, until the
// largest estimate is within the tolerance or a budget is spent.
#ifndef TTC_SRC_SOLVE_MESH_REFINEMENT_H_
#define TTC_SRC_SOLVE_MESH_REFINEMENT_H_

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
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
  // A pass after the first whose solve finds no feasible point from the resampled start
  // is tried again from the last feasible pass with half as many segments bisected (the
  // worst of those above the tolerance, in each group), up to this many times; each try
  // is a pass of the budget. If none is feasible the refinement ends with the last
  // feasible pass's point (not within the tolerance). Measured on an HL-20 variant whose
  // third pass stalled just short of feasibility: docs/approach-family.md. 0: stop at
  // the first such pass, with its point.
  int halvings_after_failed_pass = 2;
  // With model continuation (StagedProblem::easier_models): the first mesh is solved,
  // and smoothed, on the last easier model only, and the refinement's later passes solve
  // the problem's own model from its point (HomotopySettings::finish_on_easier_model). A
  // first mesh within the tolerance is solved again on the problem's model, so the
  // answer is always the problem's. Measured on the HL-20 main command with
  // --abs-continuation 1 (docs/kinks.md): median 0.88x the CPU over ten starts
  // (0.60-1.46x), fewer iterations, larger final meshes.
  bool first_mesh_on_easier_model = false;
  // A pass whose largest error was at most this many times the tolerance hands the
  // bound its bisection did not reach to the next pass, whose bisection takes it as its
  // lower end (HomotopySettings::known_unreached_bound): a mesh that close to the
  // tolerance moves V(T) by far less than the bracket (HL-20: 0.0001-0.018 m/s),
  // and the next pass would otherwise spend a failing bound step (~100 iterations on
  // its largest mesh) to find the same bracket again. Not when the next pass's first
  // stage ends above that pass's V(T) by over a tenth of the bracket
  // (HomotopySettings::known_reached_objective). The bracket's message names the mesh
  // whose bound it is. 0: every pass brackets on its own. Measured on the HL-20 main
  // command from four starts: docs/mesh-refinement.md.
  double carried_bracket_within = 10;
  // Mesh first, then the objective: until a pass's largest error is at most this many
  // times the tolerance, the passes are solved to their first feasible point only (no
  // bound steps; the first mesh is smoothed at that point), and from the next pass on
  // every pass bisects. A mesh within the tolerance that was not bisected is solved once
  // more from its own point with the bisection. 0: every pass bisects. Measured on the
  // HL-20 main command (docs/mesh-refinement.md, "Mesh first"): with 100, from 13 starts,
  // median CPU 0.64x and median V(T) 0.014 m/s lower; the HL-20 problem file sets 100.
  double bisect_within = 0;
};

// One solve of the refinement and what its estimate said.
struct MeshPass {
  Scheme scheme;
  std::vector<double> group_max_error;  // coarse to fine
  double max_error = 0;
  double objective = 0;
  bool feasible = false;
  std::string worst_violation;  // when not feasible: the row furthest past its tolerance
  int iterations = 0;
  double seconds = 0;  // the solve and the estimate
  // The fraction of the flagged segments of the previous pass bisected to make this
  // mesh: 1, or less on a try after a pass that found no feasible point.
  double split_fraction = 1;
  std::string easier_model;  // the model this pass solved when not the problem's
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
                             const HomotopyResult& result, const HomotopySettings& settings,
                             double seconds) {
  MeshPass pass;
  pass.scheme = scheme;
  for (const GroupLocalError& g : estimate.groups)
    pass.group_max_error.push_back(g.max_scaled);
  pass.max_error = estimate.max_scaled;
  pass.objective = result.objective;
  pass.feasible = result.feasible;
  if (!result.feasible)
    pass.worst_violation = result.report.WorstViolation(settings.defect_tolerance,
                                                        settings.violation_tolerance);
  pass.iterations = result.solver_iterations;
  pass.seconds = seconds;
  return pass;
}

// The standard scheme has one grid for every group: a segment splits in every group
// when it must in any, so that the groups keep the same edges.
inline void UniteSplitsAcrossGroups(const std::vector<SegmentEdges>& edges,
                                    std::vector<std::vector<bool>>* split) {
  std::vector<std::vector<bool>>& s = *split;
  for (size_t g = 1; g < s.size(); ++g) {
    if (!(edges[g] == edges[0]) || s[g].size() != s[0].size())
      throw std::logic_error("UniteSplitsAcrossGroups: a standard scheme's groups differ");
    for (size_t i = 0; i < s[0].size(); ++i) s[0][i] = s[0][i] || s[g][i];
  }
  for (size_t g = 1; g < s.size(); ++g) s[g] = s[0];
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
    if (one_grid) UniteSplitsAcrossGroups(edges, &split);
    edges = BisectSegments(edges, split);
  }
  throw std::logic_error("SplitToStiffness: no mesh within 64 rounds");
}

// Keeps, in each group, the ceil(fraction x count) flagged segments with the largest
// local error (segments flagged for the path between the points count as the largest).
inline std::vector<std::vector<bool>> WorstOfFlagged(
    const std::vector<std::vector<bool>>& flagged, const LocalErrorReport& estimate,
    const std::vector<int>& dense_splits, double fraction) {
  if (fraction >= 1) return flagged;
  std::vector<std::vector<bool>> kept(flagged.size());
  for (size_t g = 0; g < flagged.size(); ++g) {
    std::vector<std::pair<double, int>> ranked;  // (error, segment)
    for (size_t i = 0; i < flagged[g].size(); ++i) {
      if (!flagged[g][i]) continue;
      double error = estimate.groups[g].segments[i].max_scaled;
      const bool dense =
          g + 1 == flagged.size() && std::find(dense_splits.begin(), dense_splits.end(),
                                               static_cast<int>(i)) != dense_splits.end();
      if (dense || !(error == error)) error = std::numeric_limits<double>::infinity();
      ranked.emplace_back(error, static_cast<int>(i));
    }
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    const size_t count =
        static_cast<size_t>(std::ceil(fraction * static_cast<double>(ranked.size())));
    kept[g].assign(flagged[g].size(), false);
    for (size_t k = 0; k < count && k < ranked.size(); ++k)
      kept[g][ranked[k].second] = true;
  }
  return kept;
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

  // The last feasible pass the next mesh was made from, and what it flagged: a pass
  // that finds no feasible point is tried again from it with fewer bisections.
  struct Parent {
    StagedSolution solution;
    LocalErrorReport local_error;
    std::vector<std::vector<bool>> flagged;  // each group's segments to bisect
    std::vector<int> dense_splits;
    size_t history_index = 0;
  };
  std::unique_ptr<Parent> parent;
  double fraction = 1;  // of the parent's flagged segments bisected for this pass
  int halvings = 0;     // tries after a failed pass since the last feasible one
  std::string retries;  // what the tries were, for the message

  // Makes the next mesh from `from`, bisecting `fraction` of `flagged` (the worst), and
  // its start resampled from `from`; false (and `over_budget` says why) if over budget.
  std::string over_budget;
  auto next_mesh = [&](const StagedSolution& from, const LocalErrorReport& estimate,
                       const std::vector<std::vector<bool>>& flagged,
                       const std::vector<int>& dense_splits, double fraction) {
    std::vector<SegmentEdges> edges;
    for (int g = 0; g < from.layout->num_groups(); ++g)
      edges.push_back(from.layout->grid(g).edges);
    std::vector<std::vector<bool>> split =
        internal::WorstOfFlagged(flagged, estimate, dense_splits, fraction);
    if (p.scheme.name == "standard") internal::UniteSplitsAcrossGroups(edges, &split);
    std::vector<SegmentEdges> refined = BisectSegments(edges, split);
    if (mesh.max_lambda_h > 0) {
      const StiffnessReport stiffness =
          EstimateStiffness(p.problem, *from.map, *from.layout);
      refined = internal::SplitToStiffness(edges, stiffness, mesh.max_lambda_h,
                                           p.scheme.name == "standard", refined);
    }
    if (refined.back().segments() > mesh.max_segments) {
      over_budget = "the next mesh would have " +
                    std::to_string(refined.back().segments()) +
                    " finest segments, over the budget of " +
                    std::to_string(mesh.max_segments);
      return false;
    }
    current.scheme.edges = refined;
    current.scheme.segments.clear();
    for (const SegmentEdges& e : refined) current.scheme.segments.push_back(e.segments());
    start = MakeLayout(p.problem.spec(), current.scheme);
    ResampleLayout(p.problem, *from.layout, *from.map, start.get());
    ApplyBoundaryConditions(p.problem.spec(), start.get());
    return true;
  };
  // The next pass's start on this pass's mesh: its solution, as it is.
  auto same_mesh_start = [&] {
    start = MakeLayout(p.problem.spec(), current.scheme);
    const double* from = out.solution.layout->state(0, 0);
    std::copy(from, from + out.solution.layout->num_parameters(), start->state(0, 0));
  };
  auto head = [&](int passes, double largest) {
    char text[160];
    std::snprintf(text, sizeof text,
                  "mesh: %d pass%s, largest local error %.3g (tolerance %.3g)", passes,
                  passes == 1 ? "" : "es", largest, mesh.tolerance);
    return std::string(text);
  };

  bool bisecting = false;  // MeshRefinementSettings::bisect_within reached
  for (int pass = 0;; ++pass) {
    const auto began = Clock::now();
    if (mesh.smoothing == MeshSmoothing::kFirstMesh && pass > 0)
      pass_settings.null_space_smoothing.max_steps = 0;
    // A pass after the first that finds no feasible point is retried or ends with the
    // last feasible pass's point: a diagnosis of its resampled start (400 iterations)
    // would say nothing about the problem.
    if (pass > 0) pass_settings.diagnose_infeasibility = false;
    pass_settings.finish_on_easier_model =
        pass == 0 && mesh.first_mesh_on_easier_model && !current.easier_models.empty();
    const bool unbisected = mesh.bisect_within > 0 && !bisecting;
    pass_settings.max_steps = unbisected ? 1 : settings.max_steps;  // 1: the first stage
    out.solution = SolveStaged(current, std::move(start), pass_settings, progress);
    const std::string carried_on = pass_settings.known_unreached_on;
    current.easier_models.clear();  // model continuation starts the first mesh only
    iterations += out.solution.result.solver_iterations;
    if (pass == 0) first_start = out.solution.result.started_from;
    out.local_error = EstimateLocalError(p.problem, *out.solution.map,
                                         *out.solution.layout, mesh.estimate);
    const double seconds = std::chrono::duration<double>(Clock::now() - began).count();
    out.history.push_back(
        internal::DescribePass(SchemeOfLayout(p.scheme.name, *out.solution.layout),
                               out.local_error, out.solution.result, pass_settings,
                               seconds));
    out.history.back().split_fraction = fraction;
    out.history.back().easier_model = out.solution.result.easier_model;
    out.history.back().smoothed = pass_settings.null_space_smoothing.max_steps > 0;
    out.history.back().smoothing = out.solution.result.null_space_smoothing;
    if (pass_done) pass_done(out.history.back());

    out.message = head(pass + 1, out.local_error.max_scaled);
    if (out.solution.result.interrupted) {
      out.message += ", stopped: interrupted";
      break;
    }
    if (!out.solution.result.feasible) {
      const std::string failed = internal::SegmentsText(out.history.back().scheme);
      if (parent && pass + 1 < mesh.max_passes) {
        // Again from the last feasible pass, with half as many segments bisected (a
        // mesh that the halving leaves unchanged is not tried twice).
        bool made = false;
        while (!made && halvings < mesh.halvings_after_failed_pass) {
          ++halvings;
          fraction *= 0.5;
          std::vector<SegmentEdges> failed_edges = current.scheme.edges;
          if (!next_mesh(parent->solution, parent->local_error, parent->flagged,
                         parent->dense_splits, fraction))
            break;
          made = !(current.scheme.edges == failed_edges);
        }
        if (made) {
          char text[200];
          std::snprintf(
              text, sizeof text,
              "; %s found no feasible point, tried %s with %g of the bisections",
              failed.c_str(), internal::SegmentsText(current.scheme).c_str(), fraction);
          retries += text;
          continue;
        }
      }
      if (parent) {
        // The refinement's answer is the last feasible pass's point, not this one.
        out.solution = std::move(parent->solution);
        out.local_error = parent->local_error;
        out.message =
            head(pass + 1, out.local_error.max_scaled) + ", stopped: " + failed +
            "'s solve found no feasible point; the result is " +
            internal::SegmentsText(out.history[parent->history_index].scheme) +
            "'s feasible point, pass " + std::to_string(parent->history_index + 1);
        if (!over_budget.empty()) out.message += " (a smaller retry: " + over_budget + ")";
      } else {
        out.message += ", stopped: this mesh's solve found no feasible point";
      }
      break;
    }
    fraction = 1;
    halvings = 0;
    const bool within = out.local_error.max_scaled <= mesh.tolerance;
    // From the next pass on, every pass bisects (a smoothing pass of this mesh too).
    if (out.local_error.max_scaled <= mesh.bisect_within * mesh.tolerance)
      bisecting = true;
    if (within && smooth_last && pass_settings.null_space_smoothing.max_steps == 0 &&
        pass + 1 < mesh.max_passes) {
      // Smooth this mesh's solution: the same mesh again from it, its bracket kept.
      pass_settings.null_space_smoothing = settings.null_space_smoothing;
      pass_settings.known_unreached_bound = out.solution.result.lower_bracket;
      pass_settings.known_unreached_on.clear();
      same_mesh_start();
      parent.reset();  // a failed smoothing pass has no smaller bisection to try
      continue;
    }
    pass_settings.known_unreached_bound = -std::numeric_limits<double>::infinity();
    pass_settings.known_unreached_on.clear();
    pass_settings.known_reached_objective = std::numeric_limits<double>::infinity();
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
    if (within && dense_splits.empty() && unbisected && pass + 1 < mesh.max_passes) {
      // Within the tolerance before any bisection: the same mesh again, bisected.
      bisecting = true;
      same_mesh_start();
      parent.reset();
      continue;
    }
    const bool easier = !out.solution.result.easier_model.empty();
    if (within && dense_splits.empty() && easier && pass + 1 < mesh.max_passes) {
      // The answer must be the problem's: the same mesh again on its own model.
      same_mesh_start();
      parent.reset();
      continue;
    }
    if (within && dense_splits.empty() && easier) {
      out.message += ", NOT within the tolerance on the problem's own model: budget of " +
                     std::to_string(mesh.max_passes) + " passes spent on " +
                     out.solution.result.easier_model;
      break;
    }
    if (within && dense_splits.empty()) {
      out.mesh_converged = true;
      out.message += ", within the tolerance";
      break;
    }
    if (pass + 1 >= mesh.max_passes) {
      out.message += ", NOT within the tolerance: budget of " +
                     std::to_string(mesh.max_passes) + " passes spent";
      if (easier)
        out.message +=
            "; the point is the easier model " + out.solution.result.easier_model + "'s";
      break;
    }
    // Bisect every segment above the tolerance, each group on its own.
    std::vector<std::vector<bool>> flagged;
    for (const GroupLocalError& group : out.local_error.groups) {
      flagged.emplace_back();
      for (const SegmentLocalError& s : group.segments)
        flagged.back().push_back(!(s.max_scaled <= mesh.tolerance));
    }
    for (int segment : dense_splits) flagged.back()[segment] = true;
    if (!next_mesh(out.solution, out.local_error, flagged, dense_splits, 1)) {
      out.message += ", NOT within the tolerance: " + over_budget;
      break;
    }
    if (out.local_error.max_scaled <= mesh.carried_bracket_within * mesh.tolerance &&
        std::isfinite(out.solution.result.lower_bracket)) {
      // A bracket this pass took from an earlier mesh keeps that mesh's name.
      const bool carried_again =
          out.solution.result.lower_bracket_carried && !carried_on.empty();
      pass_settings.known_unreached_on =
          carried_again ? carried_on : internal::SegmentsText(out.history.back().scheme);
      pass_settings.known_unreached_bound = out.solution.result.lower_bracket;
      pass_settings.known_reached_objective = out.solution.result.objective;
    }
    if (mesh.halvings_after_failed_pass > 0) {
      parent = std::make_unique<Parent>();
      parent->solution = std::move(out.solution);
      parent->local_error = out.local_error;
      parent->flagged = std::move(flagged);
      parent->dense_splits = std::move(dense_splits);
      parent->history_index = out.history.size() - 1;
    }
  }
  out.solution.result.solver_iterations = iterations;
  out.message += retries;
  // How the first mesh was started, which the last pass's message no longer says.
  if (out.history.size() > 1 && !first_start.empty())
    out.message +=
        "; first mesh: first stage stalled from the guess, restarted from " + first_start;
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
