#include "problems/hl20/hl20_problem_file.h"

#include <climits>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <vector>

#include "src/io/json_fields.h"

namespace ttc::hl20 {
namespace {

using nlohmann::json;

json ParseJson(const std::string& text) {
  try {
    return ParseJsonNamingFields(text);
  } catch (const JsonFieldError& e) {
    throw ProblemFileError(e.path(), e.what_here());
  }
}

// A scalar as it was written, a long string shortened.
std::string Quoted(const json& v) {
  if (!v.is_string()) return v.dump();
  const std::string& s = v.get_ref<const std::string&>();
  return "\"" + (s.size() <= 60 ? s : s.substr(0, 60) + "...") + "\"";
}

// What was found instead, for an error: the type, and the value if it is a scalar (a
// whole object would make a message of any size).
std::string Found(const json& v) {
  if (v.is_null() || v.is_structured()) return v.type_name();
  return std::string(v.type_name()) + " " + Quoted(v);
}

// A JSON object being read: unknown keys, missing keys and wrong types are errors.
class Reader {
 public:
  Reader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) {
      throw ProblemFileError(
          path_.empty() ? "(document)" : path_,
          "must be an object (got " + std::string(j_.type_name()) + ")");
    }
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
    if (!v.is_number()) throw WrongType(key, v, "a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw ProblemFileError(Path(key), "must be finite");
    return d;
  }
  // An integer in [lowest, highest]; 4.0 is not one (a count is written as a count).
  int Integer(const std::string& key, int lowest, int highest) {
    const json& v = Get(key);
    if (!v.is_number_integer()) throw WrongType(key, v, "an integer");
    // Non-negative integers parse as unsigned, and may not fit an int64_t.
    const bool in_range =
        v.is_number_unsigned()
            ? v.get<uint64_t>() <= static_cast<uint64_t>(highest) &&
                  (lowest <= 0 || v.get<uint64_t>() >= static_cast<uint64_t>(lowest))
            : v.get<int64_t>() >= lowest && v.get<int64_t>() <= highest;
    if (!in_range) {
      throw ProblemFileError(Path(key), "must be from " + std::to_string(lowest) +
                                            " to " + std::to_string(highest) + " (got " +
                                            v.dump() + ")");
    }
    return static_cast<int>(v.get<int64_t>());
  }
  std::string String(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_string()) throw WrongType(key, v, "a string");
    return v.get<std::string>();
  }
  // A string that must be one of `allowed`.
  std::string Choice(const std::string& key, const std::vector<std::string>& allowed) {
    const std::string s = String(key);
    std::string list;
    for (const std::string& a : allowed) {
      if (s == a) return s;
      list += (list.empty() ? "\"" : ", \"") + a + "\"";
    }
    throw ProblemFileError(Path(key), "must be " + list + " (got " + Quoted(s) + ")");
  }
  bool Bool(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_boolean()) throw WrongType(key, v, "true or false");
    return v.get<bool>();
  }
  Reader Object(const std::string& key) { return Reader(Get(key), Path(key)); }

 private:
  ProblemFileError WrongType(const std::string& key, const json& v,
                             const std::string& expected) const {
    return ProblemFileError(Path(key), "must be " + expected + " (got " + Found(v) + ")");
  }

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

std::string Number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// "lower" and "upper" of the object `r` reads, times `factor`.
ScalarBounds LowerUpper(Reader& r, double factor) {
  const double lower = r.Number("lower"), upper = r.Number("upper");
  if (lower > upper) {
    throw ProblemFileError(r.Path("lower"),
                           Number(lower) + " is above upper (" + Number(upper) + ")");
  }
  return {lower * factor, upper * factor};
}
ScalarBounds ReadBounds(Reader r, double factor) { return LowerUpper(r, factor); }

// `value` (internal units) inside `bounds`, else an error at `path` in file units.
void CheckInside(double value, const ScalarBounds& bounds, double to_internal,
                 const std::string& path, const std::string& bounds_name) {
  if (value >= bounds.lower && value <= bounds.upper) return;
  throw ProblemFileError(path, Number(value / to_internal) + " is outside " +
                                   bounds_name + " [" +
                                   Number(bounds.lower / to_internal) + ", " +
                                   Number(bounds.upper / to_internal) + "]");
}

