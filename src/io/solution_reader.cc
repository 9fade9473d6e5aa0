#include "src/io/solution_reader.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "src/io/json_fields.h"
#include "src/transcription/grid.h"

namespace ttc {
namespace {

using nlohmann::json;

constexpr char kFormat[] = "hl20-collocation-solution/1";

std::string Index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// One JSON object being read: unknown keys, missing keys and wrong types are errors.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) throw SolutionFileError(path_, "must be an object");
  }
  // Unknown keys are reported once every known one has been read.
  void Finish() const {
    for (const auto& item : j_.items()) {
      if (!used_.count(item.key()))
        throw SolutionFileError(Path(item.key()), "unknown key");
    }
  }
  std::string Path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  const json& Get(const std::string& key) {
    used_.insert(key);
    if (!j_.contains(key)) throw SolutionFileError(Path(key), "missing");
    return j_.at(key);
  }
  double Number(const std::string& key) { return FiniteNumber(Get(key), Path(key)); }
  int Integer(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_number_integer()) throw SolutionFileError(Path(key), "must be an integer");
    return v.get<int>();
  }
  int64_t Integer64(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_number_integer()) throw SolutionFileError(Path(key), "must be an integer");
    return v.get<int64_t>();
  }
  std::string String(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_string()) throw SolutionFileError(Path(key), "must be a string");
    return v.get<std::string>();
  }
  bool Has(const std::string& key) const { return j_.contains(key); }
  bool Bool(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_boolean()) throw SolutionFileError(Path(key), "must be true or false");
    return v.get<bool>();
  }
  ObjectReader Object(const std::string& key) {
    return ObjectReader(Get(key), Path(key));
  }
  const json& Array(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_array()) throw SolutionFileError(Path(key), "must be an array");
    return v;
  }

  // NaN and Inf are not JSON; the writer stores them as null, which lands here too.
  static double FiniteNumber(const json& v, const std::string& path) {
    if (!v.is_number()) throw SolutionFileError(path, "must be a finite number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw SolutionFileError(path, "must be finite");
    return d;
  }

 private:
  const json& j_;
  std::string path_;
  std::set<std::string> used_;
};

std::vector<std::string> StringArray(ObjectReader& r, const std::string& key) {
  const json& a = r.Array(key);
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!a[i].is_string())
      throw SolutionFileError(Index(r.Path(key), i), "must be a string");
    if (!seen.insert(a[i].get<std::string>()).second)
      throw SolutionFileError(Index(r.Path(key), i), "repeats a name");
    out.push_back(a[i].get<std::string>());
  }
  if (out.empty()) throw SolutionFileError(r.Path(key), "must not be empty");
  return out;
}

// Times: `count` finite numbers, strictly increasing, at tau * T of the grid.
std::vector<double> ReadTimes(const json& a, const std::string& path,
                              const std::vector<double>& tau, double final_time) {
  if (!a.is_array()) throw SolutionFileError(path, "must be an array");
  if (a.size() != tau.size()) {
    throw SolutionFileError(path, "has " + std::to_string(a.size()) +
                                      " times, the scheme needs " +
                                      std::to_string(tau.size()));
  }
  std::vector<double> t;
  const double tolerance = 1e-9 * std::max(1.0, final_time);
  for (size_t k = 0; k < a.size(); ++k) {
    t.push_back(ObjectReader::FiniteNumber(a[k], Index(path, k)));
    if (k > 0 && !(t[k] > t[k - 1]))
      throw SolutionFileError(Index(path, k), "times must increase");
    if (std::abs(t[k] - tau[k] * final_time) > tolerance) {
      throw SolutionFileError(Index(path, k), "is not on the scheme's grid (expected " +
                                                  std::to_string(tau[k] * final_time) +
                                                  ")");
    }
  }
  return t;
}

std::vector<std::vector<double>> ReadRows(const json& a, const std::string& path,
                                          size_t rows, size_t columns) {
  if (!a.is_array()) throw SolutionFileError(path, "must be an array");
  if (a.size() != rows) {
    throw SolutionFileError(path, "has " + std::to_string(a.size()) + " rows, expected " +
                                      std::to_string(rows));
  }
  std::vector<std::vector<double>> out;
  for (size_t k = 0; k < rows; ++k) {
    const std::string row_path = Index(path, k);
    if (!a[k].is_array()) throw SolutionFileError(row_path, "must be an array");
    if (a[k].size() != columns) {
      throw SolutionFileError(row_path, "has " + std::to_string(a[k].size()) +
                                            " values, expected " +
                                            std::to_string(columns));
    }
    std::vector<double> row;
    for (size_t i = 0; i < columns; ++i)
      row.push_back(ObjectReader::FiniteNumber(a[k][i], Index(row_path, i)));
    out.push_back(std::move(row));
  }
  return out;
}

