// Evaluates states, controls and rates of a multi-rate transcription at any lattice or
// collocation point, from parameter blocks fetched through a callback, with the
// cross-grid rules of model.md section 6. Results are memoized for one evaluation.
//
// The same code runs in two modes: with T = double over the layout's own values to find
// which parameter blocks a residual depends on (each fetch is recorded), with TapeScalars
// for the taped Jacobian (tape_scalar.h), and with Jets inside Ceres' autodiff (the
// reference). So the dependency list can never disagree with the arithmetic.
#ifndef TTC_SRC_TRANSCRIPTION_TRAJECTORY_EVALUATOR_H_
#define TTC_SRC_TRANSCRIPTION_TRAJECTORY_EVALUATOR_H_

#include <ceres/jet.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <vector>

#include "src/transcription/cross_grid_map.h"
#include "src/transcription/local_derivative_cache.h"
#include "src/transcription/problem_spec.h"
#include "src/transcription/tape_scalar.h"
#include "src/transcription/variable_layout.h"

namespace ttc {

// Derivative width of the local Jets used by LocalChainRule: enough for the full state,
// the controls and time of every problem here (HL-20: 13 + 7 + 1).
constexpr int kLocalJetWidth = 24;
// The narrower local Jets of the cached chain rule when at most this many inputs are
// differentiated (HL-20 without time: 13 + 7). Each derivative direction of a Jet is
// computed on its own, so a direction's numbers do not depend on the width.
constexpr int kNarrowLocalJetWidth = 20;

// y = f(x) for n_in inputs and n_out outputs. With Jets of any width N, f runs once on
// local Jets of width kLocalJetWidth seeded with the identity, and the chain rule
// y.v = sum_k (dy/dx_k) x_k.v carries the outer derivatives. A residual block with ~90
// parameters then pays one 21-wide evaluation of the dynamics per point instead of six
// 16-wide ones (DynamicAutoDiffCostFunction's passes), with identical derivatives.
template <class F>
void LocalChainRule(const F& f, const double* in, int n_in, double* out, int /*n_out*/) {
  f(in, out);
}
template <class F, int N>
void LocalChainRule(const F& f, const ceres::Jet<double, N>* in, int n_in,
                    ceres::Jet<double, N>* out, int n_out) {
  using Local = ceres::Jet<double, kLocalJetWidth>;
  if (n_in > kLocalJetWidth) throw std::logic_error("LocalChainRule: too many inputs");
  Local local_in[kLocalJetWidth];
  for (int k = 0; k < n_in; ++k) local_in[k] = Local(in[k].a, k);
  std::vector<Local> local_out(n_out);
  f(local_in, local_out.data());
  for (int i = 0; i < n_out; ++i) {
    out[i].a = local_out[i].a;
    out[i].v.setZero();
    for (int k = 0; k < n_in; ++k) {
      if (local_out[i].v[k] != 0.0) out[i].v += local_out[i].v[k] * in[k].v;
    }
  }
}

// LocalChainRule with the local Jacobian dy/dx shared through `cache` (null or
// disabled: plain LocalChainRule). It depends only on the input values, so it is looked
// up by them, or computed once and stored; the chain rule is the same loop over the same
// numbers, so the result is bit-identical to LocalChainRule's.
namespace internal {

// f's value and its n_out x n_in local Jacobian at `point`, on Jets of width W seeded
// for the first n_differentiated inputs; the other inputs enter as constants and their
// columns are zero.
template <int W, class F>
void LocalJacobian(const F& f, const double* point, int n_in, int n_differentiated,
                   int n_out, std::vector<double>* value, std::vector<double>* jacobian) {
  using Local = ceres::Jet<double, W>;
  Local local_in[kLocalJetWidth];
  for (int k = 0; k < n_in; ++k)
    local_in[k] = k < n_differentiated ? Local(point[k], k) : Local(point[k]);
  std::vector<Local> local_out(n_out);
  f(local_in, local_out.data());
  value->resize(n_out);
  jacobian->assign(n_out * n_in, 0.0);
  for (int i = 0; i < n_out; ++i) {
    (*value)[i] = local_out[i].a;
    for (int k = 0; k < n_differentiated; ++k)
      (*jacobian)[i * n_in + k] = local_out[i].v[k];
  }
}

// f's value and local Jacobian at the values of `in` (anything with a `.a`): from
// `cache` when it has them, else computed and stored there (null or disabled cache:
// computed, not stored). Only the first n_differentiated inputs (negative: all) are
// differentiated (the rest must not change f: a time-invariant problem's t); their Jets
// are kNarrowLocalJetWidth wide when that is enough, else kLocalJetWidth.
template <class F, class Scalar>
std::shared_ptr<const LocalDerivativeCache::Entry> LocalEntry(LocalDerivativeCache* cache,
                                                              int function, const F& f,
                                                              const Scalar* in, int n_in,
                                                              int n_out,
                                                              int n_differentiated) {
  if (n_in > kLocalJetWidth) throw std::logic_error("LocalChainRule: too many inputs");
  if (n_differentiated < 0) n_differentiated = n_in;
  double point[kLocalJetWidth];
  for (int k = 0; k < n_in; ++k) point[k] = in[k].a;
  const bool use_cache = cache != nullptr && cache->enabled();
  if (use_cache) {
    std::shared_ptr<const LocalDerivativeCache::Entry> found =
        cache->Find(function, point, n_in);
    if (found != nullptr) return found;
  }
  std::vector<double> value, jacobian;
  if (n_differentiated <= kNarrowLocalJetWidth) {
    LocalJacobian<kNarrowLocalJetWidth>(f, point, n_in, n_differentiated, n_out, &value,
                                        &jacobian);
  } else {
    LocalJacobian<kLocalJetWidth>(f, point, n_in, n_differentiated, n_out, &value,
                                  &jacobian);
  }
  if (use_cache)
    return cache->Insert(function, point, n_in, std::move(value), std::move(jacobian));
  auto local = std::make_shared<LocalDerivativeCache::Entry>();
  local->value = std::move(value);
  local->jacobian = std::move(jacobian);
  return local;
}

}  // namespace internal

// n_differentiated (default: all n_in) as for internal::LocalEntry.
template <class F>
void CachedLocalChainRule(LocalDerivativeCache* /*cache*/, int /*function*/, const F& f,
                          const double* in, int n_in, double* out, int n_out,
                          int /*n_differentiated*/ = -1) {
  LocalChainRule(f, in, n_in, out, n_out);
}
template <class F, int N>
void CachedLocalChainRule(LocalDerivativeCache* cache, int function, const F& f,
                          const ceres::Jet<double, N>* in, int n_in,
                          ceres::Jet<double, N>* out, int n_out,
                          int n_differentiated = -1) {
  if (cache == nullptr || !cache->enabled()) {
    LocalChainRule(f, in, n_in, out, n_out);
    return;
  }
  const std::shared_ptr<const LocalDerivativeCache::Entry> entry =
      internal::LocalEntry(cache, function, f, in, n_in, n_out, n_differentiated);
  // The outer derivatives are sparse (a node's own state is a unit vector): only the
  // span where in[k].v is nonzero can change out[i].v. Outside it each term is d * (+-0),
  // and adding that to a sum that started at +0 changes no bit when d is finite (the sum
  // can never become -0), so skipping it keeps the result identical.
  int first[kLocalJetWidth], length[kLocalJetWidth];
  for (int k = 0; k < n_in; ++k) {
    int lo = 0, hi = N;
    while (lo < N && in[k].v[lo] == 0.0) ++lo;
    while (hi > lo && in[k].v[hi - 1] == 0.0) --hi;
    first[k] = lo;
    length[k] = hi - lo;
  }
  const double* dy_dx = entry->jacobian.data();
  for (int i = 0; i < n_out; ++i) {
    out[i].a = entry->value[i];
    out[i].v.setZero();
    for (int k = 0; k < n_in; ++k) {
      const double d = dy_dx[i * n_in + k];
      if (d == 0.0) continue;
      if (std::isfinite(d)) {
        out[i].v.segment(first[k], length[k]) += d * in[k].v.segment(first[k], length[k]);
      } else {
        out[i].v += d * in[k].v;  // inf * 0 is NaN: every entry, as LocalChainRule
      }
    }
  }
}

// The chain rule on the tape: y_i gets an edge to each x_k with the local derivative
// dy_i/dx_k, from `cache` (null or disabled: computed here) as CachedLocalChainRule's Jet
// version, so the values are the same bits. Zero local derivatives add no edge (an
// infinite one is kept, and multiplies only where x_k has a derivative, where the dense
// Jet version makes every entry NaN).
template <class F>
void CachedLocalChainRule(LocalDerivativeCache* cache, int function, const F& f,
                          const TapeScalar* in, int n_in, TapeScalar* out, int n_out,
                          int n_differentiated = -1) {
  const std::shared_ptr<const LocalDerivativeCache::Entry> entry =
      internal::LocalEntry(cache, function, f, in, n_in, n_out, n_differentiated);
  Tape& tape = Tape::ThisThread();
  const double* dy_dx = entry->jacobian.data();
  for (int i = 0; i < n_out; ++i) {
    for (int k = 0; k < n_in; ++k) {
      const double d = dy_dx[i * n_in + k];
      if (d != 0.0) tape.Edge(in[k].node, d);
    }
    out[i] = TapeScalar(entry->value[i], tape.End());
  }
}
template <class F>
void LocalChainRule(const F& f, const TapeScalar* in, int n_in, TapeScalar* out,
                    int n_out) {
  CachedLocalChainRule(nullptr, 0, f, in, n_in, out, n_out);
}

// *x += value * xj + h * (slope * fj) and *x += w * y, with Jets evaluated in one pass
// without temporaries: the same IEEE operations in the same order as Ceres' Jet
// operators (a * s, (f.a * g.a, f.a * g.v + f.v * g.a), then the sums), so the results
// are bit-identical to the plain expressions, which the double versions are.
inline void AddHermiteTerm(double value, double xj, double h, double slope, double fj,
                           double* x) {
  *x += value * xj + h * (slope * fj);
}
template <int N>
void AddHermiteTerm(double value, const ceres::Jet<double, N>& xj,
                    const ceres::Jet<double, N>& h, double slope,
                    const ceres::Jet<double, N>& fj, ceres::Jet<double, N>* x) {
  const double slope_fa = slope * fj.a;
  x->a += value * xj.a + h.a * slope_fa;
  x->v += value * xj.v + (h.a * (slope * fj.v) + slope_fa * h.v);
}
inline void AddScaled(double w, double y, double* x) { *x += w * y; }
template <int N>
void AddScaled(double w, const ceres::Jet<double, N>& y, ceres::Jet<double, N>* x) {
  x->a += w * y.a;
  x->v += w * y.v;
}

// A parameter block of the layout, by role.
struct BlockRef {
  enum Kind { kState = 0, kControl = 1, kFinalTime = 2 };
  Kind kind;
  int group;  // kState only
  int index;  // node (kState) or control point (kControl)

