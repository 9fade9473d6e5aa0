// Infeasibility diagnosis (issue 19 item 3): when no feasible point is found, a
// minimal-violation solve says which constraints cannot be met together.
//
// The feasibility stage already minimizes the sum of squared scaled violations of the
// bounds (hinge residuals), path and terminal constraints and defects, but with the
// boundary conditions held exactly; where it stalls, the culprit is often a boundary
// condition that the dynamics and bounds cannot reach together. The diagnosis frees the
// boundary conditions and prices them: each becomes a residual
// price x (x - value) / scale (residuals/fixed_value_cost.h) beside the transcription's
// own (bounds, path, terminal as hinges of weight 1, defects of weight 1), and
// Levenberg-Marquardt minimizes the whole from the stalled point. With a small price the
// result meets the dynamics, bounds and constraints wherever moving the boundary
// conditions can make it do so, moving them as little as it can (a price of 1 instead
// spreads the conflict over the defects too: measured on tests/infeasibility_test.cc, the
// relaxed point then leaves the dynamics by 0.42 of a scale and says nothing). What the
// result still violates or moves, largest first (scaled by the quantity's scale), is the
// set of demands that conflict: "x(T) would need 1.0; it is fixed at 10", in the units
// the problem's InfeasibilitySettings::format_value shows (the HL-20's: "h(0) would need
// 35.2 km; its upper bound is 10 km"). A relaxed solve that does not meet the dynamics
// says so.
#ifndef TTC_SRC_SOLVE_INFEASIBILITY_H_
#define TTC_SRC_SOLVE_INFEASIBILITY_H_

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "residuals/fixed_value_cost.h"
#include "src/solve/feasibility.h"
#include "src/solve/solver_options.h"
#include "src/transcription/transcription.h"

