#include "src/check/verify.h"

#include <algorithm>
#include <cstdio>
#include <map>

namespace ttc {
namespace {

// Defects and bounds are grouped by state group, path and terminal constraints by the
// constraint's name, so each line of the report names one kind of thing.
std::string GroupKey(const ResidualLabel& label, size_t row) {
  if (label.kind == "path" || label.kind == "terminal") return label.rows[row];
  return label.group;
}

std::string Format(const char* format, double a) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, a);
  return buffer;
}

}  // namespace

std::vector<ResidualWorst> WorstResiduals(const Transcription& t) {
  std::map<std::pair<std::string, std::string>, ResidualWorst> worst;
  std::vector<std::pair<std::string, std::string>> order;
  for (const ResidualLabel& label : t.residuals) {
    const std::vector<double> r = EvaluateRows(t, label);
    for (size_t k = 0; k < r.size(); ++k) {
      const auto key = std::make_pair(label.kind, GroupKey(label, k));
      auto it = worst.find(key);
      if (it == worst.end()) {
        it = worst.emplace(key, ResidualWorst{key.first, key.second, -1, -1, ""}).first;
        order.push_back(key);
      }
      const double scaled = std::abs(r[k]);
      const double own = scaled * label.row_scales[k];
      // Defects rank by their scaled size (a rate error over the state's scale),
      // constraints by their own units, as CheckFeasibility does.
      const bool worse = label.kind == "defect" ? scaled > it->second.scaled
                                                : own > it->second.own_units;
      if (worse)
        it->second = {key.first, key.second, scaled, own,
                      label.Name() + ":" + label.rows[k]};
    }
  }
  std::vector<ResidualWorst> out;
  for (const auto& key : order) out.push_back(worst[key]);
  return out;
}

double PropagationReport::WithinUntil(double limit) const {
  double until = 0;
  for (size_t m = 0; m < node_t.size(); ++m) {
    if (!(node_max_scaled[m] <= limit)) break;
    until = node_t[m];
  }
  return until;
}

double PerturbationGrowthReport::TimeToReach(double factor) const {
  for (size_t j = 0; j < t.size(); ++j) {
    if (growth[j] >= factor) return t[j];
  }
  return kUnbounded;
}

namespace {

using nlohmann::json;

// Infinity is not JSON: a growth never reached is null.
json TimeOrNull(double t) { return std::isfinite(t) ? json(t) : json(nullptr); }

json ToJson(const PerturbationGrowthReport& g) {
  json states = json::array();
  for (const PerturbationGrowthReport::PerState& s : g.states) {
    states.push_back({{"perturbed", s.perturbed},
                      {"growth_at_end", s.growth_at_end},
                      {"max_growth", s.max_growth},
                      {"responding", s.responding}});
  }
  return {{"what",
           "whole-horizon propagation from the initial state with one state moved by "
           "`relative` of its scale, under the same controls; growth = largest scaled "
           "difference from the unmoved run / relative"},
          {"relative", g.relative},
          {"max_growth", g.max_growth},
          {"worst_perturbed", g.worst_perturbed},
          {"worst_responding", g.worst_responding},
          {"t_growth_1e2", TimeOrNull(g.TimeToReach(1e2))},
          {"t_growth_1e4", TimeOrNull(g.TimeToReach(1e4))},
          {"states", states}};
}

std::string Describe(const PerturbationGrowthReport& g) {
  auto when = [&g](double factor) {
    const double t = g.TimeToReach(factor);
    return std::isfinite(t) ? "t = " + Format("%.2f", t) + " s" : std::string("never");
  };
  std::string s = "open-loop growth of a " + Format("%.0e", g.relative) +
                  " initial perturbation under the same controls (each state in turn):\n";
  s += "  largest " + Format("%.3g", g.max_growth) + " (" + g.worst_perturbed +
       " moved, " + g.worst_responding + " responding); growth 1e2 reached at " +
       when(1e2) + ", 1e4 at " + when(1e4) + "\n";
  return s;
}

}  // namespace

