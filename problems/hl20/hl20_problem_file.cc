#include "problems/hl20/hl20_problem_file.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

namespace ttc::hl20 {
namespace {

using nlohmann::json;

// A JSON object being read: unknown keys, missing keys and wrong types are errors.
class Reader {
 public:
  Reader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) throw ProblemFileError(path_, "must be an object");
  }
  ~Reader() noexcept(false) {
    if (std::uncaught_exceptions() > 0) return;
    for (const auto& item : j_.items()) {
      if (!used_.count(item.key()))
        throw ProblemFileError(Path(item.key()), "unknown key");
    }
  }
  std::string Path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  bool Has(const std::string& key) const { return j_.contains(key); }
  const json& Get(const std::string& key) {
    used_.insert(key);
    if (!j_.contains(key)) throw ProblemFileError(Path(key), "missing");
    return j_.at(key);
  }
  double Number(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_number()) throw ProblemFileError(Path(key), "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw ProblemFileError(Path(key), "must be finite");
    return d;
  }
  int Integer(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_number_integer()) throw ProblemFileError(Path(key), "must be an integer");
    return v.get<int>();
  }
  std::string String(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_string()) throw ProblemFileError(Path(key), "must be a string");
    return v.get<std::string>();
  }
  bool Bool(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_boolean()) throw ProblemFileError(Path(key), "must be true or false");
    return v.get<bool>();
  }
  Reader Object(const std::string& key) { return Reader(Get(key), Path(key)); }

 private:
  const json& j_;
  std::string path_;
  std::set<std::string> used_;
};

// A quantity's key in the file and its factor to SI/rad.
struct Key {
  std::string key;
  double to_internal;
};
Key KeyOf(const std::string& name) {
  static const std::set<std::string> angles = {"phi",    "lambda", "gamma",  "psi",
                                               "d_bful", "d_bfur", "d_bfll", "d_bflr",
                                               "d_wfl",  "d_wfr",  "d_r"};
  static const std::set<std::string> rates = {"wx", "wy", "wz"};
  if (angles.count(name)) return {name + "_deg", kRadPerDeg};
  if (rates.count(name)) return {name + "_deg_s", kRadPerDeg};
  return {name, 1.0};
}

ScalarBounds ReadBounds(Reader r, double factor) {
  ScalarBounds b{r.Number("lower") * factor, r.Number("upper") * factor};
  if (b.lower > b.upper) throw ProblemFileError(r.Path("lower"), "is above upper");
  return b;
}

int StateIndex(const ProblemSpec& spec, const std::string& key, const std::string& path) {
  for (int k = 0; k < spec.num_states(); ++k) {
    if (KeyOf(spec.state(k).name).key == key) return k;
  }
  throw ProblemFileError(path, "is not a state");
}

std::vector<FixedState> ReadConditions(const json& j, const std::string& path,
                                       const ProblemSpec& spec) {
  if (!j.is_object()) throw ProblemFileError(path, "must be an object");
  std::vector<FixedState> out;
  for (const auto& item : j.items()) {
    const std::string p = path + "." + item.key();
    const int k = StateIndex(spec, item.key(), p);
    if (!item.value().is_number() || !std::isfinite(item.value().get<double>())) {
      throw ProblemFileError(p, "must be a finite number");
    }
    const double v = item.value().get<double>() * KeyOf(spec.state(k).name).to_internal;
    const ScalarBounds& b = spec.state(k).bounds;
    if (v < b.lower || v > b.upper)
      throw ProblemFileError(p, "is outside the state's bounds");
    out.push_back({k, v});
  }
  return out;
}

}  // namespace

