// `ttc plot SOLUTION.json --out DIR`: the quantities of the paper's Figs. 6-24 as PNGs
// (gnuplot), node values marked over the transcription's interpolants, the trajectory
// `verify` propagates overlaid; spy plots of the Jacobian sparsity of the standard 48
// and two-timescale 12/48 schemes side by side; a summary montage and index.html.
// Exit 0 when written, 2 on bad input (nothing written), 1 when gnuplot fails.
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>

#include "problems/hl20/attitude.h"
#include "problems/hl20/dynamics.h"
#include "problems/hl20/hl20_guess.h"
#include "src/check/jacobian_structure.h"
#include "src/check/multipliers.h"
#include "src/check/verify.h"
#include "src/cli/commands.h"
#include "src/cli/hl20_solution.h"
#include "src/plot/batch_plot.h"
#include "src/plot/plot.h"
#include "src/transcription/scheme.h"

namespace ttc::cli {
namespace {

using hl20::Hl20Problem;

struct PlotOptions {
  std::string solution_file;
  std::string problem_file;
  std::string out_dir;
  bool propagation = true;
};

// A trajectory sampled at some times: full state and controls at each.
struct Samples {
  std::vector<double> t;
  std::vector<std::vector<double>> x, u;
};

// A plotted quantity: its legend name and its value (display units) from (x, u).
struct Quantity {
  std::string name;
  std::function<double(const std::vector<double>& x, const std::vector<double>& u)> value;
};

Quantity StateQuantity(const std::string& name, int index, double factor) {
  return {name,
          [index, factor](const auto& x, const auto&) { return x[index] * factor; }};
}
Quantity ControlQuantity(const std::string& name, int index) {
  return {name, [index](const auto&, const auto& u) { return u[index] * kDegPerRad; }};
}
Quantity AngleQuantity(const std::string& name,
                       double hl20::AerodynamicAngles<double>::*angle) {
  return {name, [angle](const auto& x, const auto&) {
            const auto a = hl20::AnglesFromStates(x[hl20::kGamma], x[hl20::kPsi],
                                                  x.data() + hl20::kE1);
            return a.*angle * kDegPerRad;
          }};
}
Quantity QuaternionNorm() {
  return {"|e|", [](const auto& x, const auto&) {
            double n = 0;
            for (int k = hl20::kE1; k <= hl20::kE4; ++k) n += x[k] * x[k];
            return std::sqrt(n);
          }};
}

// Where a figure's marked points come from.
enum class Marks { kTranslationalNodes, kRotationalNodes, kControlPoints };

struct FigureSpec {
  std::string stem, title, y_label;
  std::vector<Quantity> quantities;
  Marks marks;
  bool propagated = true;  // controls are the input, not propagated
  // Latitude versus longitude: x from the first quantity, y from the second.
  bool versus = false;
  std::string x_label = "time [s]";
};

std::vector<FigureSpec> PaperFigures() {
  const double deg = kDegPerRad;
  using A = hl20::AerodynamicAngles<double>;
  const auto T = Marks::kTranslationalNodes, R = Marks::kRotationalNodes,
             C = Marks::kControlPoints;
  return {
      {"fig06_altitude",
       "Fig. 6: altitude",
       "altitude h [m]",
       {StateQuantity("h", hl20::kH, 1.0)},
       T},
      {"fig07_latitude",
       "Fig. 7: latitude",
       "latitude phi [deg]",
       {StateQuantity("phi", hl20::kPhi, deg)},
       T},
      {"fig08_longitude",
       "Fig. 8: longitude",
       "longitude lambda [deg]",
       {StateQuantity("lambda", hl20::kLambda, deg)},
       T},
      {"fig09_velocity",
       "Fig. 9: velocity",
       "velocity V [m/s]",
       {StateQuantity("V", hl20::kV, 1.0)},
       T},
      {"fig10_flight_path_angle",
       "Fig. 10: flight-path angle",
       "gamma [deg]",
       {StateQuantity("gamma", hl20::kGamma, deg)},
       T},
      {"fig11_azimuth",
       "Fig. 11: azimuth",
       "azimuth psi [deg]",
       {StateQuantity("psi", hl20::kPsi, deg)},
       T},
      {"fig12_latitude_vs_longitude",
       "Fig. 12: latitude vs longitude",
       "latitude [deg]",
       {StateQuantity("lambda", hl20::kLambda, deg),
        StateQuantity("phi", hl20::kPhi, deg)},
       T,
       true,
       true,
       "longitude [deg]"},
      {"fig13_roll_rate",
       "Fig. 13: body rate wx",
       "wx [deg/s]",
       {StateQuantity("wx", hl20::kWx, deg)},
       R},
      {"fig14_pitch_rate",
       "Fig. 14: body rate wy",
       "wy [deg/s]",
       {StateQuantity("wy", hl20::kWy, deg)},
       R},
      {"fig15_yaw_rate",
       "Fig. 15: body rate wz",
       "wz [deg/s]",
       {StateQuantity("wz", hl20::kWz, deg)},
       R},
      {"fig16_quaternion",
       "Fig. 16: quaternion",
       "e1, e2, e3, e4 [-]",
       {StateQuantity("e1", hl20::kE1, 1.0), StateQuantity("e2", hl20::kE2, 1.0),
        StateQuantity("e3", hl20::kE3, 1.0), StateQuantity("e4", hl20::kE4, 1.0)},
       R},
      {"fig17_quaternion_norm",
       "Fig. 17: quaternion norm",
       "|e| [-]",
       {QuaternionNorm()},
       R},
      {"fig18_angle_of_attack",
       "Fig. 18: angle of attack",
       "alpha [deg]",
       {AngleQuantity("alpha", &A::alpha)},
       R},
      {"fig19_sideslip",
       "Fig. 19: sideslip angle",
       "beta [deg]",
       {AngleQuantity("beta", &A::beta)},
       R},
      {"fig20_bank",
       "Fig. 20: bank angle",
       "sigma [deg]",
       {AngleQuantity("sigma", &A::sigma)},
       R},
      {"fig21_upper_body_flaps",
       "Fig. 21: upper body flaps",
       "deflection [deg]",
       {ControlQuantity("d_bful", 0), ControlQuantity("d_bfur", 1)},
       C,
       false},
      {"fig22_lower_body_flaps",
       "Fig. 22: lower body flaps",
       "deflection [deg]",
       {ControlQuantity("d_bfll", 2), ControlQuantity("d_bflr", 3)},
       C,
       false},
      {"fig23_elevons",
       "Fig. 23: elevons (wing flaps)",
       "deflection [deg]",
       {ControlQuantity("d_wfl", 4), ControlQuantity("d_wfr", 5)},
       C,
       false},
      {"fig24_rudder",
       "Fig. 24: rudder",
       "deflection [deg]",
       {ControlQuantity("d_r", 6)},
       C,
       false},
  };
}

// Marked points: a group's nodes carry that group's own values exactly (the other
// group's states there come from its interpolant); control points carry the controls.
Samples MarkedSamples(const CollocatedTrajectory<Hl20Problem>& trajectory,
                      const VariableLayout& layout, Marks marks) {
  Samples s;
  if (marks == Marks::kControlPoints) {
    for (int p = 0; p < layout.num_control_points(); ++p) {
      const double t = layout.control_grid().control_tau[p] * trajectory.final_time();
      s.t.push_back(t);
      s.x.push_back(trajectory.State(t));
      s.u.emplace_back(layout.control(p), layout.control(p) + layout.num_controls());
    }
    return s;
  }
  const int g = marks == Marks::kTranslationalNodes ? 0 : 1;
  const int first = g == 0 ? 0 : hl20::kNumTranslationalStates;
  for (int n = 0; n < layout.grid(g).num_nodes(); ++n) {
    const double t = trajectory.NodeTime(g, n);
    std::vector<double> x = trajectory.State(t);
    std::copy(layout.state(g, n), layout.state(g, n) + layout.num_states(g),
              x.begin() + first);
    s.t.push_back(t);
    s.x.push_back(std::move(x));
    s.u.push_back(trajectory.Control(t));
  }
  return s;
}

Samples DenseSamples(const CollocatedTrajectory<Hl20Problem>& trajectory,
                     const std::vector<double>& times) {
  Samples s;
  for (double t : times) {
    s.t.push_back(t);
    s.x.push_back(trajectory.State(t));
    s.u.push_back(trajectory.Control(t));
  }
  return s;
}

Samples PropagatedSamples(const CollocatedTrajectory<Hl20Problem>& trajectory,
                          const PropagationReport& p) {
  Samples s;
  s.t = p.t;
  s.x = p.x;
  for (double t : p.t) s.u.push_back(trajectory.Control(t));
  return s;
}

Series MakeSeries(const FigureSpec& spec, int q, const Samples& samples,
                  Series::Style style, const std::string& what) {
  Series series;
  series.style = style;
  series.color = spec.versus ? 0 : q;
  const std::string name = spec.versus ? "" : spec.quantities[q].name + " ";
  series.title = name + what;
  for (size_t i = 0; i < samples.t.size(); ++i) {
    if (spec.versus) {
      series.x.push_back(spec.quantities[0].value(samples.x[i], samples.u[i]));
      series.y.push_back(spec.quantities[1].value(samples.x[i], samples.u[i]));
    } else {
      series.x.push_back(samples.t[i]);
      series.y.push_back(spec.quantities[q].value(samples.x[i], samples.u[i]));
    }
  }
  return series;
}

Figure BuildFigure(const FigureSpec& spec, const Samples& marked, const Samples& dense,
                   const Samples* propagated) {
  Figure f{spec.stem, spec.title, spec.x_label, spec.y_label, {}};
  const std::string marks = spec.marks == Marks::kControlPoints ? "control points"
                            : spec.marks == Marks::kTranslationalNodes
                                ? "translational nodes"
                                : "rotational nodes";
  const int curves = spec.versus ? 1 : static_cast<int>(spec.quantities.size());
  // One legend entry per curve, and the marks and the overlay once, so that the
  // four-component figures keep a legend that does not hide them.
  for (int q = 0; q < curves; ++q) {
    f.series.push_back(MakeSeries(spec, q, dense, Series::kLine, "interpolated"));
    if (curves > 1) f.series.back().title = spec.quantities[q].name;
    f.series.push_back(MakeSeries(spec, q, marked, Series::kPoints, marks));
    if (curves > 1) f.series.back().title = q == 0 ? marks : "";
    if (propagated != nullptr && spec.propagated) {
      Series p = MakeSeries(spec, q, *propagated, Series::kDashed, "propagated");
      if (curves > 1) p.title = q == 0 ? "propagated (dashed)" : "";
      // A single curve's overlay in a contrasting colour; a component's in its own.
      p.color = curves > 1 ? q : 4;
      p.sets_range = false;
      f.series.push_back(std::move(p));
    }
  }
  return f;
}

// The Jacobian structure of one of the paper's schemes at the documented initial guess
// (as `ttc size`): the pattern is the union over the guess and three perturbations.
SpyPanel SchemeSparsity(const Hl20Problem& problem, const Scheme& scheme) {
  const ProblemSpec& spec = problem.spec();
  std::unique_ptr<VariableLayout> layout = MakeLayout(spec, scheme);
  std::unique_ptr<CrossGridMap> map = MakeCrossGridMap(*layout);
  hl20::FillGuess(hl20::Hl20Guess{}, layout.get());
  ApplyBoundaryConditions(spec, layout.get());
  TranscriptionOptions probe_options;
  probe_options.constraint_functions = true;
  Transcription probe = BuildTranscription(problem, *map, layout.get(), probe_options);
  const JacobianStructure s =
      ProbeJacobianStructure(&probe, layout.get(), ParameterScales(spec, *layout), 3, 1);
  SpyPanel panel;
  panel.rows = s.rows;
  panel.cols = s.cols;
  for (int r = 0; r < s.rows; ++r) {
    for (int c : s.columns[r]) panel.nonzeros.emplace_back(r, c);
  }
  panel.title = scheme.Describe() + ": " + std::to_string(s.rows) + " x " +
                std::to_string(s.cols) + ", " + std::to_string(s.nonzeros()) +
                " nonzeros";
  return panel;
}

std::string Format(const char* format, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

// The mesh: every group's segment edges over time, one row of marks per group (a refined
// mesh shows where each group was split).
Figure MeshFigure(const VariableLayout& layout) {
  Figure f{"mesh",
           "mesh: segment edges of each group (unequal after refinement)",
           "time [s]",
           "group (0 = coarsest)",
           {}};
  const double T = *layout.final_time();
  for (int g = 0; g < layout.num_groups(); ++g) {
    Series edges;
    edges.title = layout.grid(g).name + " (" + std::to_string(layout.grid(g).segments) +
                  " segments)";
    edges.style = Series::kPoints;
    edges.color = g;
    for (size_t n = 0; n < layout.grid(g).node_tau.size(); n += 2) {
      edges.x.push_back(layout.grid(g).node_tau[n] * T);
      edges.y.push_back(g);
    }
    f.series.push_back(std::move(edges));
  }
  return f;
}

// The local error estimate per segment of every group, as a step at each segment, in
// decades (log10 of the estimate divided by the state's scale).
Figure LocalErrorFigure(const LocalErrorReport& estimate) {
  Figure f{"local_error",
           "local error estimate per segment (verify's)",
           "time [s]",
           "log10(local error / state scale)",
           {}};
  for (size_t g = 0; g < estimate.groups.size(); ++g) {
    Series steps;
    steps.title = estimate.groups[g].name;
    steps.color = static_cast<int>(g);
    for (const SegmentLocalError& e : estimate.groups[g].segments) {
      const double decades = std::log10(std::max(e.max_scaled, 1e-16));
      for (double t : {e.t_start, e.t_end}) {
        steps.x.push_back(t);
        steps.y.push_back(std::isfinite(decades) ? decades : 16.0);
      }
    }
    f.series.push_back(std::move(steps));
  }
  return f;
}

// The costate estimates of every group (src/check/multipliers.h), one figure per group,
// each state's costate times its scale over the objective's: the change of V(tf) / scale
// per scaled change of the state, so that the states share one axis.
std::vector<Figure> CostateFigures(const Hl20Solution& s, std::string* note) {
  std::vector<Figure> figures;
  const ProblemSpec& spec = s.problem.spec();
  try {
    const MultiplierEstimate m = EstimateMultipliersAt(s.problem, *s.map, s.layout.get(),
                                                       CertificateMultiplierOptions());
    const double objective_scale = spec.state(spec.objective_state).scale;
    for (const GroupCostates& g : CostatesFromMultipliers(m, spec, *s.layout)) {
      Figure f{"costates_" + g.group,
               "costate estimates, " + g.group + " (from the defects' multipliers)",
               "time [s]",
               "p scale(x) / scale(V)",
               {}};
      const int group = static_cast<int>(figures.size());
      for (size_t k = 0; k < g.states.size(); ++k) {
        Series line;
        line.title = g.states[k];
        line.style = Series::kLine;
        line.color = static_cast<int>(k);
        const double scale = spec.groups[group].states[k].scale / objective_scale;
        for (size_t i = 0; i < g.t.size(); ++i) {
          line.x.push_back(g.t[i]);
          line.y.push_back(g.p[i][k] * scale);
        }
        f.series.push_back(std::move(line));
      }
      figures.push_back(std::move(f));
    }
    *note =
        "Costates: segment means from the defects' multipliers at the segment "
        "centres (src/check/multipliers.h); " +
        DescribeOptimality(m) + ".";
  } catch (const std::exception& e) {
    *note = std::string("Costates: no multiplier estimates (") + e.what() + ").";
  }
  return figures;
}

PlotRequest BuildRequest(const Hl20Solution& s, const PlotOptions& o) {
  const CollocatedTrajectory<Hl20Problem> trajectory(s.problem, *s.map, *s.layout);
  const PropagationReport propagation = Propagate(s.problem, *s.map, *s.layout);
  const Samples dense = DenseSamples(trajectory, propagation.t);
  Samples propagated;
  if (o.propagation) propagated = PropagatedSamples(trajectory, propagation);
  PlotRequest r;
  for (const FigureSpec& spec : PaperFigures()) {
    const Samples marked = MarkedSamples(trajectory, *s.layout, spec.marks);
    r.figures.push_back(
        BuildFigure(spec, marked, dense, o.propagation ? &propagated : nullptr));
  }
  r.figures.push_back(MeshFigure(*s.layout));
  const LocalErrorReport estimate = EstimateLocalError(s.problem, *s.map, *s.layout);
  r.figures.push_back(LocalErrorFigure(estimate));
  std::string costate_note;
  for (Figure& f : CostateFigures(s, &costate_note)) r.figures.push_back(std::move(f));
  r.spy = {SchemeSparsity(s.problem, StandardScheme(2, 48)),
           SchemeSparsity(s.problem, TwoTimescaleScheme(2, 12, 4))};
  r.page_title = "HL-20 approach and landing, " + s.data.scheme().Describe();
  r.page_notes = {
      "solution " + o.solution_file +
          ": V(tf) = " + Format("%.4f", s.data.objective_value) + " m/s, final time " +
          Format("%.3f", s.data.final_time) + " s, " +
          (s.data.status.converged ? "converged" : "NOT converged") + ", " +
          (s.data.status.feasible ? "feasible" : "NOT feasible") + ".",
      "Lines: the transcription's interpolants (each group's segment quintic, the "
      "control quartic); dots: node or control-point values; dashed: the equations of "
      "motion propagated from the initial state under the control quartics (Boost.Odeint "
      "RKF78, tolerances 1e-10), largest scaled error at the nodes " +
          Format("%.3e", propagation.max_scaled) + " (" + propagation.worst_state +
          " at t = " + Format("%.1f", propagation.worst_t) + " s).",
      "Jacobian sparsity: the structural nonzeros at the documented initial guess, as "
      "`ttc size`.",
      "Mesh and local error: each group's segment edges, and verify's local error "
      "estimate per segment, largest " +
          Format("%.3e", estimate.max_scaled) + " of the state's scale.",
      costate_note};
  return r;
}

// Creates `dir` if needed; false (with a message) when it cannot be a folder.
bool MakeOutputFolder(const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    std::cerr << "ttc plot: cannot create " << dir << "\n";
    return false;
  }
  return true;
}

int RunBatch(const PlotOptions& o) {
  BatchPlot plot;
  try {
    plot = BuildBatchPlot(o.solution_file);
  } catch (const PlotError& e) {  // nothing to draw
    std::cerr << "ttc plot: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ttc plot: " << e.what() << "\n";
    return kExitBadInput;
  }
  const std::string out = o.out_dir.empty() ? o.solution_file + "/plots" : o.out_dir;
  namespace fs = std::filesystem;
  const bool created = !fs::exists(out);
  if (!MakeOutputFolder(out)) return kExitBadInput;
  try {
    const std::vector<std::string> written = RenderBatchPlots(plot, out);
    int failed = 0;
    for (const BatchPoint& p : plot.points) failed += p.failed() || !p.v_tf;
    std::cout << "wrote " << written.size() << " files to " << out << " ("
              << plot.points.size() << " scenarios, " << failed << " failed; open " << out
              << "/index.html)\n";
  } catch (const std::exception& e) {
    std::error_code error;
    if (created) fs::remove(out, error);  // only if still empty
    std::cerr << "ttc plot: " << e.what() << "\n";
    return 1;
  }
  return kExitOk;
}

int Run(const PlotOptions& o) {
  if (IsBatchFolder(o.solution_file)) return RunBatch(o);
  if (o.out_dir.empty()) {
    std::cerr << "ttc plot: --out is required for a solution file (it is optional only "
                 "for a batch folder)\n";
    return kExitBadInput;
  }
  Hl20Solution s;
  try {
    s = LoadHl20Solution(o.solution_file, o.problem_file);
  } catch (const std::exception& e) {
    std::cerr << "ttc plot: " << o.solution_file << ": " << e.what() << "\n";
    return kExitBadInput;
  }
  const PlotRequest request = BuildRequest(s, o);
  namespace fs = std::filesystem;
  const bool created = !fs::exists(o.out_dir);
  if (!MakeOutputFolder(o.out_dir)) return kExitBadInput;
  std::error_code error;
  try {
    const std::vector<std::string> written = RenderPlots(request, o.out_dir);
    std::cout << "wrote " << written.size() << " files to " << o.out_dir << " (open "
              << o.out_dir << "/index.html)\n";
  } catch (const PlotError& e) {
    if (created) fs::remove(o.out_dir, error);  // only if still empty
    std::cerr << "ttc plot: " << e.what() << "\n";
    return 1;
  }
  return kExitOk;
}

}  // namespace

void RegisterPlotCommand(CLI::App& app) {
  auto o = std::make_shared<PlotOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "PNG pictures of a solution (the paper's Figs. 6-24), Jacobian spy plots of the "
      "standard and two-timescale schemes, a summary page DIR/index.html (gnuplot); "
      "of a `ttc batch` folder, V(tf) histogram and V(tf) against each dispersed field");
  cmd->add_option("solution", o->solution_file,
                  "solution file (solution.json), or a batch folder (holding index.json)")
      ->required();
  cmd->add_option("--out", o->out_dir,
                  "output folder (required for a solution; for a batch folder DIR, "
                  "default DIR/plots)");
  cmd->add_option("--problem", o->problem_file,
                  "problem file the solution was solved with (default: "
                  "problems/hl20/hl20.json)");
  cmd->add_flag("--no-propagation{false}", o->propagation,
                "do not overlay the propagated trajectory");
  cmd->final_callback([o]() {
    const int code = Run(*o);
    if (code != 0) throw CLI::RuntimeError(code);
  });
}

}  // namespace ttc::cli
