#include "problems/hl20/hl20_guess.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "problems/hl20/attitude.h"
#include "problems/hl20/trim.h"

namespace ttc::hl20 {
namespace {

double Lerp(double a, double b, double tau) { return a + (b - a) * tau; }

// Translational states, alpha and bank of the guess at tau.
void GuessAttitude(const Hl20Guess& g, double tau, double* x, double* e) {
  for (int k = 0; k < kNumTranslationalStates; ++k)
    x[k] = Lerp(g.initial[k], g.final[k], tau);
  const double psi_rate = (g.final[kPsi] - g.initial[kPsi]) / g.final_time;
  const double gravity = kEarthMu / ((kEarthRadius + x[kH]) * (kEarthRadius + x[kH]));
  const double sigma = std::atan(x[kV] * psi_rate / gravity);
  const double alpha = Lerp(g.alpha_initial, g.alpha_final, tau);
  QuaternionFromAngles(x[kGamma], x[kPsi], alpha, 0.0, sigma, e);
}

// omega = 2 G(e)^T de/dt with G = [e4 I + [ev x]; -ev^T] (eq. 8 for a unit e), de/dt
// by the central difference of the attitudes ep, em, dt apart.
void BodyRatesFromAttitude(const double* e, const double* ep, const double* em, double dt,
                           double* omega) {
  double de[4];
  for (int k = 0; k < 4; ++k) de[k] = (ep[k] - em[k]) / dt;
  // (e4 I - [ev x]) dev/dt - ev de4/dt
  const double cross[3] = {e[1] * de[2] - e[2] * de[1], e[2] * de[0] - e[0] * de[2],
                           e[0] * de[1] - e[1] * de[0]};
  for (int k = 0; k < 3; ++k) omega[k] = 2.0 * (e[3] * de[k] - cross[k] - e[k] * de[3]);
}

// Every node of each group (translational, rotational) and every control point.
template <typename StateAt, typename ControlsAt>
void FillLayout(VariableLayout* layout, const StateAt& state_at,
                const ControlsAt& controls_at) {
  for (int g = 0; g < layout->num_groups(); ++g) {
    const GroupGrid& grid = layout->grid(g);
    const int first = g == 0 ? 0 : kNumTranslationalStates;
    for (int n = 0; n < grid.num_nodes(); ++n) {
      double x[kNumStates];
      state_at(grid.node_tau[n], x);
      for (int k = 0; k < layout->num_states(g); ++k)
        layout->state(g, n)[k] = x[first + k];
    }
  }
  const GroupGrid& controls = layout->control_grid();
  for (int p = 0; p < layout->num_control_points(); ++p)
    controls_at(controls.control_tau[p], layout->control(p));
}

}  // namespace

void GuessState(const Hl20Guess& guess, double tau, double* x) {
  GuessAttitude(guess, tau, x, x + kE1);
  const double dtau = 1e-5;
  double xp[kNumStates], xm[kNumStates];
  GuessAttitude(guess, std::min(1.0, tau + dtau), xp, xp + kE1);
  GuessAttitude(guess, std::max(0.0, tau - dtau), xm, xm + kE1);
  const double dt =
      (std::min(1.0, tau + dtau) - std::max(0.0, tau - dtau)) * guess.final_time;
  BodyRatesFromAttitude(x + kE1, xp + kE1, xm + kE1, dt, x + kWx);
}

void GuessControls(const Hl20Guess& guess, double tau, double* u) {
  const double alpha = Lerp(guess.alpha_initial, guess.alpha_final, tau);
  const TrimResult trim = MaximumLiftPitchTrim(alpha * kDegPerRad);
  for (int k = 0; k < kNumControls; ++k) u[k] = trim.deflections_deg[k] * kRadPerDeg;
}

void FillGuess(const Hl20Guess& guess, VariableLayout* layout) {
  *layout->final_time() = guess.final_time;
  FillLayout(
      layout, [&guess](double tau, double* x) { GuessState(guess, tau, x); },
      [&guess](double tau, double* u) { GuessControls(guess, tau, u); });
}

Hl20Guess WithBoundaryValues(const Hl20Guess& guess, const ProblemSpec& spec) {
  Hl20Guess g = guess;
  for (const FixedState& f : spec.initial_conditions)
    if (f.state < kNumTranslationalStates) g.initial[f.state] = f.value;
  for (const FixedState& f : spec.final_conditions)
    if (f.state < kNumTranslationalStates) g.final[f.state] = f.value;
  return g;
}

namespace {

constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kG0 = kEarthMu / (kEarthRadius * kEarthRadius);

// Heading of a (north, east) vector.
double HeadingOf(double north, double east) { return std::atan2(east, north); }

// A turn (direction +1: right, heading increasing; -1: left), a straight leg, a turn.
struct DubinsPath {
  int d1 = 0, d2 = 0;
  double turn1 = 0, straight = 0, turn2 = 0;  // signed turn angles (rad), leg (m)
  double length = std::numeric_limits<double>::infinity();
};

// The shortest turn-straight-turn path of radius r from (0, 0, psi0) to (xf, yf, psif)
// (north, east, heading) whose heading stays inside [lo, hi] and ends at psif itself
// (not psif + 2 pi k); length infinite if none does.
DubinsPath ShortestPath(double xf, double yf, double psi0, double psif, double r,
                        double lo, double hi) {
  DubinsPath best;
  for (int d1 : {1, -1}) {
    for (int d2 : {1, -1}) {
      // Turn centres: the right normal of heading psi is (-sin psi, cos psi).
      const double c1n = -d1 * r * std::sin(psi0), c1e = d1 * r * std::cos(psi0);
      const double c2n = xf - d2 * r * std::sin(psif), c2e = yf + d2 * r * std::cos(psif);
      const double dn = c2n - c1n, de = c2e - c1e, dist = std::hypot(dn, de);
      double theta, straight;
      if (d1 == d2) {  // outer tangent: the leg is parallel to the centre line
        theta = HeadingOf(dn, de);
        straight = dist;
      } else {  // inner tangent: D = L t(theta) - 2 r d1 n(theta)
        if (dist < 2 * r) continue;
        straight = std::sqrt(dist * dist - 4 * r * r);
        theta = HeadingOf(dn, de) - std::atan2(-2.0 * r * d1, straight);
      }
      const double turn1 =
          d1 * std::fmod(std::fmod(d1 * (theta - psi0), kTwoPi) + kTwoPi, kTwoPi);
      const double mid = psi0 + turn1;
      const double turn2 =
          d2 * std::fmod(std::fmod(d2 * (psif - mid), kTwoPi) + kTwoPi, kTwoPi);
      if (mid < lo - 1e-9 || mid > hi + 1e-9) continue;
      if (std::abs(mid + turn2 - psif) > 1e-6) continue;
      const double length = r * (std::abs(turn1) + std::abs(turn2)) + straight;
      if (length < best.length) best = {d1, d2, turn1, straight, turn2, length};
    }
  }
  return best;
}

}  // namespace

std::optional<TrackGuess> TrackGuess::Make(const Hl20Guess& guess_in,
                                           const ProblemSpec& spec,
                                           const TrackSettings& settings) {
  const Hl20Guess g = WithBoundaryValues(guess_in, spec);
  const ScalarBounds psi_bounds = spec.state(kPsi).bounds;
  const ScalarBounds h_bounds = spec.state(kH).bounds;
  const double phi0 = g.initial[kPhi], lambda0 = g.initial[kLambda];
  // Local flat frame at the initial point (north, east), metres.
  const double xf = kEarthRadius * (g.final[kPhi] - phi0);
  const double yf = kEarthRadius * std::cos(phi0) * (g.final[kLambda] - lambda0);
  const double v_mean = 0.5 * (g.initial[kV] + g.final[kV]);
  double radius = v_mean * v_mean / (kG0 * std::tan(settings.max_bank));
  DubinsPath path;
  // End points nearer than the turns allow: tighter turns (more bank), to 60 deg.
  for (int k = 0; k < 4 && !std::isfinite(path.length); ++k, radius *= 0.7)
    path = ShortestPath(xf, yf, g.initial[kPsi], g.final[kPsi], radius, psi_bounds.lower,
                        psi_bounds.upper);
  if (!std::isfinite(path.length)) return std::nullopt;
  radius /= 0.7;
  const double length = path.length;

  // Curvature along the track, then spread over the roll-in length (a moving average)
  // so the bank does not jump; heading and position integrated from it and corrected
  // linearly in s to end exactly where the boundary conditions say.
  const int n = 2001;
  const double ds = length / (n - 1);
  std::vector<double> kappa(n), smooth(n), psi(n), north(n), east(n);
  const double s1 = radius * std::abs(path.turn1), s2 = s1 + path.straight;
  for (int i = 0; i < n; ++i) {
    const double s = i * ds;
    kappa[i] = s < s1 ? path.d1 / radius : s < s2 ? 0.0 : path.d2 / radius;
  }
  const int half = std::max(0, static_cast<int>(0.5 * settings.roll_in / ds));
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - half), b = std::min(n - 1, i + half);
    double sum = 0;
    for (int j = a; j <= b; ++j) sum += kappa[j];
    smooth[i] = sum / (b - a + 1);
  }
  psi[0] = g.initial[kPsi];
  for (int i = 1; i < n; ++i)
    psi[i] = psi[i - 1] + 0.5 * (smooth[i - 1] + smooth[i]) * ds;
  const double psi_error = psi[n - 1] - g.final[kPsi];
  for (int i = 0; i < n; ++i) {
    psi[i] -= psi_error * i / (n - 1.0);
    psi[i] = std::clamp(psi[i], psi_bounds.lower, psi_bounds.upper);
  }
  north[0] = east[0] = 0;
  for (int i = 1; i < n; ++i) {
    north[i] = north[i - 1] + 0.5 * (std::cos(psi[i - 1]) + std::cos(psi[i])) * ds;
    east[i] = east[i - 1] + 0.5 * (std::sin(psi[i - 1]) + std::sin(psi[i])) * ds;
  }
  const double north_error = north[n - 1] - xf, east_error = east[n - 1] - yf;

  // Energy budget at the glide ratio of the maximum-lift trim at the mean alpha.
  const TrimResult trim =
      MaximumLiftPitchTrim(0.5 * (g.alpha_initial + g.alpha_final) * kDegPerRad);
  const double glide_ratio = trim.cl / trim.cd;
  const double v0 = g.initial[kV], vf = g.final[kV], hf = g.final[kH];
  const double h0 =
      std::clamp(hf + (vf * vf - v0 * v0) / (2 * kG0) + length / glide_ratio,
                 std::max(h_bounds.lower, hf), h_bounds.upper);
  const double energy0 = h0 + v0 * v0 / (2 * kG0), energyf = hf + vf * vf / (2 * kG0);
  TrackGuess track;
  track.samples_.resize(n);
  for (int i = 0; i < n; ++i) {
    Sample& p = track.samples_[i];
    const double u = i / (n - 1.0);
    p.s = i * ds;
    p.h = hf + (h0 - hf) * (1 - u) * (1 - u);
    p.gamma = std::atan(-2.0 * (h0 - hf) * (1 - u) / length);
    const double energy = energy0 + (energyf - energy0) * u;
    p.V = std::sqrt(
        std::max(2 * kG0 * (energy - p.h), 0.25 * std::min(v0, vf) * std::min(v0, vf)));
    p.psi = psi[i];
    const double pn = north[i] - north_error * u, pe = east[i] - east_error * u;
    p.phi = phi0 + pn / kEarthRadius;
    p.lambda = lambda0 + pe / (kEarthRadius * std::cos(phi0));
    p.sigma = std::atan(p.V * p.V * smooth[i] / kG0);
    p.t = i == 0 ? 0.0
                 : track.samples_[i - 1].t +
                       ds / (0.5 * (p.V * std::cos(p.gamma) +
                                    track.samples_[i - 1].V *
                                        std::cos(track.samples_[i - 1].gamma)));
  }
  track.final_time_ = std::clamp(track.samples_.back().t, spec.final_time.bounds.lower,
                                 spec.final_time.bounds.upper);
  track.alpha_initial_ = g.alpha_initial;
  track.alpha_final_ = g.alpha_final;
  char buffer[200];
  std::snprintf(buffer, sizeof buffer,
                "%c%c track %.1f km (turn radius %.1f km), h(0) %.1f km, T %.0f s",
                path.d1 > 0 ? 'R' : 'L', path.d2 > 0 ? 'R' : 'L', length / 1000,
                radius / 1000, h0 / 1000, track.final_time_);
  track.describe_ = buffer;
  // A bank reversal or a tight turn rolls faster than the body-rate bounds allow over
  // that roll-in: spread it further.
  double worst = 0, limit = std::numeric_limits<double>::infinity();
  for (int k = kWx; k <= kWz; ++k) {
    limit = std::min({limit, -spec.state(k).bounds.lower, spec.state(k).bounds.upper});
  }
  for (int i = 0; i <= 400; ++i) {
    double x[kNumStates];
    track.State(i / 400.0, x);
    for (int k = kWx; k <= kWz; ++k) worst = std::max(worst, std::abs(x[k]));
  }
  if (worst > 0.9 * limit && settings.roll_in < 0.25 * length) {
    TrackSettings wider = settings;
    wider.roll_in *= 1.5;
    return Make(guess_in, spec, wider);
  }
  return track;
}

