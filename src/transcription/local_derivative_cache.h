// Values and local Jacobians of a problem's pointwise functions (the rates, the path
// constraints), shared by all residual blocks of one transcription.
//
// Every defect and path block re-evaluates the dynamics at each lattice or collocation
// point it reads, so one Jacobian evaluation used to run them ~7 times per distinct
// point. An entry is keyed on the exact bit patterns of the inputs (and which function),
// so a hit returns what a fresh evaluation would return, bit for bit, whatever the
// caller: correctness never depends on when the cache is cleared. Clearing only bounds
// memory: at each new evaluation point (as Ceres' EvaluationCallback) and, for callers
// that bypass Ceres (CostFunction::Evaluate directly), when a shard fills up.
//
// Safe for concurrent use (Ceres evaluates residual blocks in parallel threads): the
// entries live in shards, each behind its own mutex, and a found entry is handed out as
// a shared_ptr, so clearing cannot pull it from under a reader.
#ifndef TTC_SRC_TRANSCRIPTION_LOCAL_DERIVATIVE_CACHE_H_
#define TTC_SRC_TRANSCRIPTION_LOCAL_DERIVATIVE_CACHE_H_

#include <ceres/evaluation_callback.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace ttc {

class LocalDerivativeCache : public ceres::EvaluationCallback {
 public:
  enum Function : int { kRates = 0, kPathConstraints = 1 };

  // y = f(x) at one input point: value y and row-major dy/dx (num_out x num_in).
  struct Entry {
    int function = 0;
    std::vector<uint64_t> input_bits;
    std::vector<double> value;
    std::vector<double> jacobian;
  };

  struct Stats {
    uint64_t hits = 0, misses = 0, clears = 0;
  };

  // At most about max_entries entries at any time (the bound is per shard).
  explicit LocalDerivativeCache(int max_entries);

  // The entry of `function` at exactly `in`, or null.
  std::shared_ptr<const Entry> Find(int function, const double* in, int num_in) const;
  // Stores an entry (its input_bits from `in`) and returns it; when another thread
  // stored the same key meanwhile, keeps and returns that one (its content is identical).
  std::shared_ptr<const Entry> Insert(int function, const double* in, int num_in,
                                      std::vector<double> value,
                                      std::vector<double> jacobian);
  void Clear();

  // Disabled, evaluations bypass the cache entirely (for comparisons and measurements).
  void set_enabled(bool enabled) { enabled_.store(enabled, std::memory_order_relaxed); }
  bool enabled() const { return enabled_.load(std::memory_order_relaxed); }

  Stats stats() const;
  int size() const;
  // The entries stored now (for benches that time recomputing them).
  std::vector<std::shared_ptr<const Entry>> Entries() const;

  // ceres::EvaluationCallback: a new point makes every entry useless; free them.
  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;

 private:
  static constexpr int kShards = 16;
  struct Shard {
    mutable std::mutex mutex;
    std::unordered_multimap<uint64_t, std::shared_ptr<const Entry>> entries;
  };
  static uint64_t Hash(int function, const double* in, int num_in);

  int max_per_shard_;
  std::array<Shard, kShards> shards_;
  std::atomic<bool> enabled_{true};
  mutable std::atomic<uint64_t> hits_{0}, misses_{0}, clears_{0};
};

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_LOCAL_DERIVATIVE_CACHE_H_
