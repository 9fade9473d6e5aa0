// SuiteSparse's memory on 64-byte boundaries, so that a run's arithmetic does not follow
// the heap's layout (docs/determinism.md).
#ifndef TTC_SRC_SOLVE_SUITESPARSE_MEMORY_H_
#define TTC_SRC_SOLVE_SUITESPARSE_MEMORY_H_

namespace ttc {

// True once SuiteSparse_config's malloc, calloc, realloc and free (which CHOLMOD and
// SuiteSparseQR allocate through, Ceres' factorizations included) return and take
// blocks aligned to 64 bytes. Installed before main by this library's static
// initialization, so every SuiteSparse block of the process is allocated and freed by
// the same functions.
//
// Why: ATLAS's dense kernels, which CHOLMOD's supernodes and SuiteSparseQR's fronts run
// on, sum in an order that depends on where their arrays start within a cache line.
// With glibc's malloc that followed the heap's layout (the output path's length, other
// threads' allocations), and so did the last bits of a factorization and, through the
// homotopy, a run's path.
bool SuiteSparseMemoryIsAligned();

}  // namespace ttc

#endif  // TTC_SRC_SOLVE_SUITESPARSE_MEMORY_H_
