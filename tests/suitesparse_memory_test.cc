#include "src/solve/suitesparse_memory.h"

#include <gtest/gtest.h>
#include <suitesparse/SuiteSparse_config.h>
#include <suitesparse/cholmod.h>

#include <Eigen/SPQRSupport>
#include <Eigen/SparseCore>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace ttc {
namespace {

bool OnA64ByteBoundary(const void* p) {
  return reinterpret_cast<std::uintptr_t>(p) % 64 == 0;
}

// Blocks of glibc's malloc that move the heap's next free chunk by 16-byte steps.
std::vector<std::unique_ptr<char, decltype(&std::free)>> ShiftTheHeap(int chunks) {
  std::vector<std::unique_ptr<char, decltype(&std::free)>> held;
  for (int k = 1; k <= chunks; ++k)
    held.emplace_back(static_cast<char*>(std::malloc(16 * k + 8)), &std::free);
  return held;
}

TEST(SuiteSparseMemory, IsInstalledBeforeMain) {
  EXPECT_TRUE(SuiteSparseMemoryIsAligned());
}

TEST(SuiteSparseMemory, EveryBlockStartsOnA64ByteBoundaryWhateverTheHeapHolds) {
  int ok = 0;
  for (int shift = 0; shift < 8; ++shift) {
    const auto held = ShiftTheHeap(shift);
    for (const size_t size : {1, 8, 24, 100, 4096, 100000}) {
      void* block = SuiteSparse_malloc(size, 1);
      ASSERT_NE(block, nullptr);
      EXPECT_TRUE(OnA64ByteBoundary(block)) << "size " << size << ", shift " << shift;
      SuiteSparse_free(block);
      void* zeros = SuiteSparse_calloc(size, 1);
      ASSERT_NE(zeros, nullptr);
      EXPECT_TRUE(OnA64ByteBoundary(zeros));
      for (size_t i = 0; i < size; ++i) ASSERT_EQ(static_cast<char*>(zeros)[i], 0);
      SuiteSparse_free(zeros);
      ++ok;
    }
  }
  EXPECT_EQ(ok, 48);
}

TEST(SuiteSparseMemory, ReallocKeepsTheContentsGrowingAndShrinking) {
  int status = 0;
  double* block = static_cast<double*>(SuiteSparse_malloc(10, sizeof(double)));
  ASSERT_NE(block, nullptr);
  for (int i = 0; i < 10; ++i) block[i] = 1.5 * i;
  block =
      static_cast<double*>(SuiteSparse_realloc(1000, 10, sizeof(double), block, &status));
  ASSERT_EQ(status, 1);
  EXPECT_TRUE(OnA64ByteBoundary(block));
  for (int i = 0; i < 10; ++i) EXPECT_EQ(block[i], 1.5 * i);
  block[999] = -2;
  block =
      static_cast<double*>(SuiteSparse_realloc(3, 1000, sizeof(double), block, &status));
  ASSERT_EQ(status, 1);
  EXPECT_TRUE(OnA64ByteBoundary(block));
  for (int i = 0; i < 3; ++i) EXPECT_EQ(block[i], 1.5 * i);
  SuiteSparse_free(block);
}

// A banded SPD matrix with a dense last row and column, like a transcription's J^T J
// with its final time: CHOLMOD factors it supernodally, on the BLAS.
cholmod_sparse* BandedWithADenseBorder(int n, cholmod_common* common) {
  std::vector<Eigen::Triplet<double>> entries;
  for (int i = 0; i < n; ++i) {
    entries.emplace_back(i, i, 60.0 + i % 7);
    for (int d = 1; d <= 20 && i + d < n - 1; ++d)
      entries.emplace_back(i, i + d, 1.0 / (d + i % 3));
    if (i < n - 1) entries.emplace_back(i, n - 1, 0.1);
  }
  Eigen::SparseMatrix<double> upper(n, n);
  upper.setFromTriplets(entries.begin(), entries.end());
  upper.makeCompressed();
  cholmod_sparse* a =
      cholmod_allocate_sparse(n, n, upper.nonZeros(), 1, 1, 1, CHOLMOD_REAL, common);
  std::memcpy(a->p, upper.outerIndexPtr(), (n + 1) * sizeof(int));
  std::memcpy(a->i, upper.innerIndexPtr(), upper.nonZeros() * sizeof(int));
  std::memcpy(a->x, upper.valuePtr(), upper.nonZeros() * sizeof(double));
  return a;
}

// The factor's bits at some heap layout.
std::vector<double> FactorBits(int shift) {
  const auto held = ShiftTheHeap(shift);
  cholmod_common common;
  cholmod_start(&common);
  common.supernodal = CHOLMOD_SUPERNODAL;
  cholmod_sparse* a = BandedWithADenseBorder(600, &common);
  cholmod_factor* l = cholmod_analyze(a, &common);
  cholmod_factorize(a, l, &common);
  EXPECT_EQ(common.status, CHOLMOD_OK);
  EXPECT_TRUE(l->is_super);
  EXPECT_TRUE(OnA64ByteBoundary(l->x));
  const double* x = static_cast<const double*>(l->x);
  std::vector<double> bits(x, x + l->xsize);
  cholmod_free_factor(&l, &common);
  cholmod_free_sparse(&a, &common);
  cholmod_finish(&common);
  return bits;
}

TEST(SuiteSparseMemory, ASupernodalFactorIsAlignedAndTheSameBitsAtEveryHeapLayout) {
  const std::vector<double> first = FactorBits(0);
  ASSERT_FALSE(first.empty());
  for (int shift = 1; shift < 8; ++shift) {
    const std::vector<double> again = FactorBits(shift);
    ASSERT_EQ(again.size(), first.size());
    EXPECT_EQ(std::memcmp(again.data(), first.data(), first.size() * sizeof(double)), 0)
        << "shift " << shift;
  }
}

// Eigen's SPQR wrapper frees two of SuiteSparseQR's arrays with std::free, not through
// SuiteSparse: the aligned blocks must be ones std::free takes (an allocator that
// offsets its blocks aborts here).
TEST(SuiteSparseMemory, EigensSpqrWrapperComputesAndFreesItsFactors) {
  using QrMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long>;
  std::vector<Eigen::Triplet<double, SuiteSparse_long>> entries;
  constexpr int kRows = 40, kColumns = 30;
  for (int j = 0; j < kColumns; ++j) {
    entries.emplace_back(j, j, 2.0 + j);
    entries.emplace_back(j + 5, j, -1.0);
  }
  QrMatrix a(kRows, kColumns);
  a.setFromTriplets(entries.begin(), entries.end());
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(kRows, 0.0, 1.0);
  for (int round = 0; round < 3; ++round) {
    Eigen::SPQR<QrMatrix> qr;
    qr.compute(a);
    ASSERT_EQ(qr.info(), Eigen::Success);
    const Eigen::VectorXd x = qr.solve(b);
    EXPECT_LT((a.transpose() * (a * x - b)).norm(), 1e-10);
    qr.compute(a);  // frees the first factorization's arrays
    ASSERT_EQ(qr.info(), Eigen::Success);
  }
}

}  // namespace
}  // namespace ttc
