// Where the two-timescale scheme's saving shows: per scheme and mesh, the time to
// evaluate the residuals, the Jacobian (taped reverse mode; the autodiff reference; the
// floor of its local derivatives), and to factor the Levenberg-Marquardt
// normal matrix J^T J + D once with each sparse back end of this libceres (CHOLMOD,
// Eigen's simplicial LDL^T, CXSparse), with the structural nonzeros and fill-in as
// counters. docs/sparsity.md has the table and the command that made it.
//
// Ceres 2.1's sparse Cholesky classes are internal, so the libraries are called here
// with the settings of Ceres' wrappers, each with its own AMD on the scalar matrix: one
// symbolic analysis (BM_Analyze), then a numeric refactorization per iteration
// (BM_Factor). Ceres itself preorders by parameter blocks and factors in that order;
// BM_CeresLinearSolver measures that path end to end.
#include <benchmark/benchmark.h>
#include <cholmod.h>
#include <cs.h>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>
#include <utility>

#include "problems/hl20/hl20_guess.h"
#include "problems/hl20/hl20_problem.h"
#include "src/check/jacobian_structure.h"
#include "src/check/normal_equations.h"
#include "src/transcription/scheme.h"
#include "src/transcription/transcription.h"

namespace {

// The Jacobian pattern a factorization sees.
enum Pattern {
  kStructural = 0,  // true nonzeros of the constraint functions (ttc size's count)
  kCeresStored = 1  // what Ceres stores and factors: every residual x parameter block
};

struct Setup {
  ttc::hl20::Hl20Problem problem;
  std::unique_ptr<ttc::VariableLayout> layout;
  std::unique_ptr<ttc::CrossGridMap> map;
  ttc::Transcription transcription;  // the solver's (hinge residuals)
  ttc::Transcription autodiff;       // the same with the 104-wide autodiff Jacobian
  ttc::PaperSize paper;
  int64_t structural_nonzeros = 0;
  ceres::CRSMatrix jacobian[2];
  ttc::UpperMatrix normal[2];

