#include "src/batch/scenario_file.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace ttc {
namespace {

using nlohmann::json;

std::string Found(const json& v) {
  if (v.is_null() || v.is_structured()) return v.type_name();
  return std::string(v.type_name()) + " " + v.dump();
}

// A JSON object being read strictly: unknown, missing and mistyped keys are errors.
class Reader {
 public:
  Reader(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) {
      throw JsonFieldError(path_.empty() ? "(document)" : path_,
                           "must be an object (got " + std::string(j_.type_name()) + ")");
    }
  }
  ~Reader() noexcept(false) {
    if (std::uncaught_exceptions() > 0) return;
    for (const auto& item : j_.items()) {
      if (!used_.count(item.key())) throw JsonFieldError(Path(item.key()), "unknown key");
    }
  }
  std::string Path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  bool Has(const std::string& key) const { return j_.contains(key); }
  const json& Get(const std::string& key) {
    used_.insert(key);
    if (!j_.contains(key)) throw JsonFieldError(Path(key), "missing");
    return j_.at(key);
  }
  std::string String(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_string()) throw Wrong(key, v, "a string");
    return v.get<std::string>();
  }
  int64_t Integer(const std::string& key, int64_t lowest, int64_t highest) {
    const json& v = Get(key);
    if (!v.is_number_integer()) throw Wrong(key, v, "an integer");
    const bool fits = v.is_number_unsigned()
                          ? v.get<uint64_t>() <= static_cast<uint64_t>(highest)
                          : v.get<int64_t>() <= highest;
    if (!fits || v.get<int64_t>() < lowest) {
      throw JsonFieldError(Path(key), "must be from " + std::to_string(lowest) + " to " +
                                          std::to_string(highest) + " (got " + v.dump() +
                                          ")");
    }
    return v.get<int64_t>();
  }
  const json& Array(const std::string& key) {
    const json& v = Get(key);
    if (!v.is_array()) throw Wrong(key, v, "an array");
    return v;
  }

 private:
  JsonFieldError Wrong(const std::string& key, const json& v,
                       const std::string& expected) const {
    return JsonFieldError(Path(key), "must be " + expected + " (got " + Found(v) + ")");
  }
  const json& j_;
  std::string path_;
  std::set<std::string> used_;
};

std::string Index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// Ids name folders: letters, digits, '_', '-', '.', not starting with '.'.
void CheckId(const std::string& id, const std::string& where) {
  if (id.empty() || id.size() > 100)
    throw JsonFieldError(where, "must be 1 to 100 characters");
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                    (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
    if (!ok) {
      throw JsonFieldError(where, "\"" + id +
                                      "\": only letters, digits, '_', '-' and '.' (it "
                                      "names a folder)");
    }
  }
  if (id.front() == '.')
    throw JsonFieldError(where, "\"" + id + "\": must not start with '.'");
}

// The value at a dotted path, or nullptr; `missing` gets the first part not found.
const json* Lookup(const json& document, const std::string& dotted,
                   std::string* missing) {
  const json* node = &document;
  std::string sofar;
  std::stringstream parts(dotted);
  std::string part;
  while (std::getline(parts, part, '.')) {
    sofar += (sofar.empty() ? "" : ".") + part;
    if (part.empty() || !node->is_object() || !node->contains(part)) {
      if (missing) *missing = sofar;
      return nullptr;
    }
    node = &node->at(part);
  }
  if (dotted.empty() || dotted.back() == '.') {
    if (missing) *missing = dotted;
    return nullptr;
  }
  return node;
}

bool SameKind(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) return true;
  return a.type() == b.type();
}

// A value a scenario may give to `path`: one of the same kind as the base's.
void CheckSettable(const ScenarioSet& set, const std::string& path, const json& value,
                   const std::string& where) {
  std::string missing;
  const json* base_value = Lookup(set.base_problem, path, &missing);
  if (base_value == nullptr) {
    throw JsonFieldError(
        where, "not in the base problem file " + set.base + " (no " + missing + ")");
  }
  if (!SameKind(*base_value, value)) {
    throw JsonFieldError(where, "must be a " + std::string(base_value->type_name()) +
                                    " like the base problem file's (got " + Found(value) +
                                    ")");
  }
  if (value.is_number() && !std::isfinite(value.get<double>()))
    throw JsonFieldError(where, "must be finite");
}

