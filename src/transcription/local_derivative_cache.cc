#include "src/transcription/local_derivative_cache.h"

#include <algorithm>
#include <cstring>

namespace ttc {

namespace {

uint64_t Bits(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

bool SameInput(const LocalDerivativeCache::Entry& e, int function, const double* in,
               int num_in) {
  if (e.function != function || static_cast<int>(e.input_bits.size()) != num_in)
    return false;
  for (int k = 0; k < num_in; ++k) {
    if (e.input_bits[k] != Bits(in[k])) return false;
  }
  return true;
}

}  // namespace

LocalDerivativeCache::LocalDerivativeCache(int max_entries)
    : max_per_shard_(std::max(1, (max_entries + kShards - 1) / kShards)) {}

// Bit patterns, not values: -0.0 and 0.0 may give different results (atan2), and a
// NaN input must still find its own entry or none.
uint64_t LocalDerivativeCache::Hash(int function, const double* in, int num_in) {
  uint64_t h = 0x9e3779b97f4a7c15ull ^ static_cast<uint64_t>(function);
  for (int k = 0; k < num_in; ++k) {
    h ^= Bits(in[k]) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
  }
  // Final mix, so that the shard (low bits) depends on every input.
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdull;
  h ^= h >> 33;
  return h;
}

std::shared_ptr<const LocalDerivativeCache::Entry> LocalDerivativeCache::Find(
    int function, const double* in, int num_in) const {
  const uint64_t h = Hash(function, in, num_in);
  const Shard& shard = shards_[h % kShards];
  std::lock_guard<std::mutex> lock(shard.mutex);
  const auto [begin, end] = shard.entries.equal_range(h);
  for (auto it = begin; it != end; ++it) {
    if (SameInput(*it->second, function, in, num_in)) {
      hits_.fetch_add(1, std::memory_order_relaxed);
      return it->second;
    }
  }
  misses_.fetch_add(1, std::memory_order_relaxed);
  return nullptr;
}

std::shared_ptr<const LocalDerivativeCache::Entry> LocalDerivativeCache::Insert(
    int function, const double* in, int num_in, std::vector<double> value,
    std::vector<double> jacobian) {
  auto entry = std::make_shared<Entry>();
  entry->function = function;
  entry->input_bits.resize(num_in);
  for (int k = 0; k < num_in; ++k) entry->input_bits[k] = Bits(in[k]);
  entry->value = std::move(value);
  entry->jacobian = std::move(jacobian);
  const uint64_t h = Hash(function, in, num_in);
  Shard& shard = shards_[h % kShards];
  std::lock_guard<std::mutex> lock(shard.mutex);
  const auto [begin, end] = shard.entries.equal_range(h);
  for (auto it = begin; it != end; ++it) {
    // Another thread computed the same point meanwhile: the results are identical.
    if (SameInput(*it->second, function, in, num_in)) return it->second;
  }
  if (static_cast<int>(shard.entries.size()) >= max_per_shard_) {
    shard.entries.clear();
    clears_.fetch_add(1, std::memory_order_relaxed);
  }
  shard.entries.emplace(h, entry);
  return entry;
}

void LocalDerivativeCache::Clear() {
  for (Shard& shard : shards_) {
    std::lock_guard<std::mutex> lock(shard.mutex);
    shard.entries.clear();
  }
}

LocalDerivativeCache::Stats LocalDerivativeCache::stats() const {
  Stats s;
  s.hits = hits_.load(std::memory_order_relaxed);
  s.misses = misses_.load(std::memory_order_relaxed);
  s.clears = clears_.load(std::memory_order_relaxed);
  return s;
}

int LocalDerivativeCache::size() const {
  int n = 0;
  for (const Shard& shard : shards_) {
    std::lock_guard<std::mutex> lock(shard.mutex);
    n += static_cast<int>(shard.entries.size());
  }
  return n;
}

std::vector<std::shared_ptr<const LocalDerivativeCache::Entry>>
LocalDerivativeCache::Entries() const {
  std::vector<std::shared_ptr<const Entry>> all;
  for (const Shard& shard : shards_) {
    std::lock_guard<std::mutex> lock(shard.mutex);
    for (const auto& [hash, entry] : shard.entries) all.push_back(entry);
  }
  return all;
}

void LocalDerivativeCache::PrepareForEvaluation(bool /*evaluate_jacobians*/,
                                                bool new_evaluation_point) {
  if (new_evaluation_point) Clear();
}

}  // namespace ttc