std::vector<std::pair<int, int>> LocalErrorReport::WorstSegments(int count) const {
  std::vector<std::pair<int, int>> all;
  for (size_t g = 0; g < groups.size(); ++g) {
    for (size_t i = 0; i < groups[g].segments.size(); ++i)
      all.emplace_back(static_cast<int>(g), static_cast<int>(i));
  }
  auto estimate = [this](const std::pair<int, int>& s) {
    return groups[s.first].segments[s.second].max_scaled;
  };
  const size_t n = std::min(all.size(), static_cast<size_t>(std::max(count, 0)));
  std::partial_sort(all.begin(), all.begin() + n, all.end(),
                    [&](const std::pair<int, int>& a, const std::pair<int, int>& b) {
                      return estimate(a) > estimate(b);
                    });
  all.resize(n);
  return all;
}

std::vector<std::string> VerifyReport::Failures() const {
  std::vector<std::string> failures;
  const VerifyTolerances& tol = tolerances;
  if (feasibility.defect.value > tol.defect) failures.push_back("defects");
  if (feasibility.path.value > tol.violation) failures.push_back("path constraints");
  if (feasibility.terminal.value > tol.violation)
    failures.push_back("terminal constraints");
  if (feasibility.bound.value > tol.violation) failures.push_back("bounds");
  if (tol.gate_propagation && !(propagation.max_scaled <= tol.propagation))
    failures.push_back("propagation");
  if (dense_path.worst.scaled > tol.dense_path)
    failures.push_back("dense path constraints");
  if (!(local_error.max_scaled <= tol.local_error)) failures.push_back("local error");
  if (!(model_range.max_excursion <= tol.model_range))
    failures.push_back("model validity range");
  return failures;
}

nlohmann::json ToJson(const LocalErrorReport& report) {
  using nlohmann::json;
  // Infinity (an integration that failed) has no JSON number: null, as nlohmann writes.
  json groups = json::array();
  for (const GroupLocalError& g : report.groups) {
    json segments = json::array();
    for (const SegmentLocalError& e : g.segments) {
      segments.push_back({{"t_start", e.t_start},
                          {"t_end", e.t_end},
                          {"max_scaled", e.max_scaled},
                          {"worst_state", e.worst_state},
                          {"t_of_max", e.t_of_max},
                          {"full_state_max_scaled", e.full_state_max_scaled},
                          {"full_state_worst_state", e.full_state_worst_state}});
    }
    groups.push_back({{"group", g.name},
                      {"max_scaled", g.max_scaled},
                      {"median_scaled", g.median_scaled},
                      {"worst_segment", g.worst_segment},
                      {"full_state_max_scaled", g.full_state_max_scaled},
                      {"segments", segments}});
  }
  json worst = json::object();
  if (!report.groups.empty()) {
    const GroupLocalError& g = report.groups[report.worst_group];
    const SegmentLocalError& e = g.segments[report.worst_segment];
    worst = {{"group", g.name},
             {"segment", report.worst_segment},
             {"state", report.worst_state},
             {"t_start", e.t_start},
             {"t_end", e.t_end}};
  }
  return {{"what",
           "each segment of each group restarted from the collocated state at its "
           "start; that group's states integrated with the other groups' from their "
           "interpolants, compared with its interpolants inside the segment "
           "(full_state_*: every state integrated)"},
          {"points_per_segment", report.points_per_segment},
          {"max_scaled", report.max_scaled},
          {"worst", worst},
          {"full_state_max_scaled", report.full_state_max_scaled},
          {"groups", groups}};
}