  int64_t key() const { return (int64_t{kind} << 48) | (int64_t(group) << 32) | index; }
};

// The values of a layout's block, for an evaluator that reads a layout as it is.
inline const double* LayoutBlock(const VariableLayout& layout, const BlockRef& b) {
  switch (b.kind) {
    case BlockRef::kState:
      return layout.state(b.group, b.index);
    case BlockRef::kControl:
      return layout.control(b.index);
    default:
      return layout.final_time();
  }
}

namespace internal {

// Storage for the values an evaluator memoizes in one evaluation: pointers stay valid
// for the arena's life, and a chunk holds many values (an evaluation takes one or two
// allocations, not one per interpolated point: malloc and free were ~7% of a solve).
template <typename T>
class ValueArena {
 public:
  // n values, each T(0.0).
  T* Allocate(int n) {
    if (chunks_.empty() || used_ + n > capacity_) {
      capacity_ = std::max(n, kChunkElements);
      chunks_.emplace_back(new T[capacity_]);
      used_ = 0;
    }
    T* p = chunks_.back().get() + used_;
    used_ += n;
    std::fill(p, p + n, T(0.0));
    return p;
  }

 private:
  // ~16 KB of the 16-byte taped scalars; at least 16 values of wide Jets.
  static constexpr int kChunkElements =
      std::max<int>(16, static_cast<int>(16384 / sizeof(T)));
  std::vector<std::unique_ptr<T[]>> chunks_;
  int used_ = 0, capacity_ = 0;
};

// Memoized values by key. An evaluation looks up a few dozen at most, so a linear
// search over a flat list beats a tree (and allocates only as the list grows).
template <typename T>
class ValueMemo {
 public:
  const T* Find(int64_t key) const {
    for (const auto& e : entries_)
      if (e.first == key) return e.second;
    return nullptr;
  }
  const T* Add(int64_t key, const T* value) {
    entries_.emplace_back(key, value);
    return value;
  }

