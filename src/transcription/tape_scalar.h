// A scalar that records its computation on a tape, for the analytic collocation cost
// functions (collocation_residuals.h): the Jacobian of a residual block comes from one
// reverse sweep of the tape with the block's few residuals as a dense adjoint.
//
// The transcription's formulas (interpolation, defects) are linear in node values and
// rates; only the pointwise model functions are not, and their local Jacobians come from
// small Jets (CachedLocalChainRule), entering the tape as edges. Forward mode would carry
// a derivative over all of a block's ~100-200 parameters through every operation (the
// 104-wide Jets did, once per 104 parameters); the reverse sweep costs, per edge, one
// multiply-add per residual of the block (2 x group size for a defect, the path
// constraints for a path point).
//
// Values follow ceres::Jet's arithmetic operation for operation (x / s is x * (1 / s),
// as Jet does), so the residuals equal the autodiff path's bit for bit; the derivatives
// equal it to rounding (the same products, summed in another order).
//
// The tape is per thread and reset by the cost function at each evaluation; a
// TapeScalar (a value and its node, -1 for a constant) is valid until then.
#ifndef TTC_SRC_TRANSCRIPTION_TAPE_SCALAR_H_
#define TTC_SRC_TRANSCRIPTION_TAPE_SCALAR_H_

#include <algorithm>
#include <vector>

namespace ttc {

class Tape {
 public:
  static Tape& ThisThread() {
    thread_local Tape tape;
    return tape;
  }
  void Reset() {
    first_.assign(1, 0);
    parent_.clear();
    partial_.clear();
  }
  int num_nodes() const { return static_cast<int>(first_.size()) - 1; }

  // A new node: Edge(...)... then End() returns its index.
  void Edge(int parent, double partial) {
    if (parent < 0) return;
    parent_.push_back(parent);
    partial_.push_back(partial);
  }
  int End() {
    first_.push_back(static_cast<int>(parent_.size()));
    return num_nodes() - 1;
  }

  // adjoint[node * rows + r] = d output_r / d node, for every node (the first ones are
  // the parameters when the cost function created them first). outputs[r] < 0: a
  // constant row.
  void Sweep(const std::vector<int>& outputs, std::vector<double>* adjoint) const {
    const int rows = static_cast<int>(outputs.size());
    adjoint->assign(static_cast<size_t>(num_nodes()) * rows, 0.0);
    double* adj = adjoint->data();
    for (int r = 0; r < rows; ++r) {
      if (outputs[r] >= 0) adj[static_cast<size_t>(outputs[r]) * rows + r] += 1.0;
    }
    for (int node = num_nodes() - 1; node >= 0; --node) {
      const double* a = adj + static_cast<size_t>(node) * rows;
      if (std::all_of(a, a + rows, [](double v) { return v == 0.0; })) continue;
      for (int e = first_[node]; e < first_[node + 1]; ++e) {
        double* p = adj + static_cast<size_t>(parent_[e]) * rows;
        const double d = partial_[e];
        for (int r = 0; r < rows; ++r) p[r] += d * a[r];
      }
    }
  }

 private:
  std::vector<int> first_{0};  // node k's edges: [first_[k], first_[k + 1])
  std::vector<int> parent_;
  std::vector<double> partial_;
};

struct TapeScalar {
  double a = 0.0;
  int node = -1;  // -1: a constant

  TapeScalar() = default;
  explicit TapeScalar(double value) : a(value) {}
  TapeScalar(double value, int n) : a(value), node(n) {}

  // A new independent variable (a parameter).
  static TapeScalar Variable(double value) {
    return TapeScalar(value, Tape::ThisThread().End());
  }

