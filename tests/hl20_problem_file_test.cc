// The strict problem-file reader: one malformed file per class of bad input, each
// refused with ProblemFileError naming the field, and the real file read back exactly.
#include "problems/hl20/hl20_problem_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace ttc::hl20 {
namespace {

using nlohmann::json;

std::string RealFileText() {
  std::ifstream in(std::string(TTC_SOURCE_DIR) + "/problems/hl20/hl20.json");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A number no problem file holds, to be replaced in the text by what JSON values
// cannot express (a duplicate key, a number beyond a double).
constexpr double kSentinel = 424242.5;
const char* const kSentinelText = "424242.5";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

struct BadFile {
  std::string name;  // the class of bad input
  std::function<std::string(json)> make;
  std::string path;     // expected ProblemFileError::path()
  std::string message;  // expected part of what()
};

// `mutate` applied to the real file.
std::function<std::string(json)> Mutated(std::function<void(json&)> mutate) {
  return [mutate](json j) {
    mutate(j);
    return j.dump();
  };
}
// The sentinel put in by `mutate`, then replaced in the text by `text`.
std::function<std::string(json)> Spliced(std::function<void(json&)> mutate,
                                         std::string text) {
  return [mutate, text](json j) {
    mutate(j);
    return Replace(j.dump(), kSentinelText, text);
  };
}
std::function<std::string(json)> Text(std::string text) {
  return [text](json) { return text; };
}
// A valid mesh section (refinement) with one more field.
std::function<std::string(json)> MeshWith(std::string key, json value) {
  return Mutated([key, value](json& j) {
    j["mesh"] = {{"tolerance", 1e-4}, {"max_passes", 4}, {"max_segments", 500}};
    j["mesh"][key] = value;
  });
}

std::string Repeated(const std::string& s, int times) {
  std::string out;
  for (int i = 0; i < times; ++i) out += s;
  return out;
}

std::vector<BadFile> BadFiles() {
  return {
      {"unknown key", Mutated([](json& j) {
         j["state_bounds"]["hh"] = {{"lower", 0}, {"upper", 1}};
       }),
       "state_bounds.hh", "unknown key"},
      {"unknown nested key", Mutated([](json& j) { j["state_bounds"]["h"]["mid"] = 5; }),
       "state_bounds.h.mid", "unknown key"},
      {"unknown top-level key", Mutated([](json& j) { j["comment"] = "hi"; }), "comment",
       "unknown key"},
      {"duplicate key",
       Spliced([](json& j) { j["state_bounds"]["h"]["upper"] = kSentinel; },
               "10000.0,\"upper\":5.0"),
       "state_bounds.h.upper", "duplicate key"},
      {"missing field", Mutated([](json& j) { j["vehicle"].erase("mass_kg"); }),
       "vehicle.mass_kg", "missing"},
      {"missing section", Mutated([](json& j) { j.erase("guess"); }), "guess", "missing"},
      {"number given as a string",
       Mutated([](json& j) { j["vehicle"]["mass_kg"] = "8664"; }), "vehicle.mass_kg",
       "must be a number (got string \"8664\")"},
      {"null for a number", Mutated([](json& j) { j["guess"]["final_time"] = nullptr; }),
       "guess.final_time", "must be a number"},
      {"number for a boolean", Mutated([](json& j) { j["vehicle"]["rate_damping"] = 0; }),
       "vehicle.rate_damping", "must be true or false"},
      {"negative smoothing width",
       Mutated([](json& j) { j["vehicle"]["abs_smoothing_deg"] = -1.0; }),
       "vehicle.abs_smoothing_deg", "must be in [0, 10] deg"},
      {"model continuation not a list",
       Mutated([](json& j) { j["homotopy"]["abs_smoothing_continuation_deg"] = 1.0; }),
       "homotopy.abs_smoothing_continuation_deg", "must be an array of numbers (deg)"},
      {"model continuation e out of range", Mutated([](json& j) {
         j["homotopy"]["abs_smoothing_continuation_deg"] = {4.0, 0.0};
       }),
       "homotopy.abs_smoothing_continuation_deg[1]", "must be in (0, 10] deg"},
      {"model continuation e not decreasing", Mutated([](json& j) {
         j["homotopy"]["abs_smoothing_continuation_deg"] = {1.0, 2.0};
       }),
       "homotopy.abs_smoothing_continuation_deg[1]",
       "must be below the one before (decreasing)"},
      {"model continuation e a string",
       Mutated([](json& j) { j["homotopy"]["abs_smoothing_continuation_deg"] = {"1"}; }),
       "homotopy.abs_smoothing_continuation_deg[0]", "must be a number (deg)"},
      {"array for an object", Mutated([](json& j) {
         j["state_bounds"]["h"] = {0.0, 10000.0};
       }),
       "state_bounds.h", "must be an object (got array)"},
      {"string for a boundary value",
       Mutated([](json& j) { j["initial_conditions"]["phi_deg"] = "20"; }),
       "initial_conditions.phi_deg", "must be a finite number"},
      {"infinite bound (1e999)",
       Spliced([](json& j) { j["state_bounds"]["h"]["upper"] = kSentinel; }, "1e999"),
       "state_bounds.h.upper", "is not a finite number"},
      {"infinite guess (-1e999)",
       Spliced([](json& j) { j["guess"]["initial"]["V"] = kSentinel; }, "-1e999"),
       "guess.initial.V", "is not a finite number"},
      {"infinite boundary value",
       Spliced([](json& j) { j["final_conditions"]["h"] = kSentinel; }, "1e400"),
       "final_conditions.h", "is not a finite number"},
      {"lower above upper",
       Mutated([](json& j) { j["state_bounds"]["h"]["lower"] = 20000.0; }),
       "state_bounds.h.lower", "20000 is above upper (10000)"},
      {"control lower above upper",
       Mutated([](json& j) { j["control_bounds"]["d_r_deg"]["lower"] = 31; }),
       "control_bounds.d_r_deg.lower", "is above upper"},
      {"guess outside its bounds",
       Mutated([](json& j) { j["guess"]["initial"]["V"] = 900.0; }), "guess.initial.V",
       "900 is outside state_bounds.V [0.1, 500]"},
      {"guess angle outside its bounds (degrees)",
       Mutated([](json& j) { j["guess"]["final"]["psi_deg"] = 200.0; }),
       "guess.final.psi_deg", "200 is outside state_bounds.psi_deg [0, 180]"},
      {"guess alpha outside the path constraint",
       Mutated([](json& j) { j["guess"]["alpha_deg"]["final"] = 20.0; }),
       "guess.alpha_deg.final", "outside path_constraints.alpha_deg"},
      {"missing beta path constraint",
       Mutated([](json& j) { j["path_constraints"].erase("beta_deg"); }),
       "path_constraints.beta_deg", "missing"},
      {"beta range wider than the database's",
       Mutated([](json& j) { j["path_constraints"]["beta_deg"]["upper"] = 12.0; }),
       "path_constraints.beta_deg.upper",
       "12 is outside NASA TM-4302's data range [-10, 10]"},
      {"beta range wider than the database's (lower)",
       Mutated([](json& j) { j["path_constraints"]["beta_deg"]["lower"] = -10.5; }),
       "path_constraints.beta_deg.lower",
       "-10.5 is outside NASA TM-4302's data range [-10, 10]"},
      {"beta lower above upper", Mutated([](json& j) {
         j["path_constraints"]["beta_deg"]["lower"] = 5.0;
         j["path_constraints"]["beta_deg"]["upper"] = -5.0;
       }),
       "path_constraints.beta_deg.lower", "5 is above upper (-5)"},
      {"beta bound as a string",
       Mutated([](json& j) { j["path_constraints"]["beta_deg"]["upper"] = "10"; }),
       "path_constraints.beta_deg.upper", "must be a number"},
      // The optional mesh section (refinement): every field required in it, each checked.
      {"mesh tolerance zero", Mutated([](json& j) {
         j["mesh"] = {{"tolerance", 0.0}, {"max_passes", 4}, {"max_segments", 500}};
       }),
       "mesh.tolerance", "must be positive"},
      {"mesh tolerance missing", Mutated([](json& j) {
         j["mesh"] = {{"max_passes", 4}, {"max_segments", 500}};
       }),
       "mesh.tolerance", "missing"},
      {"mesh passes zero", Mutated([](json& j) {
         j["mesh"] = {{"tolerance", 1e-4}, {"max_passes", 0}, {"max_segments", 500}};
       }),
       "mesh.max_passes", "must be from 1 to 100"},
      {"mesh segments below the scheme's", Mutated([](json& j) {
         j["mesh"] = {{"tolerance", 1e-4}, {"max_passes", 4}, {"max_segments", 40}};
       }),
       "mesh.max_segments", "below the scheme's own 48"},
      {"mesh unknown key", MeshWith("merge", true), "mesh.merge", "unknown key"},
      {"mesh smoothing steps negative", MeshWith("smooth_steps", -1), "mesh.smooth_steps",
       "must be from 0 to 1000"},
      {"mesh smoothing steps not a count", MeshWith("smooth_steps", 2.5),
       "mesh.smooth_steps", "must be an integer"},
      {"mesh smoothing pass unknown", MeshWith("smoothing", "middle"), "mesh.smoothing",
       "must be \"first\", \"last\", \"every\""},
      {"mesh bisect_within negative", MeshWith("bisect_within", -1.0),
       "mesh.bisect_within", "must be zero or positive"},
      {"mesh bisect_within as a string", MeshWith("bisect_within", "100"),
       "mesh.bisect_within", "must be a number"},
      {"mesh tolerance as a string", Mutated([](json& j) {
         j["mesh"] = {{"tolerance", "1e-4"}, {"max_passes", 4}, {"max_segments", 500}};
       }),
       "mesh.tolerance", "must be a number"},
      {"beta source not a string",
       Mutated([](json& j) { j["path_constraints"]["beta_deg"]["source"] = 4302; }),
       "path_constraints.beta_deg.source", "must be a string"},
      {"unknown key in the beta constraint",
       Mutated([](json& j) { j["path_constraints"]["beta_deg"]["mid"] = 0.0; }),
       "path_constraints.beta_deg.mid", "unknown key"},
      {"alpha range wider than the database's",
       Mutated([](json& j) { j["path_constraints"]["alpha_deg"]["upper"] = 35.0; }),
       "path_constraints.alpha_deg.upper",
       "35 is outside NASA TM-4302's data range [-10, 30]"},
      {"guess final time outside its bounds",
       Mutated([](json& j) { j["guess"]["final_time"] = 5000.0; }), "guess.final_time",
       "outside final_time"},
      {"boundary value outside its bounds",
       Mutated([](json& j) { j["final_conditions"]["psi_deg"] = 270.0; }),
       "final_conditions.psi_deg", "270 is outside state_bounds.psi_deg"},
      {"boundary condition on no state",
       Mutated([](json& j) { j["initial_conditions"]["altitude"] = 0.0; }),
       "initial_conditions.altitude", "is not a state"},
      {"zero segments", Mutated([](json& j) { j["scheme"]["segments"] = 0; }),
       "scheme.segments", "must be from 1 to"},
      {"negative segments", Mutated([](json& j) { j["scheme"]["segments"] = -12; }),
       "scheme.segments", "must be from 1 to"},
      {"fractional segments", Mutated([](json& j) { j["scheme"]["segments"] = 12.5; }),
       "scheme.segments", "must be an integer"},
      {"segments beyond an int",
       Mutated([](json& j) { j["scheme"]["segments"] = 10000000000LL; }),
       "scheme.segments", "must be from 1 to 100000"},
      {"segments beyond an int64",
       Spliced([](json& j) { j["scheme"]["segments"] = kSentinel; },
               "18446744073709551615"),
       "scheme.segments", "must be from 1 to 100000"},
      {"zero ratio", Mutated([](json& j) { j["scheme"]["ratio"] = 0; }), "scheme.ratio",
       "must be from 1 to"},
      {"negative ratio", Mutated([](json& j) { j["scheme"]["ratio"] = -4; }),
       "scheme.ratio", "must be from 1 to"},
      {"non-nested grids (fractional ratio)",
       Mutated([](json& j) { j["scheme"]["ratio"] = 2.5; }), "scheme.ratio",
       "must be an integer"},
      {"finest grid too large", Mutated([](json& j) {
         j["scheme"] = {{"name", "two-timescale"}, {"segments", 1000}, {"ratio", 1000}};
       }),
       "scheme.ratio", "1000000 segments on the finest grid"},
      {"standard scheme with a ratio",
       Mutated([](json& j) { j["scheme"]["name"] = "standard"; }), "scheme.ratio",
       "must be 1 (or absent) for the standard scheme (got 4)"},
      {"unknown scheme", Mutated([](json& j) { j["scheme"]["name"] = "diagonal"; }),
       "scheme.name", "must be \"standard\", \"two-timescale\" (got \"diagonal\")"},
      {"wrong format", Mutated([](json& j) { j["format"] = "ttc-problem/2"; }), "format",
       "must be \"ttc-problem/1\""},
      {"non-positive mass", Mutated([](json& j) { j["vehicle"]["mass_kg"] = 0.0; }),
       "vehicle.mass_kg", "must be positive"},
      {"non-positive final time bound",
       Mutated([](json& j) { j["final_time"]["lower"] = 0.0; }), "final_time.lower",
       "must be positive"},
      {"non-positive bracket", Mutated([](json& j) { j["homotopy"]["bracket"] = -0.1; }),
       "homotopy.bracket", "must be positive"},
      {"not JSON", Text("{ this is not json"), "(document)", "not valid JSON"},
      {"truncated", Text("{\"format\": \"ttc-problem/1\", \"vehicle\": {\"mass_kg\": 8"),
       "vehicle.mass_kg", "not valid JSON"},
      {"trailing garbage", [](json j) { return j.dump() + " {}"; }, "(document)",
       "not valid JSON"},
      {"empty", Text(""), "(document)", "not valid JSON"},
      {"not an object", Text("[1, 2, 3]"), "(document)", "must be an object (got array)"},
      {"nested too deeply", Text(std::string(100, '[') + std::string(100, ']')),
       Repeated("[0]", 32), "nested too deeply"},
  };
}

TEST(Hl20ProblemFile, EveryClassOfBadInputNamesTheField) {
  const json good = json::parse(RealFileText());
  for (const BadFile& bad : BadFiles()) {
    const std::string text = bad.make(good);
    try {
      ParseHl20Problem(text);
      ADD_FAILURE() << bad.name << ": accepted";
    } catch (const ProblemFileError& e) {
      EXPECT_EQ(e.path(), bad.path) << bad.name << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(bad.message), std::string::npos)
          << bad.name << ": " << e.what();
    }
  }
}

TEST(Hl20ProblemFile, TheRealFileReadsBackItsValues) {
  const Hl20Setup s = ParseHl20Problem(RealFileText());
  const ProblemSpec& spec = s.problem.spec();
  EXPECT_EQ(s.scheme.Describe(), "two-timescale 12/48");
  EXPECT_DOUBLE_EQ(spec.state(0).bounds.upper, 10000.0);             // h
  EXPECT_DOUBLE_EQ(spec.state(5).bounds.upper, 180.0 * kRadPerDeg);  // psi
  EXPECT_DOUBLE_EQ(s.guess.final_time, 150.0);
  EXPECT_DOUBLE_EQ(s.guess.alpha_final, 15.0 * kRadPerDeg);
  EXPECT_EQ(spec.final_conditions.size(), 4u);
  EXPECT_DOUBLE_EQ(s.bracket, 0.1);
  const NamedQuantity& beta = spec.path_constraints[Hl20Problem::kPathBeta];
  EXPECT_EQ(beta.name, "beta");
  // 0.1 deg inside TM-4302's data range, as the built-in default.
  EXPECT_DOUBLE_EQ(beta.bounds.lower, -9.9 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(beta.bounds.upper, 9.9 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(
      beta.bounds.upper,
      Hl20Problem{}.spec().path_constraints[Hl20Problem::kPathBeta].bounds.upper);
  // The main command refines until every segment's local error is within 1e-4.
  EXPECT_TRUE(s.refine_mesh);
  EXPECT_DOUBLE_EQ(s.mesh.tolerance, 1e-4);
  EXPECT_EQ(s.mesh.max_passes, 16);
  EXPECT_EQ(s.mesh.max_segments, 2000);
  // ... after smoothing the start mesh by 24 null-space steps.
  EXPECT_EQ(s.mesh_smooth_steps, 24);
  EXPECT_EQ(s.mesh.smoothing, MeshSmoothing::kFirstMesh);
  // Mesh first: the passes before one within 100x the tolerance stop at feasibility.
  EXPECT_DOUBLE_EQ(s.mesh.bisect_within, 100);
  // The paper's size table counts its own three path constraints, not beta's.
  EXPECT_EQ(spec.path_constraints.size(), 4u);
  EXPECT_EQ(spec.paper_path_constraints, 3);
  ASSERT_EQ(spec.model_validity.size(), 2u);
  EXPECT_EQ(spec.model_validity[Hl20Problem::kValidityBeta].name, "beta_deg");
  EXPECT_EQ(spec.model_validity[Hl20Problem::kValidityBeta].range.upper, 10.0);
  EXPECT_EQ(spec.model_validity[Hl20Problem::kValidityAlpha].range.upper, 30.0);
}

TEST(Hl20ProblemFile, BetaMayBeNarrowerThanTheDatabaseAndSourceIsOptional) {
  json j = json::parse(RealFileText());
  j["path_constraints"]["beta_deg"] = {{"lower", -5.0}, {"upper", 8.0}};
  const Hl20Setup s = ParseHl20Problem(j.dump());
  const ScalarBounds b = s.problem.spec().path_constraints[Hl20Problem::kPathBeta].bounds;
  EXPECT_DOUBLE_EQ(b.lower, -5.0 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(b.upper, 8.0 * kRadPerDeg);
}

TEST(Hl20ProblemFile, AbsSmoothingIsOptionalAndNamesTheModel) {
  json j = json::parse(RealFileText());
  EXPECT_EQ(ParseHl20Problem(j.dump()).problem.vehicle().abs_smoothing_deg, 0.0);
  EXPECT_EQ(ParseHl20Problem(j.dump()).problem.vehicle().AeroModelName(), "NASA TM-4302");
  j["vehicle"]["abs_smoothing_deg"] = 1.0;
  const Vehicle v = ParseHl20Problem(j.dump()).problem.vehicle();
  EXPECT_EQ(v.abs_smoothing_deg, 1.0);
  EXPECT_EQ(v.AeroModelName(),
            "NASA TM-4302 with |x| smoothed to sqrt(x^2 + e^2) - e, e = 1 deg");
}

TEST(Hl20ProblemFile, ModelContinuationIsOptionalAndSmoothsOnlyTheEasierModels) {
  json j = json::parse(RealFileText());
  EXPECT_TRUE(ParseHl20Problem(j.dump()).abs_continuation_deg.empty());
  j["homotopy"]["abs_smoothing_continuation_deg"] = {8.0, 1.0, 0.25};
  const Hl20Setup s = ParseHl20Problem(j.dump());
  EXPECT_EQ(s.abs_continuation_deg, (std::vector<double>{8.0, 1.0, 0.25}));
  EXPECT_EQ(s.problem.vehicle().abs_smoothing_deg, 0.0);  // the problem stays exact
  const Hl20Problem easier = s.problem.WithAbsSmoothing(1.0);
  EXPECT_EQ(easier.vehicle().abs_smoothing_deg, 1.0);
  EXPECT_EQ(easier.spec().initial_conditions.size(),
            s.problem.spec().initial_conditions.size());
}

TEST(Hl20ProblemFile, MeshSectionAsksForRefinement) {
  json j = json::parse(RealFileText());
  j.erase("mesh");
  EXPECT_FALSE(ParseHl20Problem(j.dump()).refine_mesh)
      << "no mesh section: the scheme's mesh as it is";
  j["mesh"] = {{"tolerance", 1e-5}, {"max_passes", 6}, {"max_segments", 2000}};
  const Hl20Setup s = ParseHl20Problem(j.dump());
  EXPECT_TRUE(s.refine_mesh);
  EXPECT_EQ(s.mesh.tolerance, 1e-5);
  EXPECT_EQ(s.mesh.max_passes, 6);
  EXPECT_EQ(s.mesh.max_segments, 2000);
}

TEST(Hl20ProblemFile, StandardSchemeMayStateRatioOne) {
  json j = json::parse(RealFileText());
  j["scheme"] = {{"name", "standard"}, {"segments", 48}, {"ratio", 1}};
  EXPECT_EQ(ParseHl20Problem(j.dump()).scheme.Describe(), "standard 48/48");
  j["scheme"].erase("ratio");
  EXPECT_EQ(ParseHl20Problem(j.dump()).scheme.Describe(), "standard 48/48");
}

TEST(Hl20ProblemFile, UnreadableFileIsNotAContentError) {
  EXPECT_THROW(ReadHl20ProblemFile("/nonexistent/hl20.json"), std::runtime_error);
  try {
    ReadHl20ProblemFile("/nonexistent/hl20.json");
  } catch (const ProblemFileError&) {
    ADD_FAILURE() << "a missing file is not bad content";
  } catch (const std::runtime_error&) {
  }
}

}  // namespace
}  // namespace ttc::hl20
