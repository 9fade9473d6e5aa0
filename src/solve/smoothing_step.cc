#include "src/solve/smoothing_step.h"

#include <Eigen/SPQRSupport>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "src/check/jacobian_structure.h"
#include "src/check/multipliers.h"

namespace ttc {
namespace {

using QrMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;

bool Selected(const std::string& row, const std::vector<std::string>& quantities) {
  if (quantities.empty()) return true;
  // Smoothing rows are named after their quantity with a trailing "''".
  const std::string name = row.size() > 2 ? row.substr(0, row.size() - 2) : row;
  return std::find(quantities.begin(), quantities.end(), name) != quantities.end();
}

// The smoothing rows' values and Jacobian at the point, and which rows are chosen.
struct SmoothingRows {
  std::vector<double> residuals;
  ceres::CRSMatrix jacobian;
  std::vector<char> chosen;
};

SmoothingRows EvaluateSmoothing(const Transcription& probe,
                                const std::vector<std::string>& quantities,
                                bool with_jacobian) {
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = VariableBlocks(probe);
  SmoothingRows s;
  for (const ResidualLabel& l : probe.residuals) {
    if (l.kind != "smoothing") continue;
    evaluate.residual_blocks.push_back(l.id);
    for (const std::string& row : l.rows) s.chosen.push_back(Selected(row, quantities));
  }
  if (evaluate.residual_blocks.empty())
    throw std::invalid_argument("smoothing step: the probe has no smoothing rows");
  if (!probe.problem->Evaluate(evaluate, nullptr, &s.residuals, nullptr,
                               with_jacobian ? &s.jacobian : nullptr))
    throw std::runtime_error("smoothing step: the smoothing rows could not be evaluated");
  return s;
}

}  // namespace

double SmoothingMeasure(const Transcription& probe,
                        const std::vector<std::string>& quantities) {
  const SmoothingRows s = EvaluateSmoothing(probe, quantities, false);
  double sum = 0;
  for (size_t r = 0; r < s.residuals.size(); ++r)
    if (s.chosen[r]) sum += s.residuals[r] * s.residuals[r];
  return sum;
}

double ActiveViolation(const Transcription& probe, const ProblemSpec& spec,
                       const VariableLayout& layout, std::string* where) {
  const ActiveConstraints a = ActiveConstraintsAt(probe, spec, layout, 0.0, false);
  double worst = 0;
  for (int r = 0; r < a.rows; ++r) {
    const double v = std::max(a.residual[r] - a.upper[r], a.lower[r] - a.residual[r]);
    if (v > worst) {
      worst = v;
      if (where != nullptr) *where = a.names[r];
    }
  }
  return worst;
}

namespace {

// A correction's least squares, kept for the chord corrections after it: its QR, the
// rows it held (each at the bound it was held at) and the free columns.
struct CorrectionFactor {
  std::unique_ptr<Eigen::SPQR<QrMatrix>> qr;
  std::vector<int> rows;
  std::vector<int> side;  // ActiveConstraints::active of each held row
  int stacked_rows = 0;   // rows of the factorized matrix
  double root_rho = 0;
  std::vector<MultiplierEstimate::Column> columns;
};

// Moves the layout's free columns by the scaled step d, each clipped to its bounds;
// returns how many were clipped.
int MoveClipped(const std::vector<MultiplierEstimate::Column>& columns,
                const Eigen::VectorXd& d) {
  int clipped = 0;
  for (size_t c = 0; c < columns.size(); ++c) {
    const MultiplierEstimate::Column& column = columns[c];
    const double moved = *column.value + d[c] * column.scale;
    const double value = std::min(std::max(moved, column.lower), column.upper);
    if (value != moved) ++clipped;
    *column.value = value;
  }
  return clipped;
}

SmoothingStepRecord TakeStep(const Transcription& probe, const ProblemSpec& spec,
                             const VariableLayout& layout,
                             const NullSpaceSmoothingSettings& settings, double damping,
                             bool with_smoothing, CorrectionFactor* keep);

// A chord correction: the kept factorization's step for the rows' values at the point
// the layout holds (no Jacobian, no QR), applied as a full correction is.
void TakeChordStep(const Transcription& probe, const ProblemSpec& spec,
                   const VariableLayout& layout, const CorrectionFactor& f) {
  const ActiveConstraints a = ActiveConstraintsAt(probe, spec, layout, 0.0, false);
  std::vector<double> rhs(f.stacked_rows, 0.0);  // the objective and damping rows: 0
  for (size_t i = 0; i < f.rows.size(); ++i) {
    const int r = f.rows[i];
    rhs[i] = f.root_rho * ((f.side[i] == 1 ? a.upper[r] : a.lower[r]) - a.residual[r]);
  }
  const Eigen::VectorXd d =
      f.qr->solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), rhs.size()));
  if (f.qr->info() != Eigen::Success || !d.allFinite())
    throw std::runtime_error("chord correction: the least squares solve failed");
  MoveClipped(f.columns, d);
}

}  // namespace