  TapeScalar& operator+=(const TapeScalar& y);
  TapeScalar& operator-=(const TapeScalar& y);
  TapeScalar& operator*=(double s);
};

// value, with derivative c1 x1' + c2 x2'.
inline TapeScalar Combine(double value, double c1, const TapeScalar& x1, double c2,
                          const TapeScalar& x2) {
  if (x1.node < 0 && x2.node < 0) return TapeScalar(value);
  Tape& tape = Tape::ThisThread();
  tape.Edge(x1.node, c1);
  tape.Edge(x2.node, c2);
  return TapeScalar(value, tape.End());
}
inline TapeScalar Scaled(double value, double c, const TapeScalar& x) {
  if (x.node < 0) return TapeScalar(value);
  Tape& tape = Tape::ThisThread();
  tape.Edge(x.node, c);
  return TapeScalar(value, tape.End());
}

inline TapeScalar operator+(const TapeScalar& f, const TapeScalar& g) {
  return Combine(f.a + g.a, 1.0, f, 1.0, g);
}
inline TapeScalar operator-(const TapeScalar& f, const TapeScalar& g) {
  return Combine(f.a - g.a, 1.0, f, -1.0, g);
}
inline TapeScalar operator-(const TapeScalar& f) { return Scaled(-f.a, -1.0, f); }
inline TapeScalar operator+(const TapeScalar& f, double s) {
  return TapeScalar(f.a + s, f.node);
}
inline TapeScalar operator+(double s, const TapeScalar& f) {
  return TapeScalar(f.a + s, f.node);
}
inline TapeScalar operator-(const TapeScalar& f, double s) {
  return TapeScalar(f.a - s, f.node);
}
inline TapeScalar operator-(double s, const TapeScalar& f) {
  return Scaled(s - f.a, -1.0, f);
}
inline TapeScalar operator*(const TapeScalar& f, double s) {
  return Scaled(f.a * s, s, f);
}
inline TapeScalar operator*(double s, const TapeScalar& f) {
  return Scaled(f.a * s, s, f);
}
inline TapeScalar operator*(const TapeScalar& f, const TapeScalar& g) {
  return Combine(f.a * g.a, g.a, f, f.a, g);
}
// As ceres::Jet: f * (1 / s).
inline TapeScalar operator/(const TapeScalar& f, double s) {
  const double s_inverse = 1.0 / s;
  return Scaled(f.a * s_inverse, s_inverse, f);
}
inline TapeScalar operator/(const TapeScalar& f, const TapeScalar& g) {
  const double g_a_inverse = 1.0 / g.a;
  const double f_a_by_g_a = f.a * g_a_inverse;
  return Combine(f_a_by_g_a, g_a_inverse, f, -f_a_by_g_a * g_a_inverse, g);
}

inline TapeScalar& TapeScalar::operator+=(const TapeScalar& y) {
  return *this = *this + y;
}
inline TapeScalar& TapeScalar::operator-=(const TapeScalar& y) {
  return *this = *this - y;
}
inline TapeScalar& TapeScalar::operator*=(double s) { return *this = *this * s; }

inline bool operator<(const TapeScalar& f, const TapeScalar& g) { return f.a < g.a; }
inline bool operator>(const TapeScalar& f, const TapeScalar& g) { return f.a > g.a; }
inline bool operator<=(const TapeScalar& f, const TapeScalar& g) { return f.a <= g.a; }
inline bool operator>=(const TapeScalar& f, const TapeScalar& g) { return f.a >= g.a; }

// *x += value * xj + h * (slope * fj), values as AddHermiteTerm's Jet version.
inline void AddHermiteTerm(double value, const TapeScalar& xj, const TapeScalar& h,
                           double slope, const TapeScalar& fj, TapeScalar* x) {
  const double slope_fa = slope * fj.a;
  const double a = x->a + (value * xj.a + h.a * slope_fa);
  Tape& tape = Tape::ThisThread();
  tape.Edge(x->node, 1.0);
  tape.Edge(xj.node, value);
  tape.Edge(fj.node, h.a * slope);
  tape.Edge(h.node, slope_fa);
  *x = TapeScalar(a, tape.End());
}
inline void AddScaled(double w, const TapeScalar& y, TapeScalar* x) {
  *x = Combine(x->a + w * y.a, 1.0, *x, w, y);
}

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_TAPE_SCALAR_H_
