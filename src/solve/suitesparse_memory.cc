#include "src/solve/suitesparse_memory.h"

#include <malloc.h>
#include <suitesparse/SuiteSparse_config.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace ttc {
namespace {

constexpr size_t kAlignment = 64;

// Blocks straight from aligned_alloc, so that std::free releases them too: Eigen's
// SPQR wrapper frees two of SuiteSparseQR's arrays with std::free.
void* AlignedMalloc(size_t size) {
  if (size > static_cast<size_t>(-1) - kAlignment) return nullptr;
  // aligned_alloc wants a multiple of the alignment.
  const size_t rounded =
      (std::max<size_t>(size, 1) + kAlignment - 1) / kAlignment * kAlignment;
  return std::aligned_alloc(kAlignment, rounded);
}

void AlignedFree(void* block) { std::free(block); }

void* AlignedCalloc(size_t count, size_t size) {
  if (size != 0 && count > static_cast<size_t>(-1) / size) return nullptr;
  void* block = AlignedMalloc(count * size);
  if (block != nullptr) std::memset(block, 0, count * size);
  return block;
}

// As realloc: on failure returns null and leaves `block` as it was. The old size is
// the allocator's (at least what was asked, all of it readable).
void* AlignedRealloc(void* block, size_t size) {
  if (block == nullptr) return AlignedMalloc(size);
  void* moved = AlignedMalloc(size);
  if (moved == nullptr) return nullptr;
  std::memcpy(moved, block, std::min(malloc_usable_size(block), size));
  std::free(block);
  return moved;
}

bool Install() {
  SuiteSparse_config.malloc_func = AlignedMalloc;
  SuiteSparse_config.calloc_func = AlignedCalloc;
  SuiteSparse_config.realloc_func = AlignedRealloc;
  SuiteSparse_config.free_func = AlignedFree;
  return true;
}

// Before main, so no SuiteSparse block of the process predates the change.
const bool installed = Install();

}  // namespace

bool SuiteSparseMemoryIsAligned() {
  return installed && SuiteSparse_config.malloc_func == AlignedMalloc &&
         SuiteSparse_config.free_func == AlignedFree;
}

}  // namespace ttc