  explicit Setup(const ttc::Scheme& scheme) {
    layout = ttc::MakeLayout(problem.spec(), scheme);
    map = ttc::MakeCrossGridMap(*layout);
    ttc::hl20::FillGuess(ttc::hl20::Hl20Guess{}, layout.get());
    ttc::ApplyBoundaryConditions(problem.spec(), layout.get());
    transcription = ttc::BuildTranscription(problem, *map, layout.get(), {});
    ttc::TranscriptionOptions autodiff_options;
    autodiff_options.jacobian = ttc::CollocationJacobian::kAutoDiff;
    autodiff = ttc::BuildTranscription(problem, *map, layout.get(), autodiff_options);
    paper = ttc::CountPaperSize(problem.spec(), scheme);

    ttc::TranscriptionOptions probe_options;
    probe_options.constraint_functions = true;
    ttc::Transcription probe =
        ttc::BuildTranscription(problem, *map, layout.get(), probe_options);
    const ttc::JacobianStructure s = ttc::ProbeJacobianStructure(
        &probe, layout.get(), ttc::ParameterScales(problem.spec(), *layout), 3, 1);
    structural_nonzeros = s.nonzeros();
    jacobian[kStructural] = ttc::ToCrs(s);
    transcription.problem->Evaluate({}, nullptr, nullptr, nullptr,
                                    &jacobian[kCeresStored]);
    if (jacobian[kCeresStored].num_rows != s.rows ||
        jacobian[kCeresStored].num_cols != s.cols) {
      throw std::logic_error("the probe and the solver's Jacobian differ in shape");
    }
    for (int p : {kStructural, kCeresStored}) {
      normal[p] = ttc::NormalMatrixUpper(jacobian[p]);
    }
  }
};

// Built once per mesh: the probe of the largest meshes takes seconds.
Setup& SetupOf(const benchmark::State& state) {
  static std::map<std::pair<int, int>, std::unique_ptr<Setup>> cache;
  const int slow = static_cast<int>(state.range(0)),
            ratio = static_cast<int>(state.range(1));
  std::unique_ptr<Setup>& s = cache[{slow, ratio}];
  if (!s) s = std::make_unique<Setup>(ttc::TwoTimescaleScheme(2, slow, ratio));
  return *s;
}

void SizeCounters(const Setup& s, benchmark::State& state) {
  const ceres::CRSMatrix& j = s.jacobian[kStructural];
  state.counters["rows"] = j.num_rows;
  state.counters["cols"] = j.num_cols;
  state.counters["jac_nnz"] = static_cast<double>(s.structural_nonzeros);
  state.counters["jac_stored"] =
      static_cast<double>(s.jacobian[kCeresStored].values.size());
  state.counters["paper_dense"] = static_cast<double>(s.paper.jacobian_dense_elements);
}

void FactorCounters(const Setup& s, int pattern, int64_t factor_nonzeros,
                    const std::vector<int>& order, benchmark::State& state) {
  SizeCounters(s, state);
  const int64_t independent_count = ttc::CholeskyFactorNonzeros(s.normal[pattern], order);
  state.counters["flops"] = ttc::CholeskyFactorFlops(s.normal[pattern], order);
  const double jtj = static_cast<double>(s.normal[pattern].nonZeros());
  state.counters["jtj_nnz"] = jtj;
  state.counters["L_nnz"] = static_cast<double>(factor_nonzeros);
  state.counters["fill"] = static_cast<double>(factor_nonzeros) / jtj;
  // The library's own count of its factor against src/normal_equations' count for the
  // same ordering: a bench whose fill numbers are wrong says so.
  if (factor_nonzeros != independent_count) {
    state.SkipWithError("factor nonzeros differ from the independent count");
  }
}

void BM_Residuals(benchmark::State& state) {
  Setup& s = SetupOf(state);
  std::vector<double> r;
  for (auto _ : state) {
    s.transcription.problem->Evaluate({}, nullptr, &r, nullptr, nullptr);
    benchmark::DoNotOptimize(r.data());
  }
  SizeCounters(s, state);
}

void JacobianOf(ttc::Transcription* t, benchmark::State& state, int threads = 1) {
  Setup& s = SetupOf(state);
  std::vector<double> r;
  ceres::CRSMatrix jacobian;
  ceres::Problem::EvaluateOptions options;
  options.num_threads = threads;
  for (auto _ : state) {
    t->problem->Evaluate(options, nullptr, &r, nullptr, &jacobian);
    benchmark::DoNotOptimize(jacobian.values.data());
  }
  SizeCounters(s, state);
  // The distinct points whose local derivatives one evaluation computes (BM_LocalFloor).
  state.counters["distinct_points"] =
      static_cast<double>(t->local_derivatives->Entries().size());
}

// The Jacobian (taped, the solver's default).
void BM_Jacobian(benchmark::State& state) {
  JacobianOf(&SetupOf(state).transcription, state);
}
// The taped Jacobian on two threads (Ceres evaluates residual blocks in parallel).
void BM_JacobianTwoThreads(benchmark::State& state) {
  JacobianOf(&SetupOf(state).transcription, state, 2);
}
// The same with the 104-wide autodiff reference (CollocationJacobian::kAutoDiff).
void BM_JacobianAutoDiff(benchmark::State& state) {
  JacobianOf(&SetupOf(state).autodiff, state);
}

// The floor of a Jacobian evaluation: the local Jacobians (24-wide Jets, as
// LocalDerivativeCache computes them) of the rates and path constraints at the distinct
// points one evaluation reads, and nothing else.
void BM_LocalFloor(benchmark::State& state) {
  using Local = ceres::Jet<double, ttc::kLocalJetWidth>;
  Setup& s = SetupOf(state);
  s.transcription.problem->Evaluate({}, nullptr, nullptr, nullptr, nullptr);
  ceres::CRSMatrix jacobian;
  s.transcription.problem->Evaluate({}, nullptr, nullptr, nullptr, &jacobian);
  const auto entries = s.transcription.local_derivatives->Entries();
  const auto& spec = s.problem.spec();
  const int ns = spec.num_states(), nu = static_cast<int>(spec.controls.size());
  std::vector<Local> out(std::max(ns, static_cast<int>(spec.path_constraints.size())));
  Local in[ttc::kLocalJetWidth];
  for (auto _ : state) {
    for (const auto& e : entries) {
      const int n_in = static_cast<int>(e->input_bits.size());
      for (int k = 0; k < n_in; ++k) {
        double v;
        std::memcpy(&v, &e->input_bits[k], sizeof v);
        in[k] = Local(v, k);
      }
      if (e->function == ttc::LocalDerivativeCache::kRates) {
        s.problem.Rates(in, in + ns, in[ns + nu], out.data());
      } else {
        s.problem.PathConstraints(in, in + ns, in[ns + nu], out.data());
      }
      benchmark::DoNotOptimize(out.data());
    }
  }
  state.counters["distinct_points"] = static_cast<double>(entries.size());
}

// A non-owning CHOLMOD view of the upper triangle (stype 1, as Ceres passes it).
cholmod_sparse CholmodView(ttc::UpperMatrix& a) {
  cholmod_sparse m{};
  m.nrow = m.ncol = static_cast<size_t>(a.cols());
  m.nzmax = static_cast<size_t>(a.nonZeros());
  m.p = a.outerIndexPtr();
  m.i = a.innerIndexPtr();
  m.x = a.valuePtr();
  m.stype = 1;
  m.itype = CHOLMOD_INT;
  m.xtype = CHOLMOD_REAL;
  m.dtype = CHOLMOD_DOUBLE;
  m.sorted = 1;
  m.packed = 1;
  return m;
}

struct Cholmod {
  cholmod_common cc;
  cholmod_factor* factor = nullptr;
  Cholmod() {
    cholmod_start(&cc);
    // Ceres' SuiteSparse::AnalyzeCholesky: AMD only, supernodal when CHOLMOD thinks so.
    cc.nmethods = 1;
    cc.method[0].ordering = CHOLMOD_AMD;
    cc.supernodal = CHOLMOD_AUTO;
  }
  ~Cholmod() {
    if (factor) cholmod_free_factor(&factor, &cc);
    cholmod_finish(&cc);
  }
  void Analyze(cholmod_sparse* a) {
    if (factor) cholmod_free_factor(&factor, &cc);
    factor = cholmod_analyze(a, &cc);
    if (!factor || cc.status != CHOLMOD_OK) throw std::runtime_error("cholmod_analyze");
  }
  void Factorize(cholmod_sparse* a) {
    if (!cholmod_factorize(a, factor, &cc) || cc.status != CHOLMOD_OK) {
      throw std::runtime_error("cholmod_factorize: not positive definite");
    }
  }
  std::vector<int> Order() const {
    const int* perm = static_cast<const int*>(factor->Perm);
    return std::vector<int>(perm, perm + factor->n);
  }
};

struct CxSparse {
  cs_di a{};
  cs_dis* symbolic = nullptr;
  cs_din* numeric = nullptr;
  explicit CxSparse(ttc::UpperMatrix& m) {
    a.nzmax = static_cast<int>(m.nonZeros());
    a.m = a.n = static_cast<int>(m.cols());
    a.p = m.outerIndexPtr();
    a.i = m.innerIndexPtr();
    a.x = m.valuePtr();
    a.nz = -1;
  }
  ~CxSparse() {
    cs_di_nfree(numeric);
    cs_di_sfree(symbolic);
  }
  void Analyze() {
    cs_di_sfree(symbolic);
    symbolic = cs_di_schol(1, &a);  // 1: AMD on A + A^T, as Ceres' CXSparse
    if (!symbolic) throw std::runtime_error("cs_schol");
  }
  void Factorize() {
    cs_di_nfree(numeric);
    numeric = cs_di_chol(&a, symbolic);
    if (!numeric) throw std::runtime_error("cs_chol: not positive definite");
  }
  int64_t FactorNonzeros() const { return symbolic->cp[a.n]; }
  std::vector<int> Order() const {  // pinv is old -> new
    std::vector<int> order(a.n);
    for (int old = 0; old < a.n; ++old) order[symbolic->pinv[old]] = old;
    return order;
  }
};

// Ceres' EIGEN_SPARSE default for SPARSE_NORMAL_CHOLESKY.
using EigenLdlt =
    Eigen::SimplicialLDLT<ttc::UpperMatrix, Eigen::Upper, Eigen::AMDOrdering<int>>;

int64_t EigenFactorNonzeros(const EigenLdlt& ldlt, int n) {
  // L is unit lower triangular and stored without its diagonal.
  return ldlt.matrixL().nestedExpression().nonZeros() + n;
}

std::vector<int> EigenOrder(const EigenLdlt& ldlt) {
  const auto& pinv = ldlt.permutationPinv().indices();
  return std::vector<int>(pinv.data(), pinv.data() + pinv.size());
}

void BM_AnalyzeSuiteSparse(benchmark::State& state) {
  Setup& s = SetupOf(state);
  const int pattern = static_cast<int>(state.range(2));
  cholmod_sparse a = CholmodView(s.normal[pattern]);
  Cholmod cholmod;
  for (auto _ : state) cholmod.Analyze(&a);
  FactorCounters(s, pattern, static_cast<int64_t>(cholmod.cc.lnz), cholmod.Order(),
                 state);
}

void BM_FactorSuiteSparse(benchmark::State& state) {
  Setup& s = SetupOf(state);
  const int pattern = static_cast<int>(state.range(2));
  cholmod_sparse a = CholmodView(s.normal[pattern]);
  Cholmod cholmod;
  cholmod.Analyze(&a);
  for (auto _ : state) cholmod.Factorize(&a);
  FactorCounters(s, pattern, static_cast<int64_t>(cholmod.cc.lnz), cholmod.Order(),
                 state);
  // Supernodal storage holds explicit zeros of the relaxed supernodes too.
  state.counters["L_stored"] = static_cast<double>(
      cholmod.factor->is_super ? cholmod.factor->xsize : cholmod.factor->nzmax);
  state.counters["supernodal"] = cholmod.factor->is_super;
}

void BM_AnalyzeEigen(benchmark::State& state) {
  Setup& s = SetupOf(state);
  const int pattern = static_cast<int>(state.range(2));
  const ttc::UpperMatrix& a = s.normal[pattern];
  EigenLdlt ldlt;
  for (auto _ : state) ldlt.analyzePattern(a);
  ldlt.factorize(a);
  FactorCounters(s, pattern, EigenFactorNonzeros(ldlt, static_cast<int>(a.cols())),
                 EigenOrder(ldlt), state);
}

void BM_FactorEigen(benchmark::State& state) {
  Setup& s = SetupOf(state);
  const int pattern = static_cast<int>(state.range(2));
  const ttc::UpperMatrix& a = s.normal[pattern];
  EigenLdlt ldlt;
  ldlt.analyzePattern(a);
  for (auto _ : state) {
    ldlt.factorize(a);
    if (ldlt.info() != Eigen::Success) state.SkipWithError("Eigen LDLT failed");
  }
  FactorCounters(s, pattern, EigenFactorNonzeros(ldlt, static_cast<int>(a.cols())),
                 EigenOrder(ldlt), state);
}

void BM_AnalyzeCXSparse(benchmark::State& state) {
  Setup& s = SetupOf(state);
  const int pattern = static_cast<int>(state.range(2));
  CxSparse cx(s.normal[pattern]);
  for (auto _ : state) cx.Analyze();
  FactorCounters(s, pattern, cx.FactorNonzeros(), cx.Order(), state);
}

void BM_FactorCXSparse(benchmark::State& state) {
  Setup& s = SetupOf(state);
  const int pattern = static_cast<int>(state.range(2));
  CxSparse cx(s.normal[pattern]);
  cx.Analyze();
  for (auto _ : state) cx.Factorize();
  FactorCounters(s, pattern, cx.FactorNonzeros(), cx.Order(), state);
}

// Cross-check: Ceres' own SPARSE_NORMAL_CHOLESKY, linear_solver_time per
// Levenberg-Marquardt iteration over a fixed number of iterations from the guess (forming
// J^T J, one block-AMD ordering and symbolic analysis, factor and solve each time).
void BM_CeresLinearSolver(benchmark::State& state) {
  Setup& s = SetupOf(state);
  const auto library = static_cast<ceres::SparseLinearAlgebraLibraryType>(state.range(2));
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.sparse_linear_algebra_library_type = library;
  options.num_threads = 1;
  options.max_num_iterations = 10;
  options.function_tolerance = options.gradient_tolerance = options.parameter_tolerance =
      0;
  options.logging_type = ceres::SILENT;
  double* values = s.layout->state(0, 0);
  const std::vector<double> saved(values, values + s.layout->num_parameters());
  int solves = 0;
  for (auto _ : state) {
    ceres::Solver::Summary summary;
    ceres::Solve(options, s.transcription.problem.get(), &summary);
    std::copy(saved.begin(), saved.end(), values);
    solves = summary.num_successful_steps + summary.num_unsuccessful_steps;
    if (solves == 0) {
      state.SkipWithError(summary.message.c_str());
      break;
    }
    state.SetIterationTime(summary.linear_solver_time_in_seconds / solves);
  }
  SizeCounters(s, state);
  state.counters["lm_iterations"] = solves;
}

// A residual of the given block sizes, r = A x + b + 0.1 sin(A x) with fixed random A
// and b: Ceres' linear solver sees the same block structure as the transcription's, and
// the solve takes its iterations (it is not linear).
class SyntheticBlockCost : public ceres::CostFunction {
 public:
  SyntheticBlockCost(int rows, const std::vector<int>& sizes, unsigned seed) {
    set_num_residuals(rows);
    for (int n : sizes) {
      mutable_parameter_block_sizes()->push_back(n);
      offsets_.push_back(columns_);  // block k's first column in a row of A
      columns_ += n;
    }
    a_.resize(static_cast<size_t>(rows) * columns_);
    b_.resize(rows);
    for (double& v : a_) v = Uniform(&seed);
    for (double& v : b_) v = Uniform(&seed);
  }
  bool Evaluate(double const* const* x, double* residuals,
                double** jacobians) const override {
    const std::vector<int>& sizes = parameter_block_sizes();
    const int rows = num_residuals();
    std::vector<double> ax(rows, 0.0);
    for (int r = 0; r < rows; ++r)
      for (size_t k = 0; k < sizes.size(); ++k)
        for (int i = 0; i < sizes[k]; ++i) ax[r] += A(r, k, i) * x[k][i];
    for (int r = 0; r < rows; ++r) residuals[r] = ax[r] + b_[r] + 0.1 * std::sin(ax[r]);
    if (jacobians == nullptr) return true;
    for (size_t k = 0; k < sizes.size(); ++k) {
      if (jacobians[k] == nullptr) continue;  // a constant block
      for (int r = 0; r < rows; ++r)
        for (int i = 0; i < sizes[k]; ++i)
          jacobians[k][r * sizes[k] + i] = (1 + 0.1 * std::cos(ax[r])) * A(r, k, i);
    }
    return true;
  }