Hl20Setup ReadHl20ProblemFile(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file);
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw ProblemFileError("(file)", std::string("not valid JSON: ") + e.what());
  }
  Hl20Setup setup;
  Reader root(j, "");
  if (root.String("format") != "ttc-problem/1") {
    throw ProblemFileError("format", "must be \"ttc-problem/1\"");
  }
  if (root.String("problem") != "hl20-approach-landing") {
    throw ProblemFileError("problem", "must be \"hl20-approach-landing\"");
  }
  root.String("source");

  Vehicle vehicle;
  {
    Reader v = root.Object("vehicle");
    vehicle.mass = v.Number("mass_kg");
    vehicle.ixx = v.Number("ixx_kg_m2");
    vehicle.iyy = v.Number("iyy_kg_m2");
    vehicle.izz = v.Number("izz_kg_m2");
    vehicle.rate_damping = v.Bool("rate_damping");
    for (const char* k : {"mass_kg", "ixx_kg_m2", "iyy_kg_m2", "izz_kg_m2"}) {
      if (v.Number(k) <= 0) throw ProblemFileError(v.Path(k), "must be positive");
    }
  }
  setup.problem = Hl20Problem(vehicle);
  ProblemSpec& spec = setup.problem.mutable_spec();
  {
    Reader r = root.Object("state_bounds");
    for (StateGroupDecl& g : spec.groups) {
      for (NamedQuantity& q : g.states) {
        const Key key = KeyOf(q.name);
        q.bounds = ReadBounds(r.Object(key.key), key.to_internal);
      }
    }
  }
  {
    Reader r = root.Object("control_bounds");
    for (NamedQuantity& q : spec.controls) {
      const Key key = KeyOf(q.name);
      q.bounds = ReadBounds(r.Object(key.key), key.to_internal);
    }
  }
  {
    Reader r = root.Object("path_constraints");
    spec.path_constraints[Hl20Problem::kPathAlpha].bounds =
        ReadBounds(r.Object("alpha_deg"), kRadPerDeg);
    spec.path_constraints[Hl20Problem::kPathGammaRate].bounds = {
        r.Number("gamma_rate_lower"), kUnbounded};
    spec.path_constraints[Hl20Problem::kPathQuaternionNorm].bounds =
        ReadBounds(r.Object("quaternion_norm"), 1.0);
  }
  {
    Reader r = root.Object("terminal_constraints");
    spec.terminal_constraints[0].bounds = ReadBounds(r.Object("sink_rate"), 1.0);
  }
  spec.initial_conditions =
      ReadConditions(root.Get("initial_conditions"), "initial_conditions", spec);
  spec.final_conditions =
      ReadConditions(root.Get("final_conditions"), "final_conditions", spec);
  spec.final_time.bounds = ReadBounds(root.Object("final_time"), 1.0);
  if (spec.final_time.bounds.lower <= 0)
    throw ProblemFileError("final_time.lower", "must be positive");
  if (root.String("objective") != "touchdown_velocity") {
    throw ProblemFileError("objective", "must be \"touchdown_velocity\"");
  }
  {
    Reader g = root.Object("guess");
    g.String("rule");
    setup.guess.final_time = g.Number("final_time");
    if (setup.guess.final_time < spec.final_time.bounds.lower ||
        setup.guess.final_time > spec.final_time.bounds.upper) {
      throw ProblemFileError("guess.final_time", "is outside final_time's bounds");
    }
    for (const auto& [name, values] : {std::pair{"initial", &setup.guess.initial},
                                       std::pair{"final", &setup.guess.final}}) {
      Reader end = g.Object(name);
      for (int k = 0; k < kNumTranslationalStates; ++k) {
        const Key key = KeyOf(spec.state(k).name);
        (*values)[k] = end.Number(key.key) * key.to_internal;
        const ScalarBounds& b = spec.state(k).bounds;
        if ((*values)[k] < b.lower || (*values)[k] > b.upper) {
          throw ProblemFileError(end.Path(key.key), "is outside the state's bounds");
        }
      }
    }
    Reader alpha = g.Object("alpha_deg");
    setup.guess.alpha_initial = alpha.Number("initial") * kRadPerDeg;
    setup.guess.alpha_final = alpha.Number("final") * kRadPerDeg;
  }
  {
    Reader s = root.Object("scheme");
    const std::string name = s.String("name");
    const int segments = s.Integer("segments");
    if (segments <= 0) throw ProblemFileError("scheme.segments", "must be positive");
    if (name == "standard") {
      setup.scheme = StandardScheme(2, segments);
    } else if (name == "two-timescale") {
      const int ratio = s.Integer("ratio");
      if (ratio <= 0) throw ProblemFileError("scheme.ratio", "must be positive");
      setup.scheme = TwoTimescaleScheme(2, segments, ratio);
    } else {
      throw ProblemFileError("scheme.name", "must be \"standard\" or \"two-timescale\"");
    }
    if (s.Has("ratio") && name == "standard") s.Integer("ratio");
  }
  {
    Reader h = root.Object("homotopy");
    setup.bracket = h.Number("bracket");
    setup.first_step = h.Number("first_step");
    if (setup.bracket <= 0)
      throw ProblemFileError("homotopy.bracket", "must be positive");
    if (setup.first_step <= 0)
      throw ProblemFileError("homotopy.first_step", "must be positive");
  }
  return setup;
}

}  // namespace ttc::hl20