 private:
  std::vector<std::pair<int64_t, const T*>> entries_;
};

}  // namespace internal

template <typename T, class Problem>
class TrajectoryEvaluator {
 public:
  using Fetch = std::function<const T*(const BlockRef&)>;

  // `cache` (optional) shares the local derivatives with other evaluators.
  TrajectoryEvaluator(const Problem& problem, const CrossGridMap& map, Fetch fetch,
                      LocalDerivativeCache* cache = nullptr)
      : problem_(problem), map_(map), fetch_(std::move(fetch)), cache_(cache) {
    const auto& spec = problem_.spec();
    num_states_ = spec.num_states();
    num_controls_ = static_cast<int>(spec.controls.size());
    for (int k = 0; k < map_.num_groups(); ++k) {
      first_state_.push_back(spec.first_state_of_group(k));
      group_size_.push_back(static_cast<int>(spec.groups[k].states.size()));
    }
  }

  int first_state(int k) const { return first_state_[k]; }
  LocalDerivativeCache* cache() const { return cache_; }
  int group_size(int k) const { return group_size_[k]; }

  const T& FinalTime() { return *fetch_({BlockRef::kFinalTime, 0, 0}); }

  // Group k's states at lattice point m.
  const T* GroupStateAtLattice(int k, int m) {
    if (map_.IsNodeOf(k, m)) return fetch_({BlockRef::kState, k, map_.NodeOf(k, m)});
    return Memo(&group_state_lattice_, Key(k, m),
                [&] { return Interpolate(k, map_.StateAtLattice(k, m)); });
  }

