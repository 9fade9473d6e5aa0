// libFuzzer target: any text given to the problem-file reader is either a problem or a
// ProblemFileError naming the field; anything else escaping (another exception type, a
// crash, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "problems/hl20/hl20_problem_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const ttc::hl20::Hl20Setup setup = ttc::hl20::ParseHl20Problem(text);
    // What a caller relies on once the reader said yes.
    if (setup.scheme.segments.size() != 2 || setup.scheme.segments[0] < 1 ||
        setup.scheme.segments[1] % setup.scheme.segments[0] != 0 ||
        setup.scheme.segments[1] > ttc::hl20::kMaxSegments) {
      __builtin_trap();
    }
  } catch (const ttc::hl20::ProblemFileError& e) {
    if (e.path().empty()) __builtin_trap();  // every error names where it is
  }
  return 0;
}