namespace ttc {

struct InfeasibilitySettings {
  // Weight of a boundary condition's scaled departure against the scaled defects and
  // violations of the bounds and constraints (weight 1): small, so that the dynamics
  // and bounds hold and the boundary conditions move instead.
  double price = 1e-3;
  int max_iterations = 400;
  // A finding is listed when its scaled size exceeds this.
  double report_threshold = 1e-3;
  // The relaxed point meets the dynamics when its max scaled defect is at most this.
  double defect_tolerance = 1e-4;
  int max_findings = 8;
  // Polled every iteration: true ends the relaxed solve there (signals, time limits).
  std::function<bool()> stop_requested;
  // How a finding's text shows a value of the quantity named (the spec's name: "h",
  // "psi", "alpha", "T"), in the units people read it in ("35.2 km", "180 deg"); the
  // finding's numbers stay in the problem's own units. Empty: the number as it is.
  std::function<std::string(const std::string& quantity, double value)> format_value;
};

struct InfeasibilityFinding {
  std::string kind;      // "initial condition", "final condition", "bound", "path",
                         // "terminal"
  std::string quantity;  // e.g. "h(0)", "V", "alpha"
  double needed = 0;     // the value the minimal-violation point takes (own units)
  double limit = 0;      // the fixed value or the bound it passes (own units)
  double scaled = 0;     // |needed - limit| / the quantity's scale
  double t = 0;          // where (s)
  std::string text;      // one line for people
};

struct InfeasibilityDiagnosis {
  bool ran = false;
  bool dynamics_met = false;  // the relaxed point's max scaled defect within tolerance
  double max_scaled_defect = 0;
  std::string worst_defect;
  int iterations = 0;
  double price = 0;
  std::vector<InfeasibilityFinding> findings;  // largest scaled first
  // "needs: h(0) 35200 (fixed at 10000); ..." (at most `count` findings).
  std::string Summary(int count = 3) const;
};

nlohmann::json ToJson(const InfeasibilityDiagnosis& d);

namespace internal {

inline std::string FormatNumber(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// `name` is the spec's name of the quantity (for `format`), `quantity` how the finding
// names it ("h(0)").
inline InfeasibilityFinding MakeFinding(const std::string& kind, const std::string& name,
                                        const std::string& quantity, double needed,
                                        double limit, double scale, double t,
                                        const std::string& limit_name,
                                        const InfeasibilitySettings& settings) {
  const auto show = [&](double v) {
    return settings.format_value ? settings.format_value(name, v) : FormatNumber(v);
  };
  InfeasibilityFinding f;
  f.kind = kind;
  f.quantity = quantity;
  f.needed = needed;
  f.limit = limit;
  f.scaled = std::abs(needed - limit) / scale;
  f.t = t;
  char at[40];
  std::snprintf(at, sizeof at, " at t = %.4g s", t);
  f.text = quantity + " would need " + show(needed) + "; " + limit_name + " " +
           show(limit) + (kind == "bound" || kind == "path" ? at : "");
  return f;
}

// The worst excursion of one quantity past [lower, upper] over its points.
struct Excursion {
  double scaled = 0, needed = 0, limit = 0, t = 0;
  bool upper = false;
  void See(double value, const ScalarBounds& b, double scale, double t_here) {
    const double over = value - b.upper, under = b.lower - value;
    const double e = std::max(over, under);
    if (e / scale > scaled) {
      scaled = e / scale;
      needed = value;
      upper = over >= under;
      limit = upper ? b.upper : b.lower;
      t = t_here;
    }
  }
};

}  // namespace internal

inline std::string InfeasibilityDiagnosis::Summary(int count) const {
  if (!ran) return "";
  std::string s = "a minimal-violation solve (boundary conditions freed, priced " +
                  internal::FormatNumber(price) +
                  " per scale against the dynamics and bounds)";
  if (!dynamics_met) {
    return s + " does not meet the dynamics either (max scaled defect " +
           internal::FormatNumber(max_scaled_defect) + " at " + worst_defect +
           "): the diagnosis is inconclusive";
  }
  if (findings.empty()) return s + " finds nothing to relax beyond its threshold";
  s += " needs: ";
  for (int i = 0; i < std::min<int>(count, findings.size()); ++i)
    s += (i ? "; " : "") + findings[i].text;
  if (static_cast<int>(findings.size()) > count)
    s += "; and " + std::to_string(findings.size() - count) + " more";
  return s;
}

inline nlohmann::json ToJson(const InfeasibilityDiagnosis& d) {
  nlohmann::json findings = nlohmann::json::array();
  for (const InfeasibilityFinding& f : d.findings) {
    findings.push_back({{"kind", f.kind},
                        {"quantity", f.quantity},
                        {"needed", f.needed},
                        {"limit", f.limit},
                        {"scaled", f.scaled},
                        {"t", f.t},
                        {"text", f.text}});
  }
  return {{"what",
           "minimal-violation solve from the stalled point: boundary conditions freed "
           "and priced against the dynamics and bounds; what it moves or still violates "
           "conflicts"},
          {"price", d.price},
          {"dynamics_met", d.dynamics_met},
          {"max_scaled_defect", d.max_scaled_defect},
          {"iterations", d.iterations},
          {"findings", findings},
          {"summary", d.Summary()}};
}

// The same problem with its boundary conditions taken out of the spec (they become the
// diagnosis' priced residuals instead of constant components).
template <class Problem>
WithSpec<Problem> WithoutBoundaryConditions(const Problem& problem) {
  ProblemSpec spec = problem.spec();
  spec.initial_conditions.clear();
  spec.final_conditions.clear();
  return WithSpec<Problem>(problem, std::move(spec));
}

// `stalled` holds the point where the feasibility stage stopped; it is not changed.
template <class Problem>
InfeasibilityDiagnosis DiagnoseInfeasibility(const Problem& problem,
                                             const CrossGridMap& map,
                                             const VariableLayout& stalled,
                                             const SolverSettings& solver,
                                             const InfeasibilitySettings& settings = {}) {
  const ProblemSpec& spec = problem.spec();
  const WithSpec<Problem> relaxed_problem = WithoutBoundaryConditions(problem);
  VariableLayout layout = stalled;
  Transcription t = BuildTranscription(relaxed_problem, map, &layout, {});
  struct Condition {
    std::string kind;
    FixedState fixed;
    int group, node, component;
  };
  std::vector<Condition> conditions;
  for (const FixedState& c : spec.initial_conditions) {
    const VariableLayout::StateLocation where = layout.LocateState(c.state);
    conditions.push_back({"initial condition", c, where.group, 0, where.component});
  }
  for (const FixedState& c : spec.final_conditions) {
    const VariableLayout::StateLocation where = layout.LocateState(c.state);
    conditions.push_back({"final condition", c, where.group,
                          layout.grid(where.group).num_nodes() - 1, where.component});
  }
  for (const Condition& c : conditions) {
    t.problem->AddResidualBlock(
        FixedValueCost::Create(layout.num_states(c.group), c.component, c.fixed.value,
                               spec.state(c.fixed.state).scale, settings.price),
        nullptr, layout.state(c.group, c.node));
  }
  SolverSettings s = solver;
  s.max_iterations = settings.max_iterations;
  ceres::Solver::Options options = MakeSolverOptions(s);
  struct Stop : ceres::IterationCallback {
    const std::function<bool()>* requested;
    ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
      return *requested && (*requested)() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY
                                          : ceres::SOLVER_CONTINUE;
    }
  } stop;
  stop.requested = &settings.stop_requested;
  options.callbacks.push_back(&stop);
  options.update_state_every_iteration = true;
  ceres::Solver::Summary summary;
  ceres::Solve(options, t.problem.get(), &summary);