std::pair<double, double> Pair(const json& v, const std::string& where,
                               const std::string& names) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    throw JsonFieldError(where,
                         "must be two numbers [" + names + "] (got " + v.dump() + ")");
  }
  return {v[0].get<double>(), v[1].get<double>()};
}

struct Dispersion {
  std::string path;
  bool normal = true;
  double a = 0, b = 0;  // mean, sd or low, high
};

std::string Directory(const std::string& file) {
  const size_t slash = file.rfind('/');
  return slash == std::string::npos ? "" : file.substr(0, slash + 1);
}

}  // namespace

uint64_t PortableRandom::Next() {
  uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double PortableRandom::Uniform() { return (Next() >> 11) * 0x1.0p-53; }

double PortableRandom::Normal() {
  const double u1 = 1.0 - Uniform();  // (0, 1]: the log is finite
  const double u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

void SetDottedPath(json& document, const std::string& dotted, const json& value) {
  std::string missing;
  if (Lookup(document, dotted, &missing) == nullptr)
    throw std::invalid_argument(dotted + ": not in the problem file (no " + missing +
                                ")");
  json* node = &document;
  std::stringstream parts(dotted);
  std::string part;
  while (std::getline(parts, part, '.')) node = &node->at(part);
  *node = value;
}

json MaterializeScenario(const ScenarioSet& set, const Scenario& scenario) {
  json problem = set.base_problem;
  for (const auto& [path, value] : scenario.set) SetDottedPath(problem, path, value);
  return problem;
}

double ScenarioDistance(const ScenarioSet& set, const Scenario& a, const Scenario& b) {
  double sum = 0;
  for (const ScenarioField& f : set.fields) {
    auto value = [&](const Scenario& s) {
      auto it = s.set.find(f.path);
      if (it != s.set.end()) return it->second.get<double>();
      return Lookup(set.base_problem, f.path, nullptr)->get<double>();
    };
    const double d = (value(a) - value(b)) / f.spread;
    sum += d * d;
  }
  return std::sqrt(sum);
}

ScenarioSet ReadScenarioFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw JsonFieldError("(document)", "cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  const json document = ParseJsonNamingFields(text.str());

  ScenarioSet set;
  set.file = path;
  std::vector<Dispersion> dispersions;
  int64_t count = 0;
  uint64_t seed = 0;
  {
    Reader top(document, "");
    const std::string format = top.String("format");
    if (format != kScenarioFormat) {
      throw JsonFieldError("format", "must be \"" + std::string(kScenarioFormat) +
                                         "\" (got \"" + format + "\")");
    }
    const std::string base = top.String("base");
    set.base = !base.empty() && base.front() == '/' ? base : Directory(path) + base;
    {
      std::ifstream base_in(set.base);
      if (!base_in) throw JsonFieldError("base", "cannot read " + set.base);
      std::stringstream base_text;
      base_text << base_in.rdbuf();
      try {
        set.base_problem = ParseJsonNamingFields(base_text.str());
      } catch (const JsonFieldError& e) {
        throw JsonFieldError("base", set.base + ": " + e.what());
      }
      if (!set.base_problem.is_object())
        throw JsonFieldError("base", set.base + ": not a JSON object");
    }
    if (top.Has("solve_options")) {
      const json& options = top.Array("solve_options");
      for (size_t i = 0; i < options.size(); ++i) {
        if (!options[i].is_string()) {
          throw JsonFieldError(Index("solve_options", i),
                               "must be a string (got " + Found(options[i]) + ")");
        }
        const std::string o = options[i].get<std::string>();
        // The batch owns these: each scenario's problem, folder and start.
        for (const char* owned : {"--out", "--warm-start"}) {
          if (o == owned || o.rfind(std::string(owned) + "=", 0) == 0)
            throw JsonFieldError(Index("solve_options", i), o + ": set by ttc batch");
        }
        set.solve_options.push_back(o);
      }
    }
    if (!top.Has("scenarios") && !top.Has("dispersions"))
      throw JsonFieldError("scenarios", "missing (give scenarios, dispersions or both)");
    std::set<std::string> ids;
    if (top.Has("scenarios")) {
      const json& list = top.Array("scenarios");
      for (size_t i = 0; i < list.size(); ++i) {
        const std::string where = Index("scenarios", i);
        Reader r(list[i], where);
        Scenario s;
        s.id = r.String("id");
        CheckId(s.id, where + ".id");
        if (!ids.insert(s.id).second)
          throw JsonFieldError(where + ".id", "\"" + s.id + "\": duplicate id");
        const json& values = r.Get("set");
        if (!values.is_object())
          throw JsonFieldError(where + ".set",
                               "must be an object (got " + Found(values) + ")");
        for (const auto& item : values.items()) {
          CheckSettable(set, item.key(), item.value(), where + ".set." + item.key());
          s.set[item.key()] = item.value();
        }
        set.scenarios.push_back(std::move(s));
      }
    }
    if (top.Has("dispersions")) {
      Reader d(top.Get("dispersions"), "dispersions");
      count = d.Integer("count", 1, 100000);
      seed = static_cast<uint64_t>(d.Integer("seed", 0, INT64_MAX));
      const json& fields = d.Get("fields");
      if (!fields.is_object() || fields.empty())
        throw JsonFieldError("dispersions.fields",
                             "must be an object with at least one path");
      for (const auto& item : fields.items()) {
        const std::string where = "dispersions.fields." + item.key();
        CheckSettable(set, item.key(), 0.0, where);
        Reader f(item.value(), where);
        Dispersion dispersion;
        dispersion.path = item.key();
        if (f.Has("normal") == f.Has("uniform"))
          throw JsonFieldError(where, "must have one of \"normal\" and \"uniform\"");
        dispersion.normal = f.Has("normal");
        const auto [a, b] = dispersion.normal
                                ? Pair(f.Get("normal"), where + ".normal", "mean, sd")
                                : Pair(f.Get("uniform"), where + ".uniform", "low, high");
        if (dispersion.normal && !(b >= 0))
          throw JsonFieldError(where + ".normal",
                               "sd must be at least 0 (got " + json(b).dump() + ")");
        if (!dispersion.normal && !(a <= b)) {
          throw JsonFieldError(where + ".uniform", "low must not be above high (got [" +
                                                       json(a).dump() + ", " +
                                                       json(b).dump() + "])");
        }
        dispersion.a = a;
        dispersion.b = b;
        dispersions.push_back(dispersion);
      }
      const int width = static_cast<int>(std::to_string(count).size());
      PortableRandom random(seed);
      for (int64_t k = 1; k <= count; ++k) {
        Scenario s;
        std::string number = std::to_string(k);
        s.id = "d" + std::string(width - number.size(), '0') + number;
        if (!ids.insert(s.id).second) {
          throw JsonFieldError(
              "dispersions.count",
              "generated id \"" + s.id + "\" is also a listed scenario's id");
        }
        for (const Dispersion& disp : dispersions) {
          const double v = disp.normal ? disp.a + disp.b * random.Normal()
                                       : disp.a + (disp.b - disp.a) * random.Uniform();
          s.set[disp.path] = v;
        }
        set.scenarios.push_back(std::move(s));
      }
    }
  }
  if (set.scenarios.empty()) throw JsonFieldError("scenarios", "no scenario to solve");

  // The distance's fields: the dispersed ones, scaled by their distribution's sd, and
  // other numeric fields listed scenarios set, scaled by their values' sd.
  std::map<std::string, double> spread;
  for (const Dispersion& d : dispersions)
    spread[d.path] = d.normal ? d.b : (d.b - d.a) / std::sqrt(12.0);
  std::set<std::string> listed;
  for (const Scenario& s : set.scenarios)
    for (const auto& [p, v] : s.set)
      if (v.is_number() && !spread.count(p)) listed.insert(p);
  for (const std::string& p : listed) {
    const double base = Lookup(set.base_problem, p, nullptr)->get<double>();
    double sum = 0, sum2 = 0;
    for (const Scenario& s : set.scenarios) {
      auto it = s.set.find(p);
      const double v = it == s.set.end() ? base : it->second.get<double>();
      sum += v;
      sum2 += v * v;
    }
    const double n = static_cast<double>(set.scenarios.size());
    spread[p] = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
  }
  for (const auto& [p, s] : spread) set.fields.push_back({p, s > 0 ? s : 1.0});
  return set;
}

}  // namespace ttc
