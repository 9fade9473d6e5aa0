// Builds the Ceres problem of a multi-rate Gauss-Lobatto transcription: one residual
// block per defect segment of each group, per path point of the finest grid, one for the
// terminal constraints, and (by default) one per parameter block for its bounds.
// Boundary conditions are constant components of node blocks (SubsetManifold).
#ifndef TTC_SRC_TRANSCRIPTION_TRANSCRIPTION_H_
#define TTC_SRC_TRANSCRIPTION_TRANSCRIPTION_H_

#include <ceres/ceres.h>

#include <memory>
#include <string>
#include <vector>

#include "residuals/collocation_residuals.h"
#include "src/transcription/block_prefetch.h"
#include "src/transcription/cross_grid_map.h"
#include "src/transcription/local_derivative_cache.h"
#include "src/transcription/problem_spec.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

enum class BoundsMode {
  kHingeResiduals,  // r = violation / scale, no Ceres bounds (ceres-notes.md)
  kCeresBounds,     // Problem::SetParameterLower/UpperBound
};

struct TranscriptionOptions {
  BoundsMode bounds = BoundsMode::kHingeResiduals;
  // For sparsity probes: residuals are the scaled constraint functions themselves, not
  // their violations, so that inactive constraints still show their structure.
  bool constraint_functions = false;
  // When set, adds the homotopy's residual max(x_k(T) - *objective_upper_bound, 0) /
  // scale for the problem's objective state k (ProblemSpec::objective_state); the target
  // can be changed between solves without rebuilding.
  const double* objective_upper_bound = nullptr;
  // When set, adds the smoothing blocks (kind "smoothing", SecondDifferenceCost): the
  // scaled second difference of every state of each group over its nodes and of every
  // control over its control points, times *smoothing_weight (changeable between solves;
  // 0 turns them off). Not constraints: CheckFeasibility leaves them out.
  const double* smoothing_weight = nullptr;
  // How the defect, path and terminal blocks compute their Jacobians: kTape (the
  // default, fast) or kAutoDiff (104-wide Jets, the reference the tests compare with).
  CollocationJacobian jacobian = CollocationJacobian::kTape;
  // Threads that evaluate the defect, path and terminal blocks ahead of Ceres' own
  // one-thread loop (src/transcription/block_prefetch.h): the same results bit for bit
  // as 1, in less wall time. 1: no prefetch.
  int evaluation_threads = 1;
};

// What one residual block is, for reports and Jacobian row labels.
struct ResidualLabel {
  std::string kind;   // defect, path, terminal, bound, objective_bound, smoothing
  std::string group;  // state group (defect, bound of states), "controls", "T" or ""
  int index = 0;      // segment, path point or node/control point
  std::vector<std::string> rows;   // one name per residual
  std::vector<double> row_scales;  // the scale each residual was divided by
  ceres::ResidualBlockId id = nullptr;
  std::string Name() const;
};

struct Transcription {
  // The cost functions' shared local derivatives, also the problem's evaluation
  // callback; declared first so that it outlives the problem.
  std::unique_ptr<LocalDerivativeCache> local_derivatives;
  // With evaluation_threads > 1: the problem's evaluation callback (it tells the cache
  // first); declared before the problem, whose wrapped blocks point to it.
  std::unique_ptr<BlockPrefetcher> prefetcher;
  std::unique_ptr<ceres::Problem> problem;
  std::vector<ResidualLabel> residuals;
  std::vector<double*> parameter_blocks;  // layout order
  std::vector<std::string>
      parameter_names;  // one per free (tangent) column, layout order
  std::vector<std::vector<int>> constant_components;  // per parameter block
};

// Path points of the finest grid in time order: nodes and collocation points.
std::vector<PathPoint> FinestPathPoints(const CrossGridMap& map);

// Characteristic scale of every flat parameter of the layout, in layout order.
std::vector<double> ParameterScales(const ProblemSpec& spec,
                                    const VariableLayout& layout);

// Sets the boundary-condition components of the layout to their values.
void ApplyBoundaryConditions(const ProblemSpec& spec, VariableLayout* layout);

}  // namespace ttc

#include "src/transcription/transcription_impl.h"

#endif  // TTC_SRC_TRANSCRIPTION_TRANSCRIPTION_H_
