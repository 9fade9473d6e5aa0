// The HL-20 problem transcribed on a scheme from the guess (perturbed when a seed is
// given, so that no point sits on a symmetry), for the tests that evaluate its residual
// blocks; and a bitwise comparison of their outputs.
#ifndef TTC_TESTS_HL20_TRANSCRIPTION_H_
#define TTC_TESTS_HL20_TRANSCRIPTION_H_

#include <cstring>
#include <memory>
#include <optional>
#include <vector>

#include "problems/hl20/hl20_guess.h"
#include "problems/hl20/hl20_problem.h"
#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"
#include "tests/perturb.h"

namespace ttc {

struct Hl20Transcription {
  hl20::Hl20Problem problem;
  std::unique_ptr<VariableLayout> layout;
  std::unique_ptr<CrossGridMap> map;
  Transcription transcription;
};

inline std::unique_ptr<Hl20Transcription> MakeHl20Transcription(
    const Scheme& scheme, std::optional<unsigned> seed = std::nullopt,
    const TranscriptionOptions& options = {}) {
  auto s = std::make_unique<Hl20Transcription>();
  s->layout = MakeLayout(s->problem.spec(), scheme);
  s->map = MakeCrossGridMap(*s->layout);
  hl20::FillGuess(hl20::Hl20Guess{}, s->layout.get());
  ApplyBoundaryConditions(s->problem.spec(), s->layout.get());
  if (seed) PerturbByScales(s->problem.spec(), *seed, s->layout.get());
  s->transcription = BuildTranscription(s->problem, *s->map, s->layout.get(), options);
  return s;
}

// Entries whose bit patterns differ (stricter than ==: a -0.0 for a 0.0 counts); -1 when
// the sizes differ.
inline int BitDifferences(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return -1;
  int n = 0;
  for (size_t k = 0; k < a.size(); ++k) n += std::memcmp(&a[k], &b[k], sizeof a[k]) != 0;
  return n;
}

}  // namespace ttc

#endif  // TTC_TESTS_HL20_TRANSCRIPTION_H_