  // Full state, controls and rates at lattice point m.
  const T* StateAtLattice(int m) {
    return Memo(&state_lattice_, m, [&] { return GatherLattice(m); });
  }
  const T* ControlAtLattice(int m) {
    if (map_.IsNodeOf(0, m)) {
      return fetch_({BlockRef::kControl, 0, map_.ControlPointOfLattice(m)});
    }
    return Memo(&control_lattice_, m,
                [&] { return InterpolateControl(map_.ControlAtLattice(m)); });
  }
  const T* RatesAtLattice(int m) {
    return Memo(&rates_lattice_, m, [&] {
      return Rates(StateAtLattice(m), ControlAtLattice(m), map_.LatticeTau(m));
    });
  }

  // Full state, controls and rates at collocation point p of group g.
  const T* StateAtCollocation(int g, int p) {
    return Memo(&state_collocation_, Key(g, p), [&] {
      T* x = arena_.Allocate(num_states_);
      for (int k = 0; k < map_.num_groups(); ++k) {
        const T* xk = Interpolate(k, map_.StateAtCollocation(k, g, p));
        for (int j = 0; j < group_size_[k]; ++j) x[first_state_[k] + j] = xk[j];
      }
      return x;
    });
  }
  const T* ControlAtCollocation(int g, int p) {
    if (g == 0)
      return fetch_({BlockRef::kControl, 0, CrossGridMap::ControlPointOfCollocation(p)});
    return Memo(&control_collocation_, Key(g, p),
                [&] { return InterpolateControl(map_.ControlAtCollocation(g, p)); });
  }
  const T* RatesAtCollocation(int g, int p) {
    return Memo(&rates_collocation_, Key(g, p), [&] {
      return Rates(StateAtCollocation(g, p), ControlAtCollocation(g, p),
                   map_.CollocationTau(g, p));
    });
  }