SmoothingStepRecord TakeNullSpaceSmoothingStep(const Transcription& probe,
                                               const ProblemSpec& spec,
                                               const VariableLayout& layout,
                                               const NullSpaceSmoothingSettings& settings,
                                               double damping, bool with_smoothing) {
  return TakeStep(probe, spec, layout, settings, damping, with_smoothing, nullptr);
}

namespace {

SmoothingStepRecord TakeStep(const Transcription& probe, const ProblemSpec& spec,
                             const VariableLayout& layout,
                             const NullSpaceSmoothingSettings& settings, double damping,
                             bool with_smoothing, CorrectionFactor* keep) {
  const auto start = std::chrono::steady_clock::now();
  SmoothingStepRecord record;
  record.damping = damping;
  const ActiveConstraints a =
      ActiveConstraintsAt(probe, spec, layout, settings.active_tolerance);
  // A correction needs no smoothing rows (the probe may have none).
  const SmoothingRows s = with_smoothing
                              ? EvaluateSmoothing(probe, settings.quantities, true)
                              : SmoothingRows{};
  const int columns = static_cast<int>(a.columns.size());
  if (with_smoothing && s.jacobian.num_cols != columns)
    throw std::invalid_argument("smoothing step: columns do not match");
  std::vector<int> active = a.active;
  auto to_bound = [&](int r) {  // the change that puts row r on the bound it is held at
    return (active[r] == 1 ? a.upper[r] : a.lower[r]) - a.residual[r];
  };
  for (int r = 0; r < a.rows; ++r)
    if (active[r] == 1 || active[r] == -1) ++record.initially_active_inequalities;

  // Stacked rows: [L; sqrt(rho) J_A; sqrt(rho) e_obj; sqrt(mu) I], right side
  // [-r_S; sqrt(rho) b_A; 0; 0]. Inactive inequality rows that the linearized step
  // takes past a bound join A at that bound, and the step is solved again.
  const double root_rho = std::sqrt(settings.constraint_weight);
  const double root_mu = std::sqrt(damping);
  Eigen::VectorXd d;
  auto qr = std::make_unique<Eigen::SPQR<QrMatrix>>();
  std::vector<int> held_rows;
  int stacked_rows = 0;
  for (record.passes = 1;; ++record.passes) {
    std::vector<Eigen::Triplet<double, SuiteSparse_long>> entries;
    std::vector<double> rhs;
    std::vector<int> smoothing_rows, active_rows;  // the rows used, in order
    for (int r = 0; r < s.jacobian.num_rows; ++r) {
      if (!s.chosen[r] || !with_smoothing) continue;
      const int row = static_cast<int>(rhs.size());
      for (int k = s.jacobian.rows[r]; k < s.jacobian.rows[r + 1]; ++k) {
        const double v = s.jacobian.values[k] * a.columns[s.jacobian.cols[k]].scale;
        if (v != 0.0) entries.emplace_back(row, s.jacobian.cols[k], v);
      }
      rhs.push_back(-s.residuals[r]);
      smoothing_rows.push_back(r);
    }
    const int first_active = static_cast<int>(rhs.size());
    for (int r = 0; r < a.rows; ++r) {
      if (active[r] == 0) continue;
      const int row = static_cast<int>(rhs.size());
      for (int k = a.row_start[r]; k < a.row_start[r + 1]; ++k)
        if (a.value[k] != 0.0)
          entries.emplace_back(row, a.column[k], root_rho * a.value[k]);
      rhs.push_back(root_rho * to_bound(r));
      active_rows.push_back(r);
    }
    if (a.objective_column >= 0 && settings.hold_objective) {
      entries.emplace_back(static_cast<int>(rhs.size()), a.objective_column, root_rho);
      rhs.push_back(0.0);
    }
    const int first_damping = static_cast<int>(rhs.size());
    for (int c = 0; c < columns; ++c) {
      entries.emplace_back(static_cast<int>(rhs.size()), c, root_mu);
      rhs.push_back(0.0);
    }
    QrMatrix m(static_cast<SuiteSparse_long>(rhs.size()), columns);
    m.setFromTriplets(entries.begin(), entries.end());
    m.makeCompressed();
    qr->compute(m);
    if (qr->info() != Eigen::Success)
      throw std::runtime_error("smoothing step: SuiteSparseQR failed");
    d = qr->solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), rhs.size()));
    if (qr->info() != Eigen::Success || !d.allFinite())
      throw std::runtime_error("smoothing step: the least squares solve failed");
    held_rows = active_rows;
    stacked_rows = static_cast<int>(rhs.size());

    // The linear model's S and how well it holds the active rows.
    const Eigen::VectorXd md = m * d;
    double predicted = 0, held = 0;
    for (int i = 0; i < first_active; ++i) {
      const double v = s.residuals[smoothing_rows[i]] + md[i];
      predicted += v * v;
    }
    for (int i = first_active; i < first_damping; ++i)
      held = std::max(held, std::abs(md[i] - rhs[i]) / root_rho);
    record.predicted = predicted;
    record.linear_residual = held;
    record.active_rows = static_cast<int>(active_rows.size());

    int added = 0;
    for (int r = 0; r < a.rows; ++r) {
      if (active[r] != 0) continue;
      double moved = a.residual[r];
      for (int k = a.row_start[r]; k < a.row_start[r + 1]; ++k)
        moved += a.value[k] * d[a.column[k]];
      if (moved > a.upper[r]) {
        active[r] = 1;
        ++added;
      } else if (moved < a.lower[r]) {
        active[r] = -1;
        ++added;
      }
    }
    record.added += added;
    if (added == 0 || record.passes >= settings.max_passes) break;
  }
  record.active_inequalities = 0;
  for (int r = 0; r < a.rows; ++r)
    if (active[r] == 1 || active[r] == -1) ++record.active_inequalities;
  record.step_norm = d.lpNorm<Eigen::Infinity>();
  record.clipped = MoveClipped(a.columns, d);
  if (keep != nullptr && !with_smoothing) {
    keep->qr = std::move(qr);
    keep->rows = held_rows;
    keep->side.clear();
    for (int r : held_rows) keep->side.push_back(active[r]);
    keep->stacked_rows = stacked_rows;
    keep->root_rho = root_rho;
    keep->columns = a.columns;
  }
  record.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return record;
}

}  // namespace
}  // namespace ttc

