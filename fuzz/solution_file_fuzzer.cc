// libFuzzer target: any JSON text given to the solution-file reader is either a solution
// that loads into a layout of its own scheme, or a SolutionFileError naming the field;
// anything else escaping (another exception type, a crash, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "problems/hl20/hl20_problem.h"
#include "src/io/solution_reader.h"
#include "src/transcription/scheme.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const nlohmann::json document = nlohmann::json::parse(text, nullptr, false);
  if (document.is_discarded()) return 0;  // not JSON: ReadSolutionFile says so, path ""
  static const ttc::hl20::Hl20Problem problem;
  try {
    const ttc::SolutionData solution = ttc::ParseSolution(document);
    auto layout = ttc::MakeLayout(problem.spec(), solution.scheme());
    ttc::LoadIntoLayout(solution, problem.spec(), layout.get());
  } catch (const ttc::SolutionFileError&) {
    // The reader's answer to bad content; a file-level error (path "") is allowed too.
  }
  return 0;
}
