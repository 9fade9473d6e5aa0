#include "src/io/solution_file.h"

#include <iomanip>
#include <memory>
#include <set>

#include "aero/scalar.h"
#include "src/io/atomic_file.h"

namespace ttc {
namespace {

bool IsAngle(const std::string& name) {
  static const std::set<std::string> angles = {"phi", "lambda", "gamma", "psi"};
  return angles.count(name) > 0 || name.rfind("d_", 0) == 0;
}
bool IsRate(const std::string& name) {
  return name == "wx" || name == "wy" || name == "wz";
}

std::string Column(const std::string& name) {
  if (IsAngle(name)) return name + "_deg";
  if (IsRate(name)) return name + "_deg_s";
  return name;
}
double ForPeople(const std::string& name, double v) {
  return IsAngle(name) || IsRate(name) ? v * kDegPerRad : v;
}

}  // namespace

nlohmann::json MeshSectionJson(const MeshOutcome& mesh) {
  nlohmann::json passes = nlohmann::json::array();
  for (const MeshPass& p : mesh.history) {
    nlohmann::json smoothing = p.smoothed;
    if (p.smoothed && !p.smoothing.steps.empty()) {
      nlohmann::json before = nlohmann::json::object(), after = nlohmann::json::object();
      for (const QuantityVariation& v : p.smoothing.variation_before)
        before[v.name] = v.total;
      for (const QuantityVariation& v : p.smoothing.variation_after)
        after[v.name] = v.total;
      smoothing = {{"steps", p.smoothing.steps.size()},
                   {"accepted", p.smoothing.accepted},
                   {"S_initial", p.smoothing.initial},
                   {"S_final", p.smoothing.final},
                   {"total_variation_before", before},
                   {"total_variation_after", after},
                   {"stopped_by", p.smoothing.stopped_by}};
    }
    nlohmann::json pass = {{"segments", p.scheme.segments},
                           {"max_local_error", p.max_error},
                           {"group_max_local_error", p.group_max_error},
                           {"objective", p.objective},
                           {"feasible", p.feasible},
                           {"split_fraction", p.split_fraction},
                           {"solver_iterations", p.iterations},
                           {"null_space_smoothing", smoothing},
                           {"wall_time_s", p.seconds}};
    // Only a pass that did not solve the problem's own model says which one it solved:
    // its objective and feasibility are that model's (--first-mesh-on-easier-model).
    if (!p.easier_model.empty()) pass["easier_model"] = p.easier_model;
    passes.push_back(pass);
  }
  return {{"tolerance", mesh.tolerance},
          {"max_local_error", mesh.local_error.max_scaled},
          {"converged", mesh.mesh_converged},
          {"message", mesh.message},
          {"passes", passes}};
}

nlohmann::json AccuracySectionJson(const LocalErrorReport& estimate, double tolerance) {
  nlohmann::json a = ToJson(estimate);
  a["tolerance"] = tolerance;
  return a;
}

nlohmann::json SolutionJson(const ProblemSpec& spec, const Scheme& scheme,
                            const VariableLayout& layout, bool rate_damping,
                            const std::string& objective_name,
                            const SolutionStatus& status, const SolutionSize& size) {
  using nlohmann::json;
  const double T = *layout.final_time();
  json groups = json::array(), nodes = json::object();
  for (int g = 0; g < layout.num_groups(); ++g) {
    json names = json::array();
    for (const NamedQuantity& q : spec.groups[g].states) names.push_back(q.name);
    groups.push_back({{"name", spec.groups[g].name},
                      {"segments", layout.grid(g).segments},
                      {"states", names}});
    json t = json::array(), x = json::array();
    for (int n = 0; n < layout.grid(g).num_nodes(); ++n) {
      t.push_back(layout.grid(g).node_tau[n] * T);
      const double* v = layout.state(g, n);
      x.push_back(std::vector<double>(v, v + layout.num_states(g)));
    }
    nodes[spec.groups[g].name] = {{"t", t}, {"x", x}};
  }
  json controls = json::array();
  for (const NamedQuantity& q : spec.controls) controls.push_back(q.name);
  json ct = json::array(), cu = json::array();
  for (int p = 0; p < layout.num_control_points(); ++p) {
    ct.push_back(layout.control_grid().control_tau[p] * T);
    const double* u = layout.control(p);
    cu.push_back(std::vector<double>(u, u + layout.num_controls()));
  }
  const auto [group, component] = layout.LocateState(spec.objective_state);
  const double objective =
      layout.state(group, layout.grid(group).num_nodes() - 1)[component];
  return {{"format", "hl20-collocation-solution/1"},
          {"problem", spec.name},
          {"scheme",
           {{"name", scheme.name},
            {"groups", groups},
            {"controls", controls},
            {"control_grid", spec.groups.front().name}}},
          {"model",
           {{"aero", "NASA TM-4302"},
            {"rate_damping", rate_damping},
            {"atmosphere", "USSA76"}}},
          {"final_time", T},
          {"objective", {{"name", objective_name}, {"value", objective}}},
          {"status",
           {{"converged", status.converged},
            {"feasible", status.feasible},
            {"max_scaled_defect", status.max_scaled_defect},
            {"max_path_violation", status.max_path_violation},
            {"max_bound_violation", status.max_bound_violation},
            {"homotopy_steps", status.homotopy_steps},
            {"solver_iterations", status.solver_iterations},
            {"wall_time_s", status.wall_time_s},
            {"message", status.message}}},
          {"size",
           {{"nlp_parameters", size.paper.nlp_parameters},
            {"nlp_constraints", size.paper.nlp_constraints},
            {"jacobian_dense_elements", size.paper.jacobian_dense_elements},
            {"jacobian_structural_nonzeros", size.structural_nonzeros},
            {"solver_parameters", size.solver_parameters},
            {"solver_residuals", size.solver_residuals}}},
          {"nodes", nodes},
          {"control_points", {{"t", ct}, {"u", cu}}}};
}

void WriteSolution(const nlohmann::json& solution, const ProblemSpec& spec,
                   const VariableLayout& layout, const std::string& directory,
                   const std::string& stem) {
  const std::string base = directory + "/" + stem;
  AtomicFile json_file(base + ".json");
  json_file.stream() << solution.dump(1) << "\n";
  std::vector<std::unique_ptr<AtomicFile>> csvs;
  const double T = *layout.final_time();
  for (int g = 0; g < layout.num_groups(); ++g) {
    csvs.push_back(
        std::make_unique<AtomicFile>(base + "_" + spec.groups[g].name + ".csv"));
    std::ostream& out = csvs.back()->stream();
    out << std::setprecision(17) << "t";
    for (const NamedQuantity& q : spec.groups[g].states) out << "," << Column(q.name);
    out << "\n";
    for (int n = 0; n < layout.grid(g).num_nodes(); ++n) {
      out << layout.grid(g).node_tau[n] * T;
      for (int k = 0; k < layout.num_states(g); ++k) {
        out << "," << ForPeople(spec.groups[g].states[k].name, layout.state(g, n)[k]);
      }
      out << "\n";
    }
  }
  csvs.push_back(std::make_unique<AtomicFile>(base + "_controls.csv"));
  std::ostream& out = csvs.back()->stream();
  out << std::setprecision(17) << "t";
  for (const NamedQuantity& q : spec.controls) out << "," << Column(q.name);
  out << "\n";
  for (int p = 0; p < layout.num_control_points(); ++p) {
    out << layout.control_grid().control_tau[p] * T;
    for (int k = 0; k < layout.num_controls(); ++k) {
      out << "," << ForPeople(spec.controls[k].name, layout.control(p)[k]);
    }
    out << "\n";
  }
  // Each file is atomic, the set is not: the JSON goes last, so that whoever sees a new
  // solution.json sees the CSVs of the same solve beside it (an interruption between
  // renames leaves new CSVs beside the previous JSON, never a half-written file).
  for (auto& csv : csvs) csv->Commit();
  json_file.Commit();
}

}  // namespace ttc