namespace ttc {

CorrectionOutcome CorrectOntoActiveConstraints(const Transcription& probe,
                                               const ProblemSpec& spec,
                                               VariableLayout* layout,
                                               const NullSpaceSmoothingSettings& settings,
                                               int max_corrections, int backtracks) {
  double* values = layout->state(0, 0);
  const int n = layout->num_parameters();
  CorrectionOutcome out;
  out.before = out.after = ActiveViolation(probe, spec, *layout);
  std::vector<double> before, full;
  CorrectionFactor factor;  // of the last full correction; no qr: none to reuse
  int chord_steps = 0;      // since that factorization
  for (int c = 0;;) {
    const bool chord =
        factor.qr && settings.chord_rate > 0 && chord_steps < settings.max_chord_steps;
    if ((!chord && c >= max_corrections) || out.after <= settings.converged_violation)
      break;
    before.assign(values, values + n);
    if (chord) {
      ++chord_steps;
      bool moved = true;
      try {
        TakeChordStep(probe, spec, *layout, factor);
      } catch (const std::exception&) {
        moved = false;
      }
      const double v = moved ? ActiveViolation(probe, spec, *layout) : out.after;
      if (moved) ++out.tried;
      if (v < settings.chord_rate * out.after) {
        out.after = v;
        ++out.kept;
        ++out.chord_kept;
        continue;
      }
      // Not converging fast enough on the old Jacobian: a full correction from here.
      std::copy(before.begin(), before.end(), values);
      factor.qr.reset();
      continue;
    }
    ++c;
    try {
      TakeStep(probe, spec, *layout, settings, settings.correction_damping, false,
               &factor);
      chord_steps = 0;
    } catch (const std::exception& e) {
      std::copy(before.begin(), before.end(), values);
      out.stopped_by = e.what();
      break;
    }
    ++out.tried;
    ++out.factorizations;
    double v = ActiveViolation(probe, spec, *layout);
    // Far from the constraints the full step can overshoot (the linearization is
    // poor); a shorter step along it often still lowers the violation. Both ends are
    // within the variables' bounds, so every point between them is.
    if (!(v < out.after) && backtracks > 0) {
      factor.qr.reset();  // its point was not kept
      full.assign(values, values + n);
      double fraction = 1;
      for (int b = 0; b < backtracks && !(v < out.after); ++b) {
        fraction *= 0.5;
        for (int i = 0; i < n; ++i)
          values[i] = before[i] + fraction * (full[i] - before[i]);
        v = ActiveViolation(probe, spec, *layout);
      }
    }
    if (!(v < out.after)) {
      std::copy(before.begin(), before.end(), values);
      break;
    }
    out.after = v;
    ++out.kept;
  }
  return out;
}

}  // namespace ttc