std::string TrackGuess::Describe() const { return describe_; }

TrackGuess::Sample TrackGuess::At(double tau) const {
  const double t = std::clamp(tau, 0.0, 1.0) * samples_.back().t;
  auto it = std::lower_bound(samples_.begin(), samples_.end(), t,
                             [](const Sample& p, double v) { return p.t < v; });
  if (it == samples_.begin()) return samples_.front();
  if (it == samples_.end()) return samples_.back();
  const Sample& b = *it;
  const Sample& a = *(it - 1);
  const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
  auto mix = [w](double x, double y) { return x + (y - x) * w; };
  return {mix(a.s, b.s),           t,
          mix(a.h, b.h),           mix(a.phi, b.phi),
          mix(a.lambda, b.lambda), mix(a.V, b.V),
          mix(a.gamma, b.gamma),   mix(a.psi, b.psi),
          mix(a.sigma, b.sigma)};
}

void TrackGuess::Attitude(double tau, double* x, double* e) const {
  const Sample p = At(tau);
  x[kH] = p.h;
  x[kPhi] = p.phi;
  x[kLambda] = p.lambda;
  x[kV] = p.V;
  x[kGamma] = p.gamma;
  x[kPsi] = p.psi;
  const double alpha = Lerp(alpha_initial_, alpha_final_, tau);
  QuaternionFromAngles(p.gamma, p.psi, alpha, 0.0, p.sigma, e);
}

void TrackGuess::State(double tau, double* x) const {
  Attitude(tau, x, x + kE1);
  const double dtau = 1e-5;
  const double tp = std::min(1.0, tau + dtau), tm = std::max(0.0, tau - dtau);
  double xp[kNumStates], xm[kNumStates];
  Attitude(tp, xp, xp + kE1);
  Attitude(tm, xm, xm + kE1);
  BodyRatesFromAttitude(x + kE1, xp + kE1, xm + kE1, (tp - tm) * final_time_, x + kWx);
}

void TrackGuess::Controls(double tau, double* u) const {
  const double alpha = Lerp(alpha_initial_, alpha_final_, tau);
  const TrimResult trim = MaximumLiftPitchTrim(alpha * kDegPerRad);
  for (int k = 0; k < kNumControls; ++k) u[k] = trim.deflections_deg[k] * kRadPerDeg;
}

void TrackGuess::Fill(VariableLayout* layout) const {
  *layout->final_time() = final_time_;
  FillLayout(
      layout, [this](double tau, double* x) { State(tau, x); },
      [this](double tau, double* u) { Controls(tau, u); });
}

}  // namespace ttc::hl20