void ReadScheme(ObjectReader scheme, SolutionData* s) {
  s->scheme_name = scheme.String("name");
  const json& groups = scheme.Array("groups");
  if (groups.empty()) throw SolutionFileError(scheme.Path("groups"), "must not be empty");
  std::vector<int> segments;
  for (size_t g = 0; g < groups.size(); ++g) {
    ObjectReader r(groups[g], Index(scheme.Path("groups"), g));
    SolutionGroup group;
    group.name = r.String("name");
    group.segments = r.Integer("segments");
    if (group.segments < 1)
      throw SolutionFileError(r.Path("segments"), "must be positive");
    group.states = StringArray(r, "states");
    r.Finish();
    for (const SolutionGroup& other : s->groups) {
      if (other.name == group.name)
        throw SolutionFileError(r.Path("name"), "repeats a group");
    }
    segments.push_back(group.segments);
    s->groups.push_back(std::move(group));
  }
  // Nesting is checked on the segment edges, once the node times are read (ReadNodes);
  // what the counts alone can tell is told here: nested grids never have fewer segments
  // than a coarser one, and equal segments nest only when each count divides the next.
  for (size_t g = 1; g < segments.size(); ++g) {
    if (segments[g] < segments[g - 1]) {
      throw SolutionFileError(scheme.Path("groups"),
                              "group " + std::to_string(g) + ": " +
                                  std::to_string(segments[g]) +
                                  " segments, fewer than the coarser group's " +
                                  std::to_string(segments[g - 1]));
    }
  }
  if (s->scheme_name == "standard") {
    for (size_t g = 1; g < segments.size(); ++g) {
      if (segments[g] != segments[0]) {
        throw SolutionFileError(Index(scheme.Path("groups"), g) + ".segments",
                                "a standard scheme has one segment count");
      }
    }
  }
  s->controls = StringArray(scheme, "controls");
  s->control_grid = scheme.String("control_grid");
  if (s->control_grid != s->groups.front().name) {
    throw SolutionFileError(
        scheme.Path("control_grid"),
        "must be the coarsest group, '" + s->groups.front().name + "'");
  }
  scheme.Finish();
}

void ReadStatus(ObjectReader r, SolutionStatus* status) {
  status->converged = r.Bool("converged");
  status->feasible = r.Bool("feasible");
  status->max_scaled_defect = r.Number("max_scaled_defect");
  status->max_path_violation = r.Number("max_path_violation");
  status->max_bound_violation = r.Number("max_bound_violation");
  status->homotopy_steps = r.Integer("homotopy_steps");
  status->solver_iterations = r.Integer("solver_iterations");
  status->wall_time_s = r.Number("wall_time_s");
  status->message = r.String("message");
  r.Finish();
}

void ReadSize(ObjectReader r, SolutionSize* size) {
  size->paper.nlp_parameters = r.Integer64("nlp_parameters");
  size->paper.nlp_constraints = r.Integer64("nlp_constraints");
  size->paper.jacobian_dense_elements = r.Integer64("jacobian_dense_elements");
  size->structural_nonzeros = r.Integer64("jacobian_structural_nonzeros");
  size->solver_parameters = r.Integer("solver_parameters");
  size->solver_residuals = r.Integer("solver_residuals");
  r.Finish();
}