  InfeasibilityDiagnosis d;
  d.ran = true;
  d.price = settings.price;
  d.iterations = CompletedIterations(summary);
  const FeasibilityReport report = CheckFeasibility(t);
  d.max_scaled_defect = report.defect.value;
  d.worst_defect = report.defect.where;
  d.dynamics_met = report.defect.value <= settings.defect_tolerance;

  const double T = *layout.final_time();
  std::vector<InfeasibilityFinding> all;
  for (const Condition& c : conditions) {
    const NamedQuantity& q = spec.state(c.fixed.state);
    const double x = layout.state(c.group, c.node)[c.component];
    all.push_back(internal::MakeFinding(
        c.kind, q.name, q.name + (c.kind == "initial condition" ? "(0)" : "(T)"), x,
        c.fixed.value, q.scale, c.node == 0 ? 0.0 : T, "it is fixed at", settings));
  }
  // Bounds of every state over its group's nodes, of every control over the control
  // points, of the final time.
  auto bound_finding = [&all, &settings](const NamedQuantity& q,
                                         const internal::Excursion& e) {
    if (e.scaled > 0)
      all.push_back(internal::MakeFinding(
          "bound", q.name, q.name, e.needed, e.limit, q.scale, e.t,
          e.upper ? "its upper bound is" : "its lower bound is", settings));
  };
  for (int g = 0; g < layout.num_groups(); ++g) {
    for (int i = 0; i < layout.num_states(g); ++i) {
      const NamedQuantity& q = spec.groups[g].states[i];
      internal::Excursion e;
      for (int n = 0; n < layout.grid(g).num_nodes(); ++n)
        e.See(layout.state(g, n)[i], q.bounds, q.scale, layout.grid(g).node_tau[n] * T);
      bound_finding(q, e);
    }
  }
  for (int k = 0; k < layout.num_controls(); ++k) {
    const NamedQuantity& q = spec.controls[k];
    internal::Excursion e;
    for (int p = 0; p < layout.num_control_points(); ++p)
      e.See(layout.control(p)[k], q.bounds, q.scale,
            layout.control_grid().control_tau[p] * T);
    bound_finding(q, e);
  }
  {
    internal::Excursion e;
    e.See(T, spec.final_time.bounds, spec.final_time.scale, T);
    bound_finding(spec.final_time, e);
  }
  // Path and terminal constraints: the blocks' own functions at the relaxed point.
  TranscriptionOptions probe_options;
  probe_options.constraint_functions = true;
  const Transcription probe =
      BuildTranscription(relaxed_problem, map, &layout, probe_options);
  const std::vector<PathPoint> points = FinestPathPoints(map);
  std::vector<internal::Excursion> path(spec.path_constraints.size());
  for (const ResidualLabel& label : probe.residuals) {
    if (label.kind != "path" && label.kind != "terminal") continue;
    std::vector<double> g(label.rows.size());
    double cost = 0;
    probe.problem->EvaluateResidualBlock(label.id, false, &cost, g.data(), nullptr);
    for (size_t k = 0; k < g.size(); ++k) {
      const NamedQuantity& q =
          label.kind == "path" ? spec.path_constraints[k] : spec.terminal_constraints[k];
      const double value = g[k] * q.scale;  // the probe's rows are G / scale
      if (label.kind == "terminal") {
        internal::Excursion e;
        e.See(value, q.bounds, q.scale, T);
        if (e.scaled > 0)
          all.push_back(internal::MakeFinding(
              "terminal", q.name, q.name, e.needed, e.limit, q.scale, T,
              e.upper ? "its upper bound is" : "its lower bound is", settings));
      } else {
        const PathPoint& point = points[label.index];
        const double tau = point.at_node
                               ? map.LatticeTau(point.index)
                               : map.CollocationTau(map.num_groups() - 1, point.index);
        path[k].See(value, q.bounds, q.scale, tau * T);
      }
    }
  }
  for (size_t k = 0; k < path.size(); ++k) {
    if (path[k].scaled > 0)
      all.push_back(internal::MakeFinding(
          "path", spec.path_constraints[k].name, spec.path_constraints[k].name,
          path[k].needed, path[k].limit, spec.path_constraints[k].scale, path[k].t,
          path[k].upper ? "its upper bound is" : "its lower bound is", settings));
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const InfeasibilityFinding& a, const InfeasibilityFinding& b) {
                     return a.scaled > b.scaled;
                   });
  for (const InfeasibilityFinding& f : all) {
    if (static_cast<int>(d.findings.size()) >= settings.max_findings) break;
    if (f.scaled > settings.report_threshold) d.findings.push_back(f);
  }
  return d;
}

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_INFEASIBILITY_H_