 private:
  // The entry of A in row r, column i of parameter block k.
  double A(int r, size_t k, int i) const { return a_[r * columns_ + offsets_[k] + i]; }
  static double Uniform(unsigned* seed) {
    *seed = *seed * 1664525u + 1013904223u;
    return (*seed >> 8) / double(1u << 24) - 0.5;
  }
  std::vector<double> a_, b_;
  std::vector<int> offsets_;
  int columns_ = 0;
};

// How the path-constraint blocks are grouped into Ceres residual blocks.
enum PathBlocks { kPathPerPoint = 0, kPathPerFineSegment = 1, kPathPerCoarseSegment = 2 };

// Ceres' linear solver (J^T J + D, its factorization and solves) per LM step on a
// synthetic problem with the transcription's residual and parameter blocks, the path
// blocks as they are (one per point) or merged, each merged block holding the rows of its
// points and the union of their parameter blocks: what merging them would save in
// J^T J (docs/sparsity.md). The same parameter blocks and constant components.
void BM_PathBlockGrouping(benchmark::State& state) {
  Setup& s = SetupOf(state);
  const auto grouping = static_cast<PathBlocks>(state.range(2));
  const ceres::Problem& source = *s.transcription.problem;
  std::map<const double*, std::vector<double>> copies;
  ceres::Problem::Options problem_options;
  ceres::Problem synthetic(problem_options);
  for (size_t b = 0; b < s.transcription.parameter_blocks.size(); ++b) {
    const double* block = s.transcription.parameter_blocks[b];
    const int size = source.ParameterBlockSize(block);
    std::vector<double>& copy = copies[block];
    copy.assign(block, block + size);
    synthetic.AddParameterBlock(copy.data(), size);
    const std::vector<int>& constant = s.transcription.constant_components[b];
    if (static_cast<int>(constant.size()) == size) {
      synthetic.SetParameterBlockConstant(copy.data());
    } else if (!constant.empty()) {
      synthetic.SetManifold(copy.data(), new ceres::SubsetManifold(size, constant));
    }
  }
  const int fine_segments = static_cast<int>(state.range(0) * state.range(1));
  const int points_per_group = grouping == kPathPerFineSegment ? 4
                               : grouping == kPathPerCoarseSegment
                                   ? 4 * static_cast<int>(state.range(1))
                                   : 1;
  const int groups = grouping == kPathPerPoint ? 0 : 4 * fine_segments / points_per_group;
  std::vector<int> group_rows(groups, 0);
  std::vector<std::vector<double*>> group_blocks(groups);
  unsigned seed = 12345;
  int residual_blocks = 0;
  int64_t pairs = 0;
  auto add = [&](int rows, const std::vector<double*>& blocks) {
    std::vector<double*> mine;
    std::vector<int> sizes;
    for (double* b : blocks) {
      mine.push_back(copies[b].data());
      sizes.push_back(source.ParameterBlockSize(b));
    }
    synthetic.AddResidualBlock(new SyntheticBlockCost(rows, sizes, seed++), nullptr,
                               mine);
    ++residual_blocks;
    pairs += static_cast<int64_t>(blocks.size()) * (blocks.size() + 1) / 2;
  };
  for (const ttc::ResidualLabel& label : s.transcription.residuals) {
    std::vector<double*> blocks;
    source.GetParameterBlocksForResidualBlock(label.id, &blocks);
    const int rows = source.GetCostFunctionForResidualBlock(label.id)->num_residuals();
    if (label.kind != "path" || grouping == kPathPerPoint) {
      add(rows, blocks);
      continue;
    }
    const int g = std::min(label.index / points_per_group, groups - 1);
    group_rows[g] += rows;
    for (double* b : blocks)
      if (std::find(group_blocks[g].begin(), group_blocks[g].end(), b) ==
          group_blocks[g].end())
        group_blocks[g].push_back(b);
  }
  for (int g = 0; g < groups; ++g) add(group_rows[g], group_blocks[g]);

  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.num_threads = 1;
  options.max_num_iterations = 20;
  options.function_tolerance = options.gradient_tolerance = options.parameter_tolerance =
      0;
  options.logging_type = ceres::SILENT;
  std::map<const double*, std::vector<double>> start = copies;
  int solves = 0;
  for (auto _ : state) {
    ceres::Solver::Summary summary;
    ceres::Solve(options, &synthetic, &summary);
    for (auto& [block, copy] : copies) copy = start[block];
    solves = summary.num_successful_steps + summary.num_unsuccessful_steps;
    if (solves == 0) {
      state.SkipWithError(summary.message.c_str());
      break;
    }
    state.SetIterationTime(summary.linear_solver_time_in_seconds / solves);
  }
  state.counters["residual_blocks"] = residual_blocks;
  state.counters["block_pairs"] = static_cast<double>(pairs);
  state.counters["lm_iterations"] = solves;
}

// (segments of the translational grid, ratio): the paper's 12/48 and its standard 48;
// ratios 1, 2, 4, 8 at 48 rotational segments; the ladder 24/96 .. 96/384 with standard
// 96/192/384 beside it.
const std::vector<std::pair<int, int>> kMeshes = {{48, 1},  {12, 4}, {24, 2}, {6, 8},
                                                  {24, 4},  {48, 4}, {96, 4}, {96, 1},
                                                  {192, 1}, {384, 1}};

void Meshes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"slow", "ratio"});
  for (auto [slow, ratio] : kMeshes) b->Args({slow, ratio});
  b->Unit(benchmark::kMillisecond);
}

