// Small helpers that let the model's templates run on double and on ceres::Jet
// without depending on Ceres: the Jet type is only touched through its `.a` and `.v`
// members, its (value, k) constructor, and the math functions found by
// argument-dependent lookup.
#ifndef TTC_AERO_SCALAR_H_
#define TTC_AERO_SCALAR_H_

#include <cmath>
#include <cstddef>
#include <tuple>
#include <utility>

namespace ttc {

// Numeric value of a scalar (the value part of a Jet), for branching only.
inline double ValueOf(double x) { return x; }
template <typename J>
double ValueOf(const J& x) {
  return ValueOf(x.a);
}

// Clamps x into [lo, hi]; outside the interval the result is the constant edge, so
// its derivative there is zero (the model holds edge values, model.md section 4).
template <typename T>
T Clamp(const T& x, double lo, double hi) {
  if (ValueOf(x) < lo) return T(lo);
  if (ValueOf(x) > hi) return T(hi);
  return x;
}

// NarrowJet<T, K>: for a Jet type J<double, N> (ceres::Jet, recognised by its template
// shape), kIsJet and `type` = J<double, K>, a Jet over K inputs of a sub-function.
template <typename T, int K>
struct NarrowJet {
  static constexpr bool kIsJet = false;
};
template <template <typename, int> class J, int N, int K>
struct NarrowJet<J<double, N>, K> {
  static constexpr bool kIsJet = true;
  using type = J<double, K>;
};

// The chain rule from a narrow Jet `y` (derivatives with respect to x0, x1, ...) to the
// wide Jets x0, x1, ...: y's value, and sum_k y.v[k] x_k.v.
template <typename Narrow, typename Wide, typename... More>
Wide ChainRule(const Narrow& y, const Wide& x0, const More&... more) {
  Wide w;
  w.a = y.a;
  w.v = y.v[0] * x0.v;
  int k = 1;
  ((w.v += y.v[k++] * more.v), ...);
  return w;
}

namespace internal {
template <typename From, typename To, std::size_t... I, typename... Inputs>
void LiftTuple(const From& from, To& to, std::index_sequence<I...>,
               const Inputs&... inputs) {
  ((std::get<I>(to) = ChainRule(std::get<I>(from), inputs...)), ...);
}
}  // namespace internal

// Every member of `wide` (a struct with Tie(), its scalars in order) from the same
// member of `narrow` by ChainRule.
template <typename NarrowStruct, typename WideStruct, typename... Inputs>
void LiftMembers(const NarrowStruct& narrow, WideStruct* wide, const Inputs&... inputs) {
  const auto from = narrow.Tie();
  auto to = wide->Tie();
  internal::LiftTuple(from, to,
                      std::make_index_sequence<std::tuple_size<decltype(from)>::value>(),
                      inputs...);
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegPerRad = 180.0 / kPi;
constexpr double kRadPerDeg = kPi / 180.0;

}  // namespace ttc

#endif  // TTC_AERO_SCALAR_H_
