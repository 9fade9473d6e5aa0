#include "src/check/stiffness.h"

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace ttc {

std::string DescribeMode(const Mode& mode, const std::vector<std::string>& states,
                         double share, int count) {
  std::vector<int> order(mode.participation.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&mode](int a, int b) {
    return mode.participation[a] > mode.participation[b];
  });
  std::string s;
  for (int k = 0; k < std::min<int>(count, order.size()); ++k) {
    const double p = mode.participation[order[k]];
    if (p < share) break;
    char part[64];
    std::snprintf(part, sizeof part, "%s%s %.2f", s.empty() ? "" : " ",
                  states[order[k]].c_str(), p);
    s += part;
  }
  return s;
}

std::vector<Mode> ModesOf(const Eigen::MatrixXd& jacobian,
                          const std::vector<double>& scales) {
  const int n = static_cast<int>(jacobian.rows());
  if (jacobian.cols() != n || static_cast<int>(scales.size()) != n)
    throw std::invalid_argument("ModesOf: a square block and one scale per state");
  std::vector<Mode> modes;
  for (int i = 0; i < n; ++i) {
    if (!jacobian.row(i).allFinite())
      throw std::invalid_argument("ModesOf: the Jacobian is not finite");
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> solver(jacobian, true);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("ModesOf: the eigenvalue iteration did not converge");
  for (int m = 0; m < n; ++m) {
    Mode mode;
    mode.lambda = solver.eigenvalues()[m];
    // In scaled coordinates x_i / s_i the eigenvector is v_i / s_i.
    double largest = 0;
    for (int i = 0; i < n; ++i) {
      mode.participation.push_back(std::abs(solver.eigenvectors()(i, m)) / scales[i]);
      largest = std::max(largest, mode.participation.back());
    }
    if (largest > 0) {
      for (double& p : mode.participation) p /= largest;
    }
    modes.push_back(std::move(mode));
  }
  std::stable_sort(modes.begin(), modes.end(), [](const Mode& a, const Mode& b) {
    return std::abs(a.lambda) > std::abs(b.lambda);
  });
  return modes;
}

void SummarizeSegments(GroupStiffness* group) {
  const int nodes = static_cast<int>(group->nodes.size());
  if (nodes < 3 || nodes % 2 != 1)
    throw std::invalid_argument("SummarizeSegments: 2 n + 1 nodes per group");
  group->segments.clear();
  for (int i = 0; 2 * i + 2 < nodes; ++i) {
    SegmentStiffness s;
    s.t_start = group->nodes[2 * i].t;
    s.t_end = group->nodes[2 * i + 2].t;
    const double h = s.t_end - s.t_start;
    s.max_real_lambda = -kUnbounded;
    for (int k = 2 * i; k <= 2 * i + 2; ++k) {
      const NodeStiffness& node = group->nodes[k];
      if (node.modes.empty()) continue;
      if (node.max_abs > s.max_abs_lambda || k == 2 * i) {
        s.max_abs_lambda = node.max_abs;
        s.lambda_of_max_abs = node.modes.front().lambda;
        s.t_of_max_abs = node.t;
        s.mode_of_max_abs = DescribeMode(node.modes.front(), group->states);
      }
      if (node.max_real > s.max_real_lambda) {
        const Mode& mode = node.modes[node.largest_real_mode];
        s.max_real_lambda = node.max_real;
        s.lambda_of_max_real = mode.lambda;
        s.t_of_max_real = node.t;
        s.mode_of_max_real = DescribeMode(mode, group->states);
      }
    }
    s.max_abs_lambda_h = s.max_abs_lambda * h;
    s.max_real_lambda_h = s.max_real_lambda * h;
    group->segments.push_back(s);
  }
  group->max_abs_lambda_h = 0;
  group->max_real_lambda_h = -kUnbounded;
  for (size_t i = 0; i < group->segments.size(); ++i) {
    const SegmentStiffness& s = group->segments[i];
    if (s.max_abs_lambda_h > group->max_abs_lambda_h || i == 0) {
      group->max_abs_lambda_h = s.max_abs_lambda_h;
      group->worst_abs_segment = static_cast<int>(i);
    }
    if (s.max_real_lambda_h > group->max_real_lambda_h) {
      group->max_real_lambda_h = s.max_real_lambda_h;
      group->worst_real_segment = static_cast<int>(i);
    }
  }
}

nlohmann::json ToJson(const StiffnessReport& report) {
  using nlohmann::json;
  auto complex = [](std::complex<double> z) { return json::array({z.real(), z.imag()}); };
  json groups = json::array();
  for (const GroupStiffness& g : report.groups) {
    json segments = json::array();
    for (const SegmentStiffness& s : g.segments) {
      segments.push_back({{"t_start", s.t_start},
                          {"t_end", s.t_end},
                          {"max_abs_lambda", s.max_abs_lambda},
                          {"max_abs_lambda_h", s.max_abs_lambda_h},
                          {"lambda_of_max_abs", complex(s.lambda_of_max_abs)},
                          {"t_of_max_abs", s.t_of_max_abs},
                          {"mode_of_max_abs", s.mode_of_max_abs},
                          {"max_real_lambda", s.max_real_lambda},
                          {"max_real_lambda_h", s.max_real_lambda_h},
                          {"lambda_of_max_real", complex(s.lambda_of_max_real)},
                          {"t_of_max_real", s.t_of_max_real},
                          {"mode_of_max_real", s.mode_of_max_real}});
    }
    json nodes = json::array();
    for (const NodeStiffness& n : g.nodes) {
      json lambdas = json::array(), modes = json::array();
      for (const Mode& m : n.modes) {
        lambdas.push_back(complex(m.lambda));
        modes.push_back(DescribeMode(m, g.states, 0.1, 7));
      }
      nodes.push_back({{"t", n.t}, {"lambda", lambdas}, {"modes", modes}});
    }
    groups.push_back({{"group", g.name},
                      {"max_abs_lambda_h", g.max_abs_lambda_h},
                      {"worst_abs_segment", g.worst_abs_segment},
                      {"max_real_lambda_h", g.max_real_lambda_h},
                      {"worst_real_segment", g.worst_real_segment},
                      {"segments", segments},
                      {"nodes", nodes}});
  }
  return {
      {"what",
       "eigenvalues lambda (1/s, [re, im]) of each group's block of df/dx (its "
       "states' rates w.r.t. its states; controls and the other groups held) at "
       "every node; per segment the largest |lambda| h and Re(lambda) h over its "
       "three nodes; mode: the states of the scaled eigenvector (components at least a "
       "quarter of the largest; at the nodes a tenth)"},
      {"groups", groups}};
}

std::string Describe(const StiffnessReport& report) {
  std::string s =
      "stiffness (eigenvalues of each group's block of df/dx at its nodes; h the "
      "segment):\n";
  for (const GroupStiffness& g : report.groups) {
    if (g.segments.empty()) continue;
    const SegmentStiffness& a = g.segments[g.worst_abs_segment];
    const SegmentStiffness& r = g.segments[g.worst_real_segment];
    char line[400];
    std::snprintf(line, sizeof line,
                  "  %-12s max |lambda| h %.3g (segment %d [%.3f, %.3f] s, lambda "
                  "%.3g%+.3gi at t = %.3f s: %s)\n"
                  "  %-12s max Re(lambda) h %.3g (segment %d [%.3f, %.3f] s, lambda "
                  "%.3g%+.3gi at t = %.3f s: %s)\n",
                  g.name.c_str(), a.max_abs_lambda_h, g.worst_abs_segment, a.t_start,
                  a.t_end, a.lambda_of_max_abs.real(), a.lambda_of_max_abs.imag(),
                  a.t_of_max_abs, a.mode_of_max_abs.c_str(), "", r.max_real_lambda_h,
                  g.worst_real_segment, r.t_start, r.t_end, r.lambda_of_max_real.real(),
                  r.lambda_of_max_real.imag(), r.t_of_max_real,
                  r.mode_of_max_real.c_str());
    s += line;
  }
  return s;
}

}  // namespace ttc
