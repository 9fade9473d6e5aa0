// The second-order check at a first-order point: the Hessian of the Lagrangian reduced
// to the tangent space of the active constraints,
//   Z^T H Z,  J_A Z = 0,  Z^T Z = I,
// in the scaled variables of ActiveConstraints (src/check/multipliers.h). A local
// minimum has no negative eigenvalue there (the second-order necessary condition, with
// every active row held as an equality: a negative eigenvalue is then a descent
// direction of second order that keeps every active row to first order, so the point
// is a saddle, not a minimum). Dense: for the diagnostic and for the small meshes
// where a first-order point is certified.
#ifndef TTC_SRC_CHECK_SECOND_ORDER_H_
#define TTC_SRC_CHECK_SECOND_ORDER_H_

#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "src/check/multipliers.h"

namespace ttc {

struct ReducedCurvature {
  int columns = 0;                   // free columns
  int active_rows = 0;               // held rows
  int rank = 0;                      // of J_A
  int dimension = 0;                 // of the tangent space, columns - rank
  double smallest = 0, largest = 0;  // eigenvalues of Z^T H Z, scaled
  int negative = 0;  // below -negative_tolerance * max(1, the largest |eigenvalue|)
  std::vector<double> direction;  // Z v of the smallest eigenvalue, unit, per column
  double seconds = 0;
};

// `active`: per row of `rows`, nonzero when the row is held (as
// ActiveConstraints::active, or an estimate's final active set).
ReducedCurvature ReducedHessianCurvature(const ActiveConstraints& rows,
                                         const std::vector<int>& active,
                                         const Eigen::SparseMatrix<double>& hessian,
                                         double negative_tolerance = 1e-8);

std::string DescribeCurvature(const ReducedCurvature& c);

}  // namespace ttc

#endif  // TTC_SRC_CHECK_SECOND_ORDER_H_
