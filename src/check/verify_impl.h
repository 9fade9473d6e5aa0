// Template part of verify.h.
#ifndef TTC_SRC_CHECK_VERIFY_IMPL_H_
#define TTC_SRC_CHECK_VERIFY_IMPL_H_

#include <stdexcept>

namespace ttc {
namespace internal {

// The time at `fraction` of segment `segment` of `grid` (uniform grids: the historical
// T (segment + fraction) / n).
inline double SegmentTime(const GroupGrid& grid, double T, int segment, double fraction) {
  if (grid.uniform) return T * (segment + fraction) / grid.segments;
  return T * (grid.node_tau[2 * segment] + fraction * grid.Width(segment));
}

}  // namespace internal

template <class Problem>
CollocatedTrajectory<Problem>::CollocatedTrajectory(const Problem& problem,
                                                    const CrossGridMap& map,
                                                    const VariableLayout& layout)
    : map_(map), layout_(layout) {
  const ProblemSpec& spec = problem.spec();
  num_states_ = spec.num_states();
  auto fetch = [&layout](const BlockRef& b) { return LayoutBlock(layout, b); };
  // The rates at every node are what the transcription's quintics use; the evaluator
  // computes them with the same cross-grid rules as the residual blocks.
  TrajectoryEvaluator<double, Problem> ev(problem, map, fetch);
  node_rates_.resize(layout.num_groups());
  for (int g = 0; g < layout.num_groups(); ++g) {
    first_state_.push_back(spec.first_state_of_group(g));
    for (int n = 0; n < layout.grid(g).num_nodes(); ++n) {
      const double* f = ev.RatesAtLattice(map.LatticeOfNode(g, n)) + first_state_[g];
      node_rates_[g].emplace_back(f, f + layout.num_states(g));
    }
  }
}

template <class Problem>
std::vector<double> CollocatedTrajectory<Problem>::State(double t) const {
  const double T = final_time();
  const double tau = std::clamp(t / T, 0.0, 1.0);
  std::vector<double> x(num_states_, 0.0);
  for (int g = 0; g < layout_.num_groups(); ++g) {
    double s = 0;
    const int segment = layout_.grid(g).SegmentOf(tau, &s);
    const HermiteWeights w = QuinticHermiteWeights(s);
    const double h = T / layout_.grid(g).WidthInverse(segment);
    for (int j = 0; j < 3; ++j) {
      const int node = 2 * segment + j;
      const double* xj = layout_.state(g, node);
      const std::vector<double>& fj = node_rates_[g][node];
      for (int i = 0; i < layout_.num_states(g); ++i) {
        x[first_state_[g] + i] += w.value[j] * xj[i] + h * w.slope[j] * fj[i];
      }
    }
  }
  return x;
}

template <class Problem>
std::vector<double> CollocatedTrajectory<Problem>::Control(double t) const {
  const double tau = std::clamp(t / final_time(), 0.0, 1.0);
  double s = 0;
  const int segment = layout_.control_grid().SegmentOf(tau, &s);
  const std::array<double, 5> w = QuarticControlWeights(s);
  std::vector<double> u(layout_.num_controls(), 0.0);
  for (int j = 0; j < 5; ++j) {
    const double* uj = layout_.control(4 * segment + j);
    for (int i = 0; i < layout_.num_controls(); ++i) u[i] += w[j] * uj[i];
  }
  return u;
}

template <class Rates, class Control>
int PropagateOn(const Rates& rates, const Control& control, std::vector<double> x0,
                const std::vector<double>& times, const PropagationOptions& options,
                std::vector<std::vector<double>>* x) {
  namespace odeint = boost::numeric::odeint;
  using OdeState = std::vector<double>;
  if (times.size() < 2) throw std::invalid_argument("PropagateOn: needs two times");
  auto stepper =
      odeint::make_controlled(options.absolute_tolerance, options.relative_tolerance,
                              odeint::runge_kutta_fehlberg78<OdeState>());
  auto system = [&](const OdeState& state, OdeState& dxdt, double t) {
    const std::vector<double> u = control(t);
    dxdt.resize(state.size());
    rates(state.data(), u.data(), t, dxdt.data());
  };
  x->clear();
  auto observer = [x](const OdeState& state, double) { x->push_back(state); };
  // integrate_times lands a step on every output time, so the steps also end at every
  // coarse segment boundary, where the control quartic's derivative jumps.
  const double first_step = (times[1] - times[0]) / 4;
  return static_cast<int>(odeint::integrate_times(stepper, system, x0, times.begin(),
                                                  times.end(), first_step, observer));
}

template <class Problem>
void PropagateSegments(const Problem& problem, const CrossGridMap& map,
                       const CollocatedTrajectory<Problem>& trajectory,
                       const PropagationOptions& options, PropagationReport* report);

namespace internal {

inline double ScaledError(double propagated, double collocated, double scale) {
  const double error = propagated - collocated;
  return std::isfinite(error) ? std::abs(error) / scale : kUnbounded;
}

// The whole-horizon propagation's output times: points_per_segment intervals on each
// finest segment, ending exactly at T.
inline std::vector<double> PropagationTimes(const CrossGridMap& map, double T,
                                            const PropagationOptions& options) {
  const GroupGrid& fine = map.grid(map.num_groups() - 1);
  const int intervals = options.points_per_segment * fine.segments;
  std::vector<double> t;
  for (int j = 0; j <= intervals; ++j) {
    t.push_back(
        fine.uniform
            ? T * j / intervals
            : SegmentTime(
                  fine, T, std::min(j / options.points_per_segment, fine.segments - 1),
                  double(j % options.points_per_segment) / options.points_per_segment +
                      (j == intervals ? 1.0 : 0.0)));
  }
  t.back() = T;
  return t;
}

// The full state at t = 0 from each group's first node.
inline std::vector<double> InitialState(const ProblemSpec& spec,
                                        const VariableLayout& layout) {
  std::vector<double> x0(spec.num_states());
  for (int g = 0; g < layout.num_groups(); ++g) {
    std::copy(layout.state(g, 0), layout.state(g, 0) + layout.num_states(g),
              x0.begin() + spec.first_state_of_group(g));
  }
  return x0;
}

}  // namespace internal

template <class Problem>
PropagationReport Propagate(const Problem& problem, const CrossGridMap& map,
                            const VariableLayout& layout,
                            const PropagationOptions& options) {
  if (options.points_per_segment < 2 || options.points_per_segment % 2 != 0) {
    throw std::invalid_argument("points per segment must be even and at least 2");
  }
  const ProblemSpec& spec = problem.spec();
  const CollocatedTrajectory<Problem> trajectory(problem, map, layout);
  const double T = trajectory.final_time();
  PropagationReport report;
  report.options = options;
  report.t = internal::PropagationTimes(map, T, options);
  const std::vector<double> x0 = internal::InitialState(spec, layout);
  auto rates = [&problem](const double* x, const double* u, double t, double* f) {
    problem.Rates(x, u, t, f);
  };
  auto control = [&trajectory](double t) { return trajectory.Control(t); };
  report.steps = PropagateOn(rates, control, x0, report.t, options, &report.x);

  // Propagated minus collocated at every node of each group; lattice point m is output
  // point m * points_per_segment / 2.
  report.states.resize(spec.num_states());
  const int lattice_points = map.num_lattice_points();
  report.node_max_scaled.assign(lattice_points, 0.0);
  for (int m = 0; m < lattice_points; ++m)
    report.node_t.push_back(report.t[m * options.points_per_segment / 2]);
  for (int g = 0; g < layout.num_groups(); ++g) {
    const int first = spec.first_state_of_group(g);
    for (int n = 0; n < layout.grid(g).num_nodes(); ++n) {
      const int out = map.LatticeOfNode(g, n) * options.points_per_segment / 2;
      for (int i = 0; i < layout.num_states(g); ++i) {
        const int k = first + i;
        StateError& e = report.states[k];
        e.name = spec.state(k).name;
        const double error = report.x[out][k] - layout.state(g, n)[i];
        // A propagation that blew up (NaN, Inf) is the worst error, not a pass.
        const double scaled =
            std::isfinite(error) ? std::abs(error) / spec.state(k).scale : kUnbounded;
        if (std::abs(error) >= std::abs(e.max_si)) {
          e.max_si = error;
          e.max_scaled = scaled;
          e.t_of_max = report.t[out];
        }
        double& at_node = report.node_max_scaled[map.LatticeOfNode(g, n)];
        at_node = std::max(at_node, scaled);
        if (n == layout.grid(g).num_nodes() - 1) {
          e.touchdown_si = error;
          e.touchdown_scaled = scaled;
        }
        if (scaled > report.max_scaled || report.worst_state.empty()) {
          report.max_scaled = std::max(report.max_scaled, scaled);
          report.worst_state = e.name;
          report.worst_t = report.t[out];
        }
      }
    }
  }
  PropagateSegments(problem, map, trajectory, options, &report);
  return report;
}

template <class Problem>
PerturbationGrowthReport MeasurePerturbationGrowth(const Problem& problem,
                                                   const CrossGridMap& map,
                                                   const VariableLayout& layout,
                                                   const PropagationOptions& options) {
  const double relative = options.perturbation;
  if (!(relative > 0)) throw std::invalid_argument("perturbation must be positive");
  const ProblemSpec& spec = problem.spec();
  const CollocatedTrajectory<Problem> trajectory(problem, map, layout);
  PerturbationGrowthReport report;
  report.relative = relative;
  report.t = internal::PropagationTimes(map, trajectory.final_time(), options);
  report.growth.assign(report.t.size(), 0.0);
  const std::vector<double> x0 = internal::InitialState(spec, layout);
  auto rates = [&problem](const double* x, const double* u, double t, double* f) {
    problem.Rates(x, u, t, f);
  };
  auto control = [&trajectory](double t) { return trajectory.Control(t); };
  std::vector<std::vector<double>> nominal, moved;
  PropagateOn(rates, control, x0, report.t, options, &nominal);
  const int n = spec.num_states();
  for (int k = 0; k < n; ++k) {
    std::vector<double> start = x0;
    start[k] += relative * spec.state(k).scale;
    PropagateOn(rates, control, start, report.t, options, &moved);
    PerturbationGrowthReport::PerState s;
    s.perturbed = spec.state(k).name;
    for (size_t j = 0; j < report.t.size(); ++j) {
      double largest = 0;
      int responding = 0;
      for (int i = 0; i < n; ++i) {
        const double d =
            j < moved.size() && j < nominal.size()
                ? internal::ScaledError(moved[j][i], nominal[j][i], spec.state(i).scale) /
                      relative
                : kUnbounded;
        if (d > largest) {  // a blown-up run is kUnbounded: the largest
          largest = d;
          responding = i;
        }
      }
      if (j + 1 == report.t.size()) s.growth_at_end = largest;
      if (largest > s.max_growth || s.responding.empty()) {
        s.max_growth = std::max(s.max_growth, largest);
        s.responding = spec.state(responding).name;
      }
      report.growth[j] = std::max(report.growth[j], largest);
    }
    if (s.max_growth > report.max_growth || report.worst_perturbed.empty()) {
      report.max_growth = std::max(report.max_growth, s.max_growth);
      report.worst_perturbed = s.perturbed;
      report.worst_responding = s.responding;
    }
    report.states.push_back(s);
  }
  return report;
}

template <class Problem>
void PropagateSegments(const Problem& problem, const CrossGridMap& map,
                       const CollocatedTrajectory<Problem>& trajectory,
                       const PropagationOptions& options, PropagationReport* report) {
  const ProblemSpec& spec = problem.spec();
  auto rates = [&problem](const double* x, const double* u, double t, double* f) {
    problem.Rates(x, u, t, f);
  };
  auto control = [&trajectory](double t) { return trajectory.Control(t); };
  const GroupGrid& fine = map.grid(map.num_groups() - 1);
  const int fine_segments = fine.segments;
  const double h = trajectory.final_time() / fine_segments;
  std::vector<std::vector<double>> x;
  for (int j = 0; j < fine_segments; ++j) {
    const double T = trajectory.final_time();
    const double t0 = fine.uniform ? j * h : T * fine.node_tau[2 * j];
    const double t1 = j + 1 == fine_segments ? T
                      : fine.uniform         ? t0 + h
                                             : T * fine.node_tau[2 * j + 2];
    PropagateOn(rates, control, trajectory.State(t0), {t0, t0 + 0.5 * (t1 - t0), t1},
                options, &x);
    const std::vector<double> collocated = trajectory.State(t1);
    for (int k = 0; k < spec.num_states(); ++k) {
      const double error = x.back()[k] - collocated[k];
      const double scaled =
          std::isfinite(error) ? std::abs(error) / spec.state(k).scale : kUnbounded;
      if (scaled > report->segment_max_scaled || report->segment_worst_state.empty()) {
        report->segment_max_scaled = std::max(report->segment_max_scaled, scaled);
        report->segment_worst_state = spec.state(k).name;
        report->segment_worst = j;
      }
    }
  }
}

// Scaled |propagated - collocated|; a propagation that blew up (NaN, Inf) is the worst
// error, not a pass.
// Where the local error estimate compares one segment [t0, t1]: `points` equal steps,
// its end included, and every segment boundary of any grid strictly inside it, where an
// interpolant's higher derivatives jump, so the integrator steps onto it. (Nested grids
// have none inside; this does not rely on nesting.)
inline std::vector<double> LocalErrorTimes(const CrossGridMap& map, double T, double t0,
                                           double t1, int points) {
  std::vector<double> times;
  for (int k = 0; k <= points; ++k) times.push_back(t0 + (t1 - t0) * k / points);
  times.back() = t1;
  const double gap = 1e-9 * (t1 - t0);
  for (int g = 0; g < map.num_groups(); ++g) {
    const std::vector<double>& node_tau = map.grid(g).node_tau;
    for (size_t n = 0; n < node_tau.size(); n += 2) {
      const double t = node_tau[n] * T;
      if (t > t0 + gap && t < t1 - gap) times.push_back(t);
    }
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end(),
                          [gap](double a, double b) { return b - a < gap; }),
              times.end());
  return times;
}

