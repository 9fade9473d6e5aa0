// What a trajectory problem declares, apart from its templated functions: state groups,
// controls, bounds, boundary conditions, constraint bounds and the characteristic scales
// that make residuals of order one. Plain data; a problem type P provides
//   const ProblemSpec& spec() const;
//   template <typename T> void Rates(const T* x, const T* u, const T& t, T* xdot) const;
//   template <typename T> void PathConstraints(const T* x, const T* u, const T& t, T* g)
//   const; template <typename T> void TerminalConstraints(const T* x_final, T* g) const;
// with x the full state (all groups, in group order) and u the controls. A problem that
// declares model_validity ranges also provides
//   template <typename T> void ModelValidityQuantities(const T* x, const T* u, const T&
//   t, T* v) const;
// with v in the order of model_validity. A problem whose Rates and PathConstraints do not
// depend on t may say so with
//   static constexpr bool kTimeInvariant = true;
// (IsTimeInvariant below): their local derivatives are then taken over (x, u) only.
#ifndef TTC_SRC_TRANSCRIPTION_PROBLEM_SPEC_H_
#define TTC_SRC_TRANSCRIPTION_PROBLEM_SPEC_H_

#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace ttc {

constexpr double kUnbounded = std::numeric_limits<double>::infinity();

struct ScalarBounds {
  double lower = -kUnbounded;
  double upper = kUnbounded;
};

struct NamedQuantity {
  std::string name;
  ScalarBounds bounds;
  double scale = 1.0;  // characteristic size: residuals are divided by it
};

struct StateGroupDecl {
  std::string name;
  std::vector<NamedQuantity> states;
};

// A range the problem's model is valid in, e.g. the span of the data an aerodynamic fit
// came from (outside it the model extrapolates, and a solution there depends on how).
// Not a constraint of the transcription: a problem that must stay inside imposes a path
// constraint as well; `ttc verify` evaluates every range at its dense check points and
// fails on any excursion (src/check/verify.h).
struct ValidityRange {
  std::string name;  // with its unit, as the problem evaluates it: "beta_deg"
  ScalarBounds range;
  std::string source;  // where the range comes from
};

// A state component fixed at an end of the trajectory (a boundary condition).
struct FixedState {
  int state;  // index into the full state vector
  double value;
};

struct ProblemSpec {
  std::string name;
  std::vector<StateGroupDecl> groups;  // coarse to fine
  std::vector<NamedQuantity> controls;
  std::vector<NamedQuantity> path_constraints;      // lower <= g(x, u, t) <= upper
  std::vector<NamedQuantity> terminal_constraints;  // lower <= g(x(T)) <= upper
  // How many of path_constraints (the first ones) the problem's reference counts in its
  // size table (CountPaperSize, model.md section 6); those after them were added here.
  // -1: all of them.
  int paper_path_constraints = -1;
  std::vector<ValidityRange> model_validity;  // see ModelValidityQuantities above
  std::vector<FixedState> initial_conditions;
  std::vector<FixedState> final_conditions;
  NamedQuantity final_time{"T", {1.0, kUnbounded}, 1.0};
  // Index of the state whose final value is minimized (-1: a feasibility problem).
  int objective_state = -1;
  // Scale of the homotopy's bound residual on it: small, so that a violated bound
  // outweighs the rest of the least-squares cost.
  double objective_bound_scale = 1.0;

  int num_states() const {
    int n = 0;
    for (const StateGroupDecl& g : groups) n += static_cast<int>(g.states.size());
    return n;
  }
  int first_state_of_group(int group) const {
    int n = 0;
    for (int g = 0; g < group; ++g) n += static_cast<int>(groups[g].states.size());
    return n;
  }
  const NamedQuantity& state(int index) const {
    for (const StateGroupDecl& g : groups) {
      if (index < static_cast<int>(g.states.size())) return g.states[index];
      index -= static_cast<int>(g.states.size());
    }
    static const NamedQuantity kNone;
    return kNone;
  }
};

// Whether Problem declares kTimeInvariant true: its Rates and PathConstraints ignore t.
// Absent means false (t is differentiated like every other input).
template <class Problem, class = void>
struct IsTimeInvariant : std::false_type {};
template <class Problem>
struct IsTimeInvariant<Problem, std::void_t<decltype(Problem::kTimeInvariant)>>
    : std::bool_constant<Problem::kTimeInvariant> {};

// How many of the local functions' inputs (x, u, t) are differentiated: all but t for a
// time-invariant problem.
template <class Problem>
constexpr int DifferentiatedLocalInputs(int num_states, int num_controls) {
  return num_states + num_controls + (IsTimeInvariant<Problem>::value ? 0 : 1);
}

// A problem's functions under another spec declaring the same states, controls and
// constraints in the same order: for variants that change declarations only (states
// regrouped, boundary conditions freed).
template <class Problem>
class WithSpec {
 public:
  static constexpr bool kTimeInvariant = IsTimeInvariant<Problem>::value;
  WithSpec(const Problem& problem, ProblemSpec spec)
      : problem_(problem), spec_(std::move(spec)) {}
  const ProblemSpec& spec() const { return spec_; }
  template <typename T>
  void Rates(const T* x, const T* u, const T& t, T* xdot) const {
    problem_.Rates(x, u, t, xdot);
  }
  template <typename T>
  void PathConstraints(const T* x, const T* u, const T& t, T* g) const {
    problem_.PathConstraints(x, u, t, g);
  }
  template <typename T>
  void TerminalConstraints(const T* x, T* g) const {
    problem_.TerminalConstraints(x, g);
  }

 private:
  const Problem& problem_;
  ProblemSpec spec_;
};

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_PROBLEM_SPEC_H_