nlohmann::json ToJson(const VerifyReport& report) {
  using nlohmann::json;
  const VerifyTolerances& tol = report.tolerances;
  json residuals = json::array();
  for (const ResidualWorst& r : report.residuals) {
    residuals.push_back({{"kind", r.kind},
                         {"group", r.group},
                         {"max_scaled", r.scaled},
                         {"max_own_units", r.own_units},
                         {"where", r.where}});
  }
  const FeasibilityReport& f = report.feasibility;
  auto worst = [](const Worst& w) {
    return json{{"value", w.value}, {"where", w.where}};
  };
  json states = json::array();
  for (const StateError& e : report.propagation.states) {
    states.push_back({{"state", e.name},
                      {"max_si", e.max_si},
                      {"max_scaled", e.max_scaled},
                      {"t_of_max", e.t_of_max},
                      {"touchdown_si", e.touchdown_si},
                      {"touchdown_scaled", e.touchdown_scaled}});
  }
  const PropagationReport& p = report.propagation;
  auto violation = [](const PathPointViolation& v) {
    return json{{"constraint", v.constraint},
                {"violation", v.violation},
                {"scaled", v.scaled},
                {"t", v.t},
                {"segment", v.segment}};
  };
  json per_constraint = json::array();
  for (const PathPointViolation& v : report.dense_path.per_constraint)
    per_constraint.push_back(violation(v));
  json ranges = json::array();
  for (const RangeExcursion& e : report.model_range.per_quantity) {
    json r = {{"quantity", e.quantity},
              {"source", e.source},
              {"lower", e.range.lower},
              {"upper", e.range.upper},
              {"largest_excursion", e.excursion}};
    if (report.model_range.points > 0) {
      r["min"] = e.min;
      r["max"] = e.max;
      r["value_at_largest_excursion"] = e.value;
      r["t"] = e.t;
      r["segment"] = e.segment;
    }
    ranges.push_back(r);
  }
  json failures = report.Failures();
  return {{"tolerances",
           {{"max_scaled_defect", tol.defect},
            {"max_violation_at_points", tol.violation},
            {"max_scaled_dense_path_violation", tol.dense_path},
            {"max_scaled_propagation_error", tol.propagation},
            {"propagation_gates", tol.gate_propagation},
            {"max_scaled_local_error", tol.local_error},
            {"max_model_range_excursion", tol.model_range}}},
          {"residuals",
           {{"defect", worst(f.defect)},
            {"path", worst(f.path)},
            {"terminal", worst(f.terminal)},
            {"bound", worst(f.bound)},
            {"by_kind_and_group", residuals}}},
          {"propagation",
           {{"integrator", p.integrator},
            {"relative_tolerance", p.options.relative_tolerance},
            {"absolute_tolerance", p.options.absolute_tolerance},
            {"steps", p.steps},
            {"compared_at", "every node of each group"},
            {"max_scaled", p.max_scaled},
            {"worst_state", p.worst_state},
            {"worst_t", p.worst_t},
            {"states", states},
            {"within_tolerance_until_t", p.WithinUntil(tol.propagation)},
            {"per_segment",
             {{"what",
               "restarted from the collocated state at each finest segment start, "
               "compared at its end"},
              {"max_scaled", p.segment_max_scaled},
              {"worst_state", p.segment_worst_state},
              {"worst_segment", p.segment_worst}}},
            {"node_t", p.node_t},
            {"node_max_scaled", p.node_max_scaled}}},
          {"dense_path",
           {{"points_per_finest_segment", report.dense_path.points_per_segment},
            {"points", report.dense_path.points},
            {"worst", violation(report.dense_path.worst)},
            {"per_constraint", per_constraint}}},
          {"local_error", ToJson(report.local_error)},
          {"perturbation_growth", ToJson(report.perturbation_growth)},
          {"total_variation", ToJson(report.variation)},
          {"stiffness", ToJson(report.stiffness)},
          {"model_range",
           {{"what",
             "quantities the problem's model is valid for only inside a range, at the "
             "dense path points; excursion in the quantity's own units"},
            {"points", report.model_range.points},
            {"max_excursion", report.model_range.max_excursion},
            {"per_quantity", ranges}}},
          {"within_tolerances", report.ok()},
          {"failed", failures}};
}