// Largest scaled difference of group g's states between an integration (x[k] at
// times[k], group g's states at offset `offset`) and the collocated interpolants, over
// every time after the first.
template <class Problem>
void CompareGroup(const ProblemSpec& spec,
                  const CollocatedTrajectory<Problem>& trajectory, int first, int size,
                  int offset, const std::vector<double>& times,
                  const std::vector<std::vector<double>>& x, double* max_scaled,
                  std::string* worst_state, double* t_of_max) {
  for (size_t m = 1; m < times.size(); ++m) {
    const std::vector<double> collocated = trajectory.State(times[m]);
    for (int i = 0; i < size; ++i) {
      const NamedQuantity& q = spec.state(first + i);
      const double scaled =
          internal::ScaledError(x[m][offset + i], collocated[first + i], q.scale);
      if (scaled > *max_scaled || worst_state->empty()) {
        *max_scaled = std::max(*max_scaled, scaled);
        *worst_state = q.name;
        if (t_of_max != nullptr) *t_of_max = times[m];
      }
    }
  }
}

template <class Problem>
LocalErrorReport EstimateLocalError(const Problem& problem, const CrossGridMap& map,
                                    const VariableLayout& layout,
                                    const PropagationOptions& options) {
  if (options.local_error_points < 1) {
    throw std::invalid_argument("local error estimate: needs at least one point");
  }
  const ProblemSpec& spec = problem.spec();
  const int num_states = spec.num_states();
  const CollocatedTrajectory<Problem> trajectory(problem, map, layout);
  const double T = trajectory.final_time();
  auto control = [&trajectory](double t) { return trajectory.Control(t); };
  auto full_rates = [&problem](const double* x, const double* u, double t, double* f) {
    problem.Rates(x, u, t, f);
  };
  LocalErrorReport report;
  report.points_per_segment = options.local_error_points;
  std::vector<std::vector<double>> x;
  for (int g = 0; g < map.num_groups(); ++g) {
    const GroupGrid& grid = map.grid(g);
    const int first = spec.first_state_of_group(g);
    const int size = static_cast<int>(spec.groups[g].states.size());
    // The estimate integrates group g's states alone; the other groups' states come
    // from their own interpolants, so their discretization errors stay out of it.
    auto isolated_rates = [&](const double* xg, const double* u, double t, double* fg) {
      std::vector<double> full = trajectory.State(t), f(num_states);
      std::copy(xg, xg + size, full.begin() + first);
      problem.Rates(full.data(), u, t, f.data());
      std::copy(f.begin() + first, f.begin() + first + size, fg);
    };
    GroupLocalError group;
    group.name = grid.name;
    for (int i = 0; 2 * i + 2 < static_cast<int>(grid.node_tau.size()); ++i) {
      SegmentLocalError e;
      e.t_start = grid.node_tau[2 * i] * T;
      e.t_end = grid.node_tau[2 * i + 2] * T;
      const std::vector<double> times =
          LocalErrorTimes(map, T, e.t_start, e.t_end, options.local_error_points);
      const std::vector<double> start = trajectory.State(e.t_start);
      try {
        PropagateOn(
            isolated_rates, control,
            std::vector<double>(start.begin() + first, start.begin() + first + size),
            times, options, &x);
        CompareGroup(spec, trajectory, first, size, 0, times, x, &e.max_scaled,
                     &e.worst_state, &e.t_of_max);
      } catch (const std::exception& error) {
        // The integrator gave up inside this segment: the worst estimate, with why.
        e.max_scaled = kUnbounded;
        e.worst_state = std::string("integration failed: ") + error.what();
        e.t_of_max = e.t_start;
      }
      try {
        PropagateOn(full_rates, control, start, times, options, &x);
        CompareGroup(spec, trajectory, first, size, first, times, x,
                     &e.full_state_max_scaled, &e.full_state_worst_state, nullptr);
      } catch (const std::exception& error) {
        e.full_state_max_scaled = kUnbounded;
        e.full_state_worst_state = std::string("integration failed: ") + error.what();
      }
      group.segments.push_back(e);
    }
    std::vector<double> estimates;
    for (size_t i = 0; i < group.segments.size(); ++i) {
      const SegmentLocalError& e = group.segments[i];
      estimates.push_back(e.max_scaled);
      if (e.max_scaled > group.max_scaled || i == 0) {
        group.max_scaled = e.max_scaled;
        group.worst_segment = static_cast<int>(i);
      }
      group.full_state_max_scaled =
          std::max(group.full_state_max_scaled, e.full_state_max_scaled);
    }
    if (estimates.empty())
      throw std::invalid_argument("group " + grid.name + ": no segments");
    std::sort(estimates.begin(), estimates.end());
    const size_t n = estimates.size();
    group.median_scaled =
        n % 2 == 1 ? estimates[n / 2] : 0.5 * (estimates[n / 2 - 1] + estimates[n / 2]);
    if (group.max_scaled > report.max_scaled || g == 0) {
      report.max_scaled = group.max_scaled;
      report.worst_group = g;
      report.worst_segment = group.worst_segment;
      report.worst_state = group.segments[group.worst_segment].worst_state;
    }
    report.full_state_max_scaled =
        std::max(report.full_state_max_scaled, group.full_state_max_scaled);
    report.groups.push_back(std::move(group));
  }
  return report;
}

