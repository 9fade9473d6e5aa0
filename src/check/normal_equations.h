// The normal-equations matrix J^T J + D that a Levenberg-Marquardt step factors, and the
// nonzero count of its Cholesky factor under a given ordering, computed here without any
// sparse library so that each back end's reported fill can be checked against it.
#ifndef TTC_SRC_CHECK_NORMAL_EQUATIONS_H_
#define TTC_SRC_CHECK_NORMAL_EQUATIONS_H_

#include <ceres/crs_matrix.h>

#include <Eigen/SparseCore>
#include <cstdint>
#include <vector>

#include "src/check/jacobian_structure.h"

namespace ttc {

// Column-compressed, upper triangle only (the part CHOLMOD with stype > 0, cs_chol and
// Eigen's Upper solvers read).
using UpperMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

// The structural pattern with its values at the probe point, as a CRS matrix.
ceres::CRSMatrix ToCrs(const JacobianStructure& s);

// Upper triangle of J^T J + D with D_i = max(|J e_i|^2, min_diagonal) / radius: Ceres'
// Levenberg-Marquardt regularization (defaults min_lm_diagonal 1e-6, initial trust
// region radius 1e4). Every entry of J's pattern counts, explicit zeros included.
UpperMatrix NormalMatrixUpper(const ceres::CRSMatrix& jacobian, double radius = 1e4,
                              double min_diagonal = 1e-6);

// Nonzeros of the Cholesky factor L (diagonal included) of P A P^T, where A is given by
// its upper triangle and order[k] is the column of A that becomes column k. By the
// elimination tree: row i of L is the union of the tree paths from each nonzero of row i
// of the permuted A up to i.
int64_t CholeskyFactorNonzeros(const UpperMatrix& upper, const std::vector<int>& order);

// Multiply-adds of a left- or up-looking factorization, sum over columns j of c_j^2 with
// c_j the nonzeros of column j of L: a cost that, unlike a time, has no noise.
double CholeskyFactorFlops(const UpperMatrix& upper, const std::vector<int>& order);

// Nonzeros of each column of L, diagonal included, in the permuted order.
std::vector<int64_t> CholeskyColumnCounts(const UpperMatrix& upper,
                                          const std::vector<int>& order);

// A fill-reducing ordering of A's columns by Eigen's AMD on the pattern of A.
std::vector<int> AmdOrder(const UpperMatrix& upper);

}  // namespace ttc

#endif  // TTC_SRC_CHECK_NORMAL_EQUATIONS_H_