void MeshesByPattern(benchmark::internal::Benchmark* b) {
  b->ArgNames({"slow", "ratio", "pattern"});
  for (auto [slow, ratio] : kMeshes) {
    for (int pattern : {kStructural, kCeresStored}) b->Args({slow, ratio, pattern});
  }
  b->Unit(benchmark::kMillisecond);
}

void MeshesByLibrary(benchmark::internal::Benchmark* b) {
  b->ArgNames({"slow", "ratio", "library"});
  for (auto [slow, ratio] : kMeshes) {
    for (int library : {ceres::SUITE_SPARSE, ceres::EIGEN_SPARSE, ceres::CX_SPARSE}) {
      b->Args({slow, ratio, library});
    }
  }
  // One Solve per repetition: its time is already a mean over its iterations.
  b->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
}

void MeshesByPathGrouping(benchmark::internal::Benchmark* b) {
  b->ArgNames({"slow", "ratio", "path_blocks"});
  for (auto [slow, ratio] : kMeshes) {
    if (ratio < 2) continue;  // two-timescale meshes
    for (int g : {kPathPerPoint, kPathPerFineSegment, kPathPerCoarseSegment})
      b->Args({slow, ratio, g});
  }
  b->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK(BM_Residuals)->Apply(Meshes);
BENCHMARK(BM_Jacobian)->Apply(Meshes);
BENCHMARK(BM_JacobianTwoThreads)->Apply(Meshes);
BENCHMARK(BM_JacobianAutoDiff)->Apply(Meshes);
BENCHMARK(BM_LocalFloor)->Apply(Meshes);
BENCHMARK(BM_AnalyzeSuiteSparse)->Apply(MeshesByPattern);
BENCHMARK(BM_FactorSuiteSparse)->Apply(MeshesByPattern);
BENCHMARK(BM_AnalyzeEigen)->Apply(MeshesByPattern);
BENCHMARK(BM_FactorEigen)->Apply(MeshesByPattern);
BENCHMARK(BM_AnalyzeCXSparse)->Apply(MeshesByPattern);
BENCHMARK(BM_FactorCXSparse)->Apply(MeshesByPattern);
BENCHMARK(BM_CeresLinearSolver)->Apply(MeshesByLibrary);
BENCHMARK(BM_PathBlockGrouping)->Apply(MeshesByPathGrouping);

BENCHMARK_MAIN();
