// How stiff each group's dynamics are along a collocated trajectory (docs/stiffness.md):
// at every node of every group, the eigenvalues lambda of the group's block of the
// state Jacobian df/dx (the group's rates with respect to the group's own states, the
// controls and the other groups' states held at the trajectory's values), by Ceres'
// Jets through the problem's own templated Rates and Eigen's EigenSolver. Per segment
// of each group: the largest |lambda| h and the largest Re(lambda) h over its three
// nodes, h the segment's length. |lambda| h says how many of the mode's time constants
// (or radians of its oscillation) one segment spans; Re(lambda) h > 0 is a mode that
// grows by e^(Re(lambda) h) across the segment.
#ifndef TTC_SRC_CHECK_STIFFNESS_H_
#define TTC_SRC_CHECK_STIFFNESS_H_

#include <ceres/jet.h>

#include <Eigen/Dense>
#include <algorithm>
#include <complex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "src/transcription/cross_grid_map.h"
#include "src/transcription/problem_spec.h"

namespace ttc {

// One eigenvalue of a group's Jacobian block and its eigenvector in scaled coordinates
// (component i divided by state i's scale, the largest component 1 in modulus).
struct Mode {
  std::complex<double> lambda;        // 1/s
  std::vector<double> participation;  // |scaled eigenvector component|, group order
};

struct NodeStiffness {
  double t = 0;
  std::vector<Mode> modes;    // every eigenvalue of the block, largest |lambda| first
  double max_abs = 0;         // largest |lambda|, 1/s
  double max_real = 0;        // largest Re(lambda), 1/s (may be negative)
  int largest_real_mode = 0;  // index into modes of the largest Re(lambda)
};

struct SegmentStiffness {
  double t_start = 0, t_end = 0;  // h = t_end - t_start
  // Over the segment's three nodes.
  double max_abs_lambda = 0, max_abs_lambda_h = 0;
  std::complex<double> lambda_of_max_abs;
  double t_of_max_abs = 0;
  std::string
      mode_of_max_abs;  // the states its eigenvector lives on, e.g. "wx 1.00 e1 0.40"
  double max_real_lambda = 0, max_real_lambda_h = 0;
  std::complex<double> lambda_of_max_real;
  double t_of_max_real = 0;
  std::string mode_of_max_real;
};

struct GroupStiffness {
  std::string name;
  std::vector<std::string> states;
  std::vector<NodeStiffness> nodes;        // every node of the group, in time order
  std::vector<SegmentStiffness> segments;  // in time order
  double max_abs_lambda_h = 0, max_real_lambda_h = 0;
  int worst_abs_segment = 0, worst_real_segment = 0;
};

struct StiffnessReport {
  std::vector<GroupStiffness> groups;  // coarse to fine
};

// The states whose scaled eigenvector components are at least `share` of the largest,
// largest first, at most `count` of them: "wx 1.00 wz 0.62".
std::string DescribeMode(const Mode& mode, const std::vector<std::string>& states,
                         double share = 0.25, int count = 4);
// A block's eigenvalues and scaled eigenvectors (J in SI units, `scales` the states').
std::vector<Mode> ModesOf(const Eigen::MatrixXd& jacobian,
                          const std::vector<double>& scales);
// Fills a group's segments and maxima from its nodes (node 2i, 2i+1, 2i+2 in segment i).
void SummarizeSegments(GroupStiffness* group);

nlohmann::json ToJson(const StiffnessReport& report);
// Each group's largest |lambda| h and Re(lambda) h, where, and which states.
std::string Describe(const StiffnessReport& report);

// d f_group / d x_group at (x, u, t): rows and columns the group's `size` states from
// `first` in the full state; the other states, the controls and t held.
template <class Problem>
Eigen::MatrixXd GroupJacobian(const Problem& problem, const std::vector<double>& x,
                              const std::vector<double>& u, double t, int first,
                              int size) {
  constexpr int kWidth = 8;  // columns per pass of the problem's Rates
  using J = ceres::Jet<double, kWidth>;
  const int n = static_cast<int>(x.size());
  Eigen::MatrixXd jacobian(size, size);
  std::vector<J> xj(n), uj(u.size()), f(n);
  for (size_t k = 0; k < u.size(); ++k) uj[k] = J(u[k]);
  const J tj(t);
  for (int c0 = 0; c0 < size; c0 += kWidth) {
    for (int k = 0; k < n; ++k) xj[k] = J(x[k]);
    for (int c = c0; c < std::min(size, c0 + kWidth); ++c) xj[first + c].v[c - c0] = 1.0;
    problem.Rates(xj.data(), uj.data(), tj, f.data());
    for (int i = 0; i < size; ++i) {
      for (int c = c0; c < std::min(size, c0 + kWidth); ++c)
        jacobian(i, c) = f[first + i].v[c - c0];
    }
  }
  return jacobian;
}

// The report along `trajectory` (anything with State(t) and Control(t) giving the full
// state and the controls, e.g. CollocatedTrajectory of verify.h) at every node of every
// group of `map`, T the final time.
template <class Problem, class Trajectory>
StiffnessReport EstimateStiffness(const Problem& problem, const CrossGridMap& map,
                                  const Trajectory& trajectory, double T) {
  const ProblemSpec& spec = problem.spec();
  StiffnessReport report;
  for (int g = 0; g < map.num_groups(); ++g) {
    const int first = spec.first_state_of_group(g);
    const int size = static_cast<int>(spec.groups[g].states.size());
    GroupStiffness group;
    group.name = spec.groups[g].name;
    std::vector<double> scales;
    for (const NamedQuantity& q : spec.groups[g].states) {
      group.states.push_back(q.name);
      scales.push_back(q.scale);
    }
    for (double tau : map.grid(g).node_tau) {
      const double t = tau * T;
      NodeStiffness node;
      node.t = t;
      node.modes = ModesOf(GroupJacobian(problem, trajectory.State(t),
                                         trajectory.Control(t), t, first, size),
                           scales);
      node.max_real = -kUnbounded;
      for (size_t m = 0; m < node.modes.size(); ++m) {
        node.max_abs = std::max(node.max_abs, std::abs(node.modes[m].lambda));
        if (node.modes[m].lambda.real() > node.max_real) {
          node.max_real = node.modes[m].lambda.real();
          node.largest_real_mode = static_cast<int>(m);
        }
      }
      group.nodes.push_back(std::move(node));
    }
    SummarizeSegments(&group);
    report.groups.push_back(std::move(group));
  }
  return report;
}

}  // namespace ttc

#endif  // TTC_SRC_CHECK_STIFFNESS_H_