// An angle's path-constraint bounds (degrees in the file), which must lie inside the
// aerodynamic database's range [lowest, highest] deg: outside it aero/tm4302.h holds the
// edge value, a plateau no solution may use. Refused, not warned about: a wider range
// would let a solution's numbers depend on that extrapolation. An optional "source"
// string says where the range comes from.
ScalarBounds ReadAngleInsideDatabase(Reader r, double lowest, double highest) {
  if (r.Has("source")) r.String("source");
  const ScalarBounds b = LowerUpper(r, kRadPerDeg);
  const ScalarBounds database{lowest * kRadPerDeg, highest * kRadPerDeg};
  const std::string range = "NASA TM-4302's data range";
  CheckInside(b.lower, database, kRadPerDeg, r.Path("lower"), range);
  CheckInside(b.upper, database, kRadPerDeg, r.Path("upper"), range);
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
      throw ProblemFileError(p,
                             "must be a finite number (got " + Found(item.value()) + ")");
    }
    const Key key = KeyOf(spec.state(k).name);
    const double v = item.value().get<double>() * key.to_internal;
    CheckInside(v, spec.state(k).bounds, key.to_internal, p, "state_bounds." + key.key);
    out.push_back({k, v});
  }
  return out;
}

}  // namespace

Hl20Setup ReadHl20ProblemFile(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  if (!in || !(text << in.rdbuf())) throw std::runtime_error("cannot read " + file);
  return ParseHl20Problem(text.str());
}

std::string AbsSmoothingRange(bool zero_allowed) {
  char text[40];
  std::snprintf(text, sizeof text, "%s0, %g] deg", zero_allowed ? "[" : "(",
                kMaxAbsSmoothingDeg);
  return text;
}

std::string AbsContinuationStepError(const std::vector<double>& before, double e) {
  if (!(e > 0 && e <= kMaxAbsSmoothingDeg))
    return "must be in " + AbsSmoothingRange(false);
  if (!before.empty() && !(e < before.back()))
    return "must be below the one before (decreasing)";
  return "";
}