// The segment edges of a group from its node times: equal segments when the times are
// on them, else the lattice they sit on (a refined mesh, solution-format.md).
SegmentEdges EdgesOfTimes(const json& a, const std::string& path, int segments,
                          double final_time) {
  if (!a.is_array()) throw SolutionFileError(path, "must be an array");
  const size_t expected = 2 * static_cast<size_t>(segments) + 1;
  if (a.size() != expected) {
    throw SolutionFileError(path, "has " + std::to_string(a.size()) +
                                      " times, the scheme needs " +
                                      std::to_string(expected));
  }
  std::vector<double> tau;
  for (size_t k = 0; k < a.size(); ++k) {
    tau.push_back(ObjectReader::FiniteNumber(a[k], Index(path, k)) / final_time);
    if (k > 0 && !(tau[k] > tau[k - 1]))
      throw SolutionFileError(Index(path, k), "times must increase");
  }
  std::string why;
  const SegmentEdges edges =
      EdgesFromNodeTau(tau, 1e-9 * std::max(1.0, final_time) / final_time, &why);
  if (edges.edges.empty()) {
    // Name the first time off the equal-segment grid, if one is.
    ReadTimes(a, path, MakeGroupGrid("", segments).node_tau, final_time);
    throw SolutionFileError(path, why);
  }
  return edges;
}

void ReadNodes(ObjectReader nodes, SolutionData* s) {
  std::vector<SegmentEdges> edges;
  for (SolutionGroup& group : s->groups) {
    ObjectReader r = nodes.Object(group.name);
    group.edges = EdgesOfTimes(r.Get("t"), r.Path("t"), group.segments, s->final_time);
    edges.push_back(group.edges);
    const GroupGrid grid = MakeGroupGrid(group.name, group.edges);
    group.t = ReadTimes(r.Get("t"), r.Path("t"), grid.node_tau, s->final_time);
    group.x =
        ReadRows(r.Get("x"), r.Path("x"), grid.node_tau.size(), group.states.size());
    r.Finish();
  }
  nodes.Finish();
  const std::string nesting = ValidateNesting(edges);
  if (!nesting.empty()) throw SolutionFileError("scheme.groups", nesting);
}

void ReadControlPoints(ObjectReader r, SolutionData* s) {
  const GroupGrid grid = MakeGroupGrid(s->groups.front().name, s->groups.front().edges);
  s->control_t = ReadTimes(r.Get("t"), r.Path("t"), grid.control_tau, s->final_time);
  s->control_u =
      ReadRows(r.Get("u"), r.Path("u"), grid.control_tau.size(), s->controls.size());
  r.Finish();
}

}  // namespace

Scheme SolutionData::scheme() const {
  Scheme s{scheme_name, {}, {}};
  bool uniform = true;
  for (const SolutionGroup& g : groups) {
    s.segments.push_back(g.segments);
    uniform = uniform && g.edges.uniform();
  }
  if (!uniform) {
    for (const SolutionGroup& g : groups) s.edges.push_back(g.edges);
  }
  return s;
}

SolutionData ParseSolution(const json& document) {
  ObjectReader root(document, "");
  SolutionData s;
  const std::string format = root.String("format");
  if (format != kFormat)
    throw SolutionFileError("format", "must be \"" + std::string(kFormat) + "\"");
  s.problem = root.String("problem");
  ReadScheme(root.Object("scheme"), &s);
  {
    ObjectReader model = root.Object("model");
    s.aero = model.String("aero");
    s.rate_damping = model.Bool("rate_damping");
    s.atmosphere = model.String("atmosphere");
    model.Finish();
  }
  s.final_time = root.Number("final_time");
  if (!(s.final_time > 0)) throw SolutionFileError("final_time", "must be positive");
  {
    ObjectReader objective = root.Object("objective");
    s.objective_name = objective.String("name");
    s.objective_value = objective.Number("value");
    objective.Finish();
  }
  ReadStatus(root.Object("status"), &s.status);
  ReadSize(root.Object("size"), &s.size);
  ReadNodes(root.Object("nodes"), &s);
  ReadControlPoints(root.Object("control_points"), &s);
  // Optional sections (solution-format.md): what a reader needs of them is read
  // strictly; the rest is for people and other tools.
  if (root.Has("mesh")) {
    ObjectReader mesh = root.Object("mesh");
    s.mesh_tolerance = mesh.Number("tolerance");
    if (!(s.mesh_tolerance > 0))
      throw SolutionFileError("mesh.tolerance", "must be positive");
  }
  if (root.Has("optimality")) {
    ObjectReader optimality = root.Object("optimality");
    s.has_optimality = true;
    s.stationarity = optimality.Number("stationarity");
    s.complementarity = optimality.Number("complementarity");
    if (s.stationarity < 0)
      throw SolutionFileError("optimality.stationarity", "must not be negative");
    if (s.complementarity < 0)
      throw SolutionFileError("optimality.complementarity", "must not be negative");
  }
  if (root.Has("multipliers")) {
    ObjectReader multipliers = root.Object("multipliers");
    const json& defects = multipliers.Get("defects");
    if (!defects.is_object())
      throw SolutionFileError("multipliers.defects", "must be an object");
    for (const SolutionGroup& g : s.groups) {
      const std::string path = "multipliers.defects." + g.name;
      if (!defects.contains(g.name)) throw SolutionFileError(path, "missing");
      const json& segments = defects.at(g.name);
      if (!segments.is_array() || static_cast<int>(segments.size()) != g.segments)
        throw SolutionFileError(
            path, "must hold one array per segment (" + std::to_string(g.segments) + ")");
      for (size_t i = 0; i < segments.size(); ++i) {
        const std::string at = path + "[" + std::to_string(i) + "]";
        if (!segments[i].is_array() || segments[i].size() != 2 * g.states.size())
          throw SolutionFileError(
              at, "must hold 2 x " + std::to_string(g.states.size()) + " numbers");
        for (size_t k = 0; k < segments[i].size(); ++k)
          ObjectReader::FiniteNumber(segments[i][k], at + "[" + std::to_string(k) + "]");
      }
    }
    s.multipliers = root.Get("multipliers");
  }
  for (const char* section :
       {"accuracy", "smoothing", "null_space_smoothing", "diagnosis"}) {
    if (root.Has(section)) root.Object(section);  // an object, not read further
  }
  root.Finish();
  return s;
}