 private:
  static int64_t Key(int g, int p) { return int64_t(g) * 1000003 + p; }

  template <typename Make>
  const T* Memo(internal::ValueMemo<T>* memo, int64_t key, Make make) {
    if (const T* found = memo->Find(key)) return found;
    return memo->Add(key, make());
  }

  const T* GatherLattice(int m) {
    T* x = arena_.Allocate(num_states_);
    for (int k = 0; k < map_.num_groups(); ++k) {
      const T* xk = GroupStateAtLattice(k, m);
      for (int j = 0; j < group_size_[k]; ++j) x[first_state_[k] + j] = xk[j];
    }
    return x;
  }

  // Group k's quintic on segment loc.segment:
  //   x(s) = sum_j V_j(s) x_j + h sum_j S_j(s) f_j,  h = the segment's length
  //   (T / n_k on equal segments).
  const T* Interpolate(int k, const GridLocation& loc) {
    const T h = FinalTime() / map_.grid(k).WidthInverse(loc.segment);
    T* x = arena_.Allocate(group_size_[k]);
    for (int j = 0; j < 3; ++j) {
      const int node = 2 * loc.segment + j;
      const T* xj = fetch_({BlockRef::kState, k, node});
      const T* fj = RatesAtLattice(map_.LatticeOfNode(k, node)) + first_state_[k];
      for (int i = 0; i < group_size_[k]; ++i) {
        AddHermiteTerm(loc.hermite.value[j], xj[i], h, loc.hermite.slope[j], fj[i],
                       &x[i]);
      }
    }
    return x;
  }

  // Quartic through the five control points of coarsest segment loc.segment.
  const T* InterpolateControl(const GridLocation& loc) {
    T* u = arena_.Allocate(num_controls_);
    for (int j = 0; j < 5; ++j) {
      const T* uj = fetch_({BlockRef::kControl, 0, 4 * loc.segment + j});
      for (int i = 0; i < num_controls_; ++i) AddScaled(loc.quartic[j], uj[i], &u[i]);
    }
    return u;
  }

  const T* Rates(const T* x, const T* u, double tau) {
    // Inputs packed as (x, u, t) for the local chain rule.
    const int ns = num_states_, nu = num_controls_;
    const int n_in = ns + nu + 1;
    T* in = arena_.Allocate(n_in);
    std::copy(x, x + ns, in);
    std::copy(u, u + nu, in + ns);
    in[ns + nu] = tau * FinalTime();
    T* f = arena_.Allocate(ns);
    CachedLocalChainRule(
        cache_, LocalDerivativeCache::kRates,
        [this, ns, nu](const auto* v, auto* out) {
          problem_.Rates(v, v + ns, v[ns + nu], out);
        },
        in, n_in, f, num_states_, DifferentiatedLocalInputs<Problem>(ns, nu));
    return f;
  }

  const Problem& problem_;
  const CrossGridMap& map_;
  Fetch fetch_;
  LocalDerivativeCache* cache_;
  int num_states_ = 0, num_controls_ = 0;
  std::vector<int> first_state_, group_size_;
  internal::ValueArena<T> arena_;
  internal::ValueMemo<T> group_state_lattice_, state_lattice_, control_lattice_,
      rates_lattice_, state_collocation_, control_collocation_, rates_collocation_;
};

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_TRAJECTORY_EVALUATOR_H_
