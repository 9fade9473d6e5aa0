// A scenario file (`ttc-scenarios/1`): one base problem file and the scenarios derived
// from it, listed (`scenarios`, each a set of dotted-path overrides) and/or drawn
// (`dispersions`: normal or uniform draws of dotted paths, reproducible from a seed).
// Read as strictly as the problem file: unknown keys, wrong types and impossible values
// are JsonFieldErrors naming the field. Knows no vehicle: a path is checked against the
// base problem file's JSON, not against what a vehicle means by it.
#ifndef TTC_SRC_BATCH_SCENARIO_FILE_H_
#define TTC_SRC_BATCH_SCENARIO_FILE_H_

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "src/io/json_fields.h"

namespace ttc {

inline constexpr char kScenarioFormat[] = "ttc-scenarios/1";

struct Scenario {
  std::string id;
  // Dotted problem-file path -> value, in the file's order of keys (sorted by path).
  std::map<std::string, nlohmann::json> set;
};

// One dispersed (or listed numeric) field, and its spread for the distance between
// scenarios: the standard deviation of the distribution.
struct ScenarioField {
  std::string path;
  double spread = 1.0;
};

struct ScenarioSet {
  std::string file;                        // the scenario file as given
  std::string base;                        // the base problem file, resolved
  nlohmann::json base_problem;             // its contents
  std::vector<std::string> solve_options;  // passed to every `ttc solve`
  std::vector<Scenario> scenarios;         // listed ones first, then the drawn ones
  std::vector<ScenarioField> fields;       // numeric fields any scenario sets
};

// Throws JsonFieldError naming the field (the path "base" for an unreadable base file).
ScenarioSet ReadScenarioFile(const std::string& path);

// Replaces the value at a dotted path ("vehicle.mass_kg") of `document`; the path must
// exist already (a scenario changes a problem file, it does not extend it). Throws
// std::invalid_argument naming the first missing part.
void SetDottedPath(nlohmann::json& document, const std::string& dotted,
                   const nlohmann::json& value);

// The base problem with a scenario's values set.
nlohmann::json MaterializeScenario(const ScenarioSet& set, const Scenario& scenario);

// Distance between two scenarios in the numeric fields, each difference divided by the
// field's spread; fields a scenario does not set count as the base value.
double ScenarioDistance(const ScenarioSet& set, const Scenario& a, const Scenario& b);

// Deterministic draws on every platform (std::normal_distribution is not): a 64-bit
// SplitMix generator, uniform from its top 53 bits, normal by Box-Muller.
class PortableRandom {
 public:
  explicit PortableRandom(uint64_t seed) : state_(seed) {}
  uint64_t Next();
  double Uniform();  // [0, 1)
  double Normal();   // mean 0, sd 1

 private:
  uint64_t state_;
};

}  // namespace ttc

#endif  // TTC_SRC_BATCH_SCENARIO_FILE_H_
