// The true structural sparsity of a transcription's Jacobian, and its export.
//
// Ceres' CRS Jacobian is block-dense (every residual block x parameter block pair in
// full, ceres-notes.md). The structural pattern is the union of the nonzero entries of
// the Jacobian of the constraint functions (a probe transcription built with
// TranscriptionOptions::constraint_functions, so inactive inequalities still show) at
// the current point and at a few random perturbations of it.
#ifndef TTC_SRC_CHECK_JACOBIAN_STRUCTURE_H_
#define TTC_SRC_CHECK_JACOBIAN_STRUCTURE_H_

#include <cstdint>
#include <string>
#include <vector>

#include "src/transcription/transcription.h"

namespace ttc {

struct JacobianStructure {
  int rows = 0, cols = 0;
  std::vector<std::vector<int>> columns;    // per row, sorted
  std::vector<std::vector<double>> values;  // per row, at the unperturbed point
  std::vector<std::string> row_labels, col_labels;
  int64_t nonzeros() const;
};

// Parameter blocks that are variables (not wholly constant), in layout order.
std::vector<double*> VariableBlocks(const Transcription& t);

// `probe` must be built on `layout` with constraint_functions = true. `scales` per
// flat parameter sizes the random perturbations. The layout is restored on return.
JacobianStructure ProbeJacobianStructure(Transcription* probe, VariableLayout* layout,
                                         const std::vector<double>& parameter_scales,
                                         int perturbations, unsigned seed);

struct SparsitySummary {
  int parameter_blocks = 0, parameters = 0, free_parameters = 0;
  int residual_blocks = 0, residuals = 0;
  int64_t structural_nonzeros = 0;
  double density = 0;
  int row_nonzeros_min = 0, row_nonzeros_max = 0;
  double row_nonzeros_median = 0;
};
SparsitySummary Summarize(const Transcription& t, const JacobianStructure& s);

// Matrix Market coordinate real general, 1-based, with `header_comments` as '%' lines;
// row and column labels go to `labels_path` (CSV: axis,index,label). Both files are
// written to temporaries in their folders and renamed, so no half file is left.
void WriteMatrixMarket(const JacobianStructure& s,
                       const std::vector<std::string>& header_comments,
                       const std::string& mtx_path, const std::string& labels_path);

}  // namespace ttc

#endif  // TTC_SRC_CHECK_JACOBIAN_STRUCTURE_H_