template <class Problem>
StiffnessReport EstimateStiffness(const Problem& problem, const CrossGridMap& map,
                                  const VariableLayout& layout) {
  const CollocatedTrajectory<Problem> trajectory(problem, map, layout);
  return EstimateStiffness(problem, map, trajectory, trajectory.final_time());
}

// Calls visit(t, segment, x, u) at the dense check points: points_per_segment equal
// steps across each finest segment, from t = 0 to T, each time once.
template <class Problem, class Visit>
void ForEachDensePoint(const CollocatedTrajectory<Problem>& trajectory,
                       const CrossGridMap& map, int points_per_segment, Visit visit) {
  const double T = trajectory.final_time();
  const GroupGrid& fine = map.grid(map.num_groups() - 1);
  for (int segment = 0; segment < fine.segments; ++segment) {
    for (int k = segment == 0 ? 0 : 1; k <= points_per_segment; ++k) {
      const double t =
          internal::SegmentTime(fine, T, segment, double(k) / points_per_segment);
      visit(t, segment, trajectory.State(t), trajectory.Control(t));
    }
  }
}

template <class Problem>
DensePathReport CheckDensePath(const Problem& problem, const CrossGridMap& map,
                               const VariableLayout& layout, int points_per_segment) {
  const ProblemSpec& spec = problem.spec();
  const CollocatedTrajectory<Problem> trajectory(problem, map, layout);
  const int num_path = static_cast<int>(spec.path_constraints.size());
  DensePathReport report;
  report.points_per_segment = points_per_segment;
  report.per_constraint.resize(num_path);
  for (int c = 0; c < num_path; ++c) {
    report.per_constraint[c].constraint = spec.path_constraints[c].name;
  }
  std::vector<double> g(num_path);
  ForEachDensePoint(trajectory, map, points_per_segment,
                    [&](double t, int segment, const std::vector<double>& x,
                        const std::vector<double>& u) {
                      problem.PathConstraints(x.data(), u.data(), t, g.data());
                      ++report.points;
                      for (int c = 0; c < num_path; ++c) {
                        const NamedQuantity& q = spec.path_constraints[c];
                        const double violation =
                            std::isfinite(g[c]) ? std::max({q.bounds.lower - g[c],
                                                            g[c] - q.bounds.upper, 0.0})
                                                : kUnbounded;
                        PathPointViolation& worst = report.per_constraint[c];
                        if (violation > worst.violation || (report.points == 1)) {
                          worst = {q.name, violation, violation / q.scale, t, segment};
                        }
                      }
                    });
  for (const PathPointViolation& v : report.per_constraint) {
    if (v.scaled >= report.worst.scaled) report.worst = v;
  }
  return report;
}