std::string Describe(const VerifyReport& report) {
  std::string s = "residuals rebuilt from the file (worst of each kind and group):\n";
  for (const ResidualWorst& r : report.residuals) {
    s += "  " + r.kind + " " + r.group + ": " + Format("%.3e", r.scaled) + " scaled, " +
         Format("%.3e", r.own_units) + " own units at " + r.where + "\n";
  }
  const PropagationReport& p = report.propagation;
  s += "propagation (" + p.integrator + ", rtol " +
       Format("%.0e", p.options.relative_tolerance) + ", atol " +
       Format("%.0e", p.options.absolute_tolerance) + ", " + std::to_string(p.steps) +
       " steps), propagated - collocated at the nodes:\n";
  s += "  state       max (SI)    scaled    at t [s]   touchdown (SI)  scaled\n";
  for (const StateError& e : p.states) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-8s %11.3e %9.2e %10.2f %15.3e %9.2e\n",
                  e.name.c_str(), e.max_si, e.max_scaled, e.t_of_max, e.touchdown_si,
                  e.touchdown_scaled);
    s += line;
  }
  s += "  worst scaled: " + Format("%.3e", p.max_scaled) + " (" + p.worst_state +
       " at t = " + Format("%.2f", p.worst_t) + " s); every state within " +
       Format("%.0e", report.tolerances.propagation) + " scaled up to t = " +
       Format("%.2f", p.WithinUntil(report.tolerances.propagation)) + " s\n";
  s += "  restarted at each finest segment from the collocated state: worst scaled " +
       Format("%.3e", p.segment_max_scaled) + " (" + p.segment_worst_state +
       " at the end of segment " + std::to_string(p.segment_worst) + ")\n";
  const DensePathReport& d = report.dense_path;
  s += "dense path check (" + std::to_string(d.points_per_segment) +
       " points per finest segment, " + std::to_string(d.points) + " points):\n";
  for (const PathPointViolation& v : d.per_constraint) {
    s += "  " + v.constraint + ": worst violation " + Format("%.3e", v.violation) +
         " (scaled " + Format("%.2e", v.scaled) + ") at t = " + Format("%.3f", v.t) +
         " s, finest segment " + std::to_string(v.segment) + "\n";
  }
  s += Describe(report.perturbation_growth);
  s += Describe(report.local_error);
  s += Describe(report.variation);
  s += Describe(report.stiffness);
  const ModelRangeReport& m = report.model_range;
  if (!m.per_quantity.empty()) {
    s += "model validity range (at the " + std::to_string(m.points) +
         " dense points; the model extrapolates outside):\n";
    for (const RangeExcursion& e : m.per_quantity) {
      s += "  " + e.quantity + " in [" + Format("%g", e.range.lower) + ", " +
           Format("%g", e.range.upper) + "] (" + e.source + "): seen [" +
           Format("%.4f", e.min) + ", " + Format("%.4f", e.max) + "], ";
      s += e.excursion > 0
               ? "largest excursion " + Format("%.4g", e.excursion) + " (" +
                     Format("%.4f", e.value) + " at t = " + Format("%.3f", e.t) +
                     " s, finest segment " + std::to_string(e.segment) + ")\n"
               : "inside everywhere\n";
    }
  }
  const VerifyTolerances& tol = report.tolerances;
  s += "tolerances: scaled defect " + Format("%.0e", tol.defect) +
       ", violations at the points " + Format("%.0e", tol.violation) +
       " (own units), dense path " + Format("%.0e", tol.dense_path) +
       " (scaled), propagation " + Format("%.0e", tol.propagation) +
       (tol.gate_propagation ? " (scaled)" : " (scaled, reported, not a check)") +
       ", local error " + Format("%.0e", tol.local_error) +
       " (scaled), model range excursion " + Format("%g", tol.model_range) +
       " (own units)\n";
  const std::vector<std::string> failures = report.Failures();
  if (failures.empty()) {
    s += "within tolerances\n";
  } else {
    s += "NOT within tolerances:";
    for (const std::string& f : failures) s += " " + f;
    s += "\n";
  }
  return s;
}

std::string Describe(const LocalErrorReport& report, int worst) {
  std::string s =
      "local error estimate (each segment restarted from the collocated state, its "
      "group integrated against the others' interpolants, " +
      std::to_string(report.points_per_segment) + " points per segment), scaled:\n";
  s += "  group        segments   max        median     full-state max\n";
  for (const GroupLocalError& g : report.groups) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-12s %8zu   %9.3e  %9.3e  %9.3e\n",
                  g.name.c_str(), g.segments.size(), g.max_scaled, g.median_scaled,
                  g.full_state_max_scaled);
    s += line;
  }
  s += "  largest:\n";
  for (const auto& [g, i] : report.WorstSegments(worst)) {
    const SegmentLocalError& e = report.groups[g].segments[i];
    char line[200];
    std::snprintf(line, sizeof line,
                  "    %-12s segment %4d  [%8.3f, %8.3f] s  %9.3e  %s at t = %.3f s\n",
                  report.groups[g].name.c_str(), i, e.t_start, e.t_end, e.max_scaled,
                  e.worst_state.c_str(), e.t_of_max);
    s += line;
  }
  s += "  worst scaled: " + Format("%.3e", report.max_scaled) +
       "; with every state integrated: " + Format("%.3e", report.full_state_max_scaled) +
       "\n";
  return s;
}

}  // namespace ttc