Hl20Setup ParseHl20Problem(const std::string& text) {
  const json j = ParseJson(text);
  Hl20Setup setup;
  Reader root(j, "");
  root.Choice("format", {"ttc-problem/1"});
  root.Choice("problem", {"hl20-approach-landing"});
  root.String("source");

  Vehicle vehicle;
  {
    Reader v = root.Object("vehicle");
    vehicle.mass = v.Number("mass_kg");
    vehicle.ixx = v.Number("ixx_kg_m2");
    vehicle.iyy = v.Number("iyy_kg_m2");
    vehicle.izz = v.Number("izz_kg_m2");
    vehicle.rate_damping = v.Bool("rate_damping");
    if (v.Has("abs_smoothing_deg")) {  // optional; 0 (TM-4302's kinks) when absent
      vehicle.abs_smoothing_deg = v.Number("abs_smoothing_deg");
      if (!(vehicle.abs_smoothing_deg >= 0 &&
            vehicle.abs_smoothing_deg <= kMaxAbsSmoothingDeg)) {
        throw ProblemFileError(v.Path("abs_smoothing_deg"),
                               "must be in " + AbsSmoothingRange(true));
      }
    }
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
    spec.path_constraints[Hl20Problem::kPathAlpha].bounds = ReadAngleInsideDatabase(
        r.Object("alpha_deg"), aero::tm4302::kAlphaMinDeg, aero::tm4302::kAlphaMaxDeg);
    spec.path_constraints[Hl20Problem::kPathGammaRate].bounds = {
        r.Number("gamma_rate_lower"), kUnbounded};
    spec.path_constraints[Hl20Problem::kPathQuaternionNorm].bounds =
        ReadBounds(r.Object("quaternion_norm"), 1.0);
    spec.path_constraints[Hl20Problem::kPathBeta].bounds = ReadAngleInsideDatabase(
        r.Object("beta_deg"), aero::tm4302::kBetaMinDeg, aero::tm4302::kBetaMaxDeg);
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
  root.Choice("objective", {"touchdown_velocity"});
  {
    Reader g = root.Object("guess");
    g.String("rule");
    setup.guess.final_time = g.Number("final_time");
    CheckInside(setup.guess.final_time, spec.final_time.bounds, 1.0, g.Path("final_time"),
                "final_time");
    for (const auto& [name, values] : {std::pair{"initial", &setup.guess.initial},
                                       std::pair{"final", &setup.guess.final}}) {
      Reader end = g.Object(name);
      for (int k = 0; k < kNumTranslationalStates; ++k) {
        const Key key = KeyOf(spec.state(k).name);
        (*values)[k] = end.Number(key.key) * key.to_internal;
        CheckInside((*values)[k], spec.state(k).bounds, key.to_internal,
                    end.Path(key.key), "state_bounds." + key.key);
      }
    }
    Reader alpha = g.Object("alpha_deg");
    const ScalarBounds& alpha_bounds =
        spec.path_constraints[Hl20Problem::kPathAlpha].bounds;
    for (const auto& [name, value] : {std::pair{"initial", &setup.guess.alpha_initial},
                                      std::pair{"final", &setup.guess.alpha_final}}) {
      *value = alpha.Number(name) * kRadPerDeg;
      CheckInside(*value, alpha_bounds, kRadPerDeg, alpha.Path(name),
                  "path_constraints.alpha_deg");
    }
  }
  {
    Reader s = root.Object("scheme");
    const std::string name = s.Choice("name", {"standard", "two-timescale"});
    const int segments = s.Integer("segments", 1, kMaxSegments);
    if (name == "standard") {
      // Optional, and then 1: the standard scheme is the two-timescale one at ratio 1.
      if (s.Has("ratio") && s.Integer("ratio", 1, kMaxRatio) != 1) {
        throw ProblemFileError(s.Path("ratio"),
                               "must be 1 (or absent) for the standard "
                               "scheme (got " +
                                   s.Get("ratio").dump() + ")");
      }
      setup.scheme = StandardScheme(2, segments);
    } else {
      // An integer ratio is what makes each grid's segments nest in the next one's.
      const int ratio = s.Integer("ratio", 1, kMaxRatio);
      if (static_cast<int64_t>(segments) * ratio > kMaxSegments) {
        throw ProblemFileError(s.Path("ratio"),
                               "gives " + std::to_string(int64_t{segments} * ratio) +
                                   " segments on the finest grid, above " +
                                   std::to_string(kMaxSegments));
      }
      setup.scheme = TwoTimescaleScheme(2, segments, ratio);
    }
  }
  {
    Reader h = root.Object("homotopy");
    setup.bracket = h.Number("bracket");
    setup.first_step = h.Number("first_step");
    if (setup.bracket <= 0)
      throw ProblemFileError("homotopy.bracket", "must be positive");
    if (setup.first_step <= 0)
      throw ProblemFileError("homotopy.first_step", "must be positive");
    if (h.Has("abs_smoothing_continuation_deg")) {
      const std::string path = h.Path("abs_smoothing_continuation_deg");
      const json& list = h.Get("abs_smoothing_continuation_deg");
      if (!list.is_array())
        throw ProblemFileError(path, "must be an array of numbers (deg)");
      for (size_t i = 0; i < list.size(); ++i) {
        const std::string at = path + "[" + std::to_string(i) + "]";
        if (!list[i].is_number()) throw ProblemFileError(at, "must be a number (deg)");
        const double e = list[i].get<double>();
        const std::string error = AbsContinuationStepError(setup.abs_continuation_deg, e);
        if (!error.empty()) throw ProblemFileError(at, error);
        setup.abs_continuation_deg.push_back(e);
      }
    }
  }
  if (root.Has("mesh")) {  // optional: absent, the scheme's mesh is solved as it is
    Reader m = root.Object("mesh");
    setup.refine_mesh = true;
    setup.mesh.tolerance = m.Number("tolerance");
    if (!(setup.mesh.tolerance > 0))
      throw ProblemFileError(m.Path("tolerance"), "must be positive");
    setup.mesh.max_passes = m.Integer("max_passes", 1, 100);
    setup.mesh.max_segments = m.Integer("max_segments", 1, kMaxSegments);
    if (m.Has("smooth_steps"))
      setup.mesh_smooth_steps = m.Integer("smooth_steps", 0, 1000);
    if (m.Has("bisect_within")) {
      setup.mesh.bisect_within = m.Number("bisect_within");
      if (setup.mesh.bisect_within < 0)
        throw ProblemFileError(m.Path("bisect_within"), "must be zero or positive");
    }
    if (m.Has("smoothing")) {
      const std::string when = m.Choice("smoothing", {"first", "last", "every"});
      setup.mesh.smoothing = when == "last"    ? MeshSmoothing::kLastMesh
                             : when == "every" ? MeshSmoothing::kEveryPass
                                               : MeshSmoothing::kFirstMesh;
    }
    if (setup.mesh.max_segments < setup.scheme.segments.back()) {
      throw ProblemFileError(m.Path("max_segments"),
                             "is below the scheme's own " +
                                 std::to_string(setup.scheme.segments.back()) +
                                 " finest segments");
    }
  }
  return setup;
}

}  // namespace ttc::hl20