// Whether Problem provides ModelValidityQuantities (problem_spec.h).
template <class Problem, class = void>
struct HasModelValidityQuantities : std::false_type {};
template <class Problem>
struct HasModelValidityQuantities<
    Problem, std::void_t<decltype(std::declval<const Problem&>().ModelValidityQuantities(
                 std::declval<const double*>(), std::declval<const double*>(),
                 std::declval<const double&>(), std::declval<double*>()))>>
    : std::true_type {};

template <class Problem>
ModelRangeReport CheckModelRange(const Problem& problem, const CrossGridMap& map,
                                 const VariableLayout& layout, int points_per_segment) {
  const std::vector<ValidityRange>& ranges = problem.spec().model_validity;
  ModelRangeReport report;
  for (const ValidityRange& r : ranges)
    report.per_quantity.push_back({r.name, r.source, r.range});
  if (ranges.empty()) return report;
  if constexpr (!HasModelValidityQuantities<Problem>::value) {
    throw std::logic_error(problem.spec().name +
                           " declares model validity ranges but has no "
                           "ModelValidityQuantities");
  } else {
    const CollocatedTrajectory<Problem> trajectory(problem, map, layout);
    std::vector<double> v(ranges.size());
    ForEachDensePoint(trajectory, map, points_per_segment,
                      [&](double t, int segment, const std::vector<double>& x,
                          const std::vector<double>& u) {
                        problem.ModelValidityQuantities(x.data(), u.data(), t, v.data());
                        ++report.points;
                        for (size_t q = 0; q < ranges.size(); ++q) {
                          RangeExcursion& e = report.per_quantity[q];
                          e.min = std::min(e.min, v[q]);
                          e.max = std::max(e.max, v[q]);
                          // A quantity that cannot be evaluated is outside every range.
                          const double excursion =
                              std::isfinite(v[q])
                                  ? std::max({ranges[q].range.lower - v[q],
                                              v[q] - ranges[q].range.upper, 0.0})
                                  : kUnbounded;
                          if (excursion > e.excursion || report.points == 1) {
                            e.excursion = excursion;
                            e.value = v[q];
                            e.t = t;
                            e.segment = segment;
                          }
                        }
                      });
    for (const RangeExcursion& e : report.per_quantity)
      report.max_excursion = std::max(report.max_excursion, e.excursion);
  }
  return report;
}

template <class Problem>
VerifyReport Verify(const Problem& problem, const CrossGridMap& map,
                    VariableLayout* layout, const VerifyTolerances& tolerances,
                    const PropagationOptions& options) {
  VerifyReport report;
  report.tolerances = tolerances;
  {
    const Transcription t = BuildTranscription(problem, map, layout, {});
    report.feasibility = CheckFeasibility(t);
    report.residuals = WorstResiduals(t);
  }
  report.propagation = Propagate(problem, map, *layout, options);
  report.dense_path = CheckDensePath(problem, map, *layout, options.points_per_segment);
  report.local_error = EstimateLocalError(problem, map, *layout, options);
  report.model_range = CheckModelRange(problem, map, *layout, options.points_per_segment);
  report.variation = TotalVariations(problem.spec(), *layout);
  report.stiffness = EstimateStiffness(problem, map, *layout);
  report.perturbation_growth = MeasurePerturbationGrowth(problem, map, *layout, options);
  return report;
}

}  // namespace ttc

#endif  // TTC_SRC_CHECK_VERIFY_IMPL_H_
