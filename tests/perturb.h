// Moves every parameter of a layout by a normal sample of `fraction` of its scale: a
// point off the guess's symmetries (beta = 0, zero deflection combinations), the same
// for a given seed. Shared by the tests that need a generic point.
#ifndef TTC_TESTS_PERTURB_H_
#define TTC_TESTS_PERTURB_H_

#include <random>
#include <vector>

#include "src/transcription/problem_spec.h"
#include "src/transcription/transcription.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

inline void PerturbByScales(const ProblemSpec& spec, unsigned seed,
                            VariableLayout* layout, double fraction = 0.01) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  const std::vector<double> scales = ParameterScales(spec, *layout);
  double* v = layout->state(0, 0);
  for (int k = 0; k < layout->num_parameters(); ++k)
    v[k] += fraction * scales[k] * normal(rng);
}

}  // namespace ttc

#endif  // TTC_TESTS_PERTURB_H_