SolutionData ReadSolutionFile(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw SolutionFileError("", "cannot read " + file);
  std::stringstream text;
  text << in.rdbuf();
  json document;
  try {
    document = ParseJsonNamingFields(text.str());
  } catch (const JsonFieldError& e) {
    throw SolutionFileError(e.path() == "(document)" ? "" : e.path(), e.what_here());
  }
  return ParseSolution(document);
}

void LoadIntoLayout(const SolutionData& data, const ProblemSpec& spec,
                    VariableLayout* layout) {
  if (data.problem != spec.name) {
    throw SolutionFileError("problem",
                            "is '" + data.problem + "', expected '" + spec.name + "'");
  }
  if (data.groups.size() != spec.groups.size()) {
    throw SolutionFileError("scheme.groups", "has " + std::to_string(data.groups.size()) +
                                                 " groups, the problem " +
                                                 std::to_string(spec.groups.size()));
  }
  for (size_t g = 0; g < spec.groups.size(); ++g) {
    const std::string path = Index("scheme.groups", g);
    const SolutionGroup& group = data.groups[g];
    if (group.name != spec.groups[g].name)
      throw SolutionFileError(path + ".name", "expected '" + spec.groups[g].name + "'");
    if (group.states.size() != spec.groups[g].states.size())
      throw SolutionFileError(path + ".states", "are not the problem's states");
    for (size_t k = 0; k < group.states.size(); ++k) {
      if (group.states[k] != spec.groups[g].states[k].name) {
        throw SolutionFileError(Index(path + ".states", k),
                                "expected '" + spec.groups[g].states[k].name + "'");
      }
    }
    if (layout->grid(static_cast<int>(g)).segments != group.segments)
      throw SolutionFileError(path + ".segments", "differs from the layout's");
    if (layout->grid(static_cast<int>(g)).edges != group.edges) {
      throw SolutionFileError("nodes." + group.name + ".t",
                              "the segments differ from the layout's");
    }
  }
  if (data.controls.size() != spec.controls.size())
    throw SolutionFileError("scheme.controls", "are not the problem's controls");
  for (size_t k = 0; k < data.controls.size(); ++k) {
    if (data.controls[k] != spec.controls[k].name) {
      throw SolutionFileError(Index("scheme.controls", k),
                              "expected '" + spec.controls[k].name + "'");
    }
  }
  *layout->final_time() = data.final_time;
  for (int g = 0; g < layout->num_groups(); ++g) {
    for (int n = 0; n < layout->grid(g).num_nodes(); ++n) {
      std::copy(data.groups[g].x[n].begin(), data.groups[g].x[n].end(),
                layout->state(g, n));
    }
  }
  for (int p = 0; p < layout->num_control_points(); ++p) {
    std::copy(data.control_u[p].begin(), data.control_u[p].end(), layout->control(p));
  }
}

}  // namespace ttc
