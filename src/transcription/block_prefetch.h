// Evaluates the expensive residual blocks ahead of Ceres, on several threads, so that
// Ceres' own one-thread evaluation only copies their results.
//
// Ceres 2.1 can evaluate residual blocks on several threads itself (num_threads), but
// then each thread sums its own share of the cost, and which blocks a thread gets
// depends on scheduling: the last bits of the cost, and with them the
// Levenberg-Marquardt path, change from run to run (docs/sparsity.md). Here Ceres keeps
// one thread and sums in its fixed order. At each point it is about to evaluate (as
// the first wrapped block asked for at the values the parameter blocks hold makes the
// prefetcher evaluate every wrapped block there, each on whichever thread is free (not
// in PrepareForEvaluation: Ceres 2.1 calls that for each EvaluateResidualBlock too,
// one block at a time, as the feasibility checks do); a block's results do not
// depend on the thread (the local-derivative cache holds bit-identical entries
// whoever computed them), so the solve is byte for byte the one-thread solve.
//
// A wrapped block's Evaluate copies its prefetched results when its parameter values
// are bit for bit those they were computed at (and the Jacobians were asked for),
// and evaluates the block itself otherwise: callers outside Ceres' loop (feasibility
// checks, multiplier estimates, other problems sharing the cost functions) always get
// the block's own answer.
#ifndef TTC_SRC_TRANSCRIPTION_BLOCK_PREFETCH_H_
#define TTC_SRC_TRANSCRIPTION_BLOCK_PREFETCH_H_

#include <ceres/cost_function.h>
#include <ceres/evaluation_callback.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace ttc {

class BlockPrefetcher : public ceres::EvaluationCallback {
 public:
  // `chained` (may be null) is told of every evaluation first (the local-derivative
  // cache clears itself at a new point). threads > 1 workers; with 1 there are none and
  // a prefetch runs on the calling thread (BuildTranscription then wraps nothing).
  BlockPrefetcher(ceres::EvaluationCallback* chained, int threads);
  ~BlockPrefetcher() override;
  BlockPrefetcher(const BlockPrefetcher&) = delete;
  BlockPrefetcher& operator=(const BlockPrefetcher&) = delete;

  // A cost function that evaluates as `inner` does (and owns it), prefetched at the
  // values of `parameters` (the blocks Ceres will pass it, in order; their sizes are
  // inner's). Jacobians are prefetched for the blocks not in `constant` (those Ceres
  // asks for: a block set constant gets none). The prefetcher must outlive it.
  ceres::CostFunction* Wrap(ceres::CostFunction* inner, std::vector<double*> parameters,
                            std::vector<bool> constant);

  int threads() const { return threads_; }
  // Evaluations served from the prefetch and evaluated again by the block itself.
  struct Stats {
    long long copied = 0, evaluated = 0, prefetches = 0;
  };
  Stats stats() const;

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;

 private:
  class PrefetchedCost;
  // Every wrapped block at the parameter blocks' values, on all threads.
  void PrefetchAll(bool with_jacobians) const;
  // Runs work(i) for i in [0, count) on the workers (on the calling thread if none).
  void RunOnAllThreads(int count, const std::function<void(int)>& work) const;
  void WorkerLoop() const;

  ceres::EvaluationCallback* chained_;
  int threads_;
  std::thread::id owner_thread_;
  std::vector<PrefetchedCost*> blocks_;
  std::vector<std::thread> workers_;
  // The workers' hand-over (mutable: a const Evaluate starts a prefetch).
  mutable std::mutex mutex_;
  mutable std::condition_variable start_, done_;
  mutable long long generation_ = 0;  // one per RunOnAllThreads
  mutable int busy_ = 0;              // workers still on the current run
  bool stopping_ = false;
  mutable const std::function<void(int)>* work_ = nullptr;
  mutable int count_ = 0;
  mutable std::atomic<int> next_{0};
  mutable std::atomic<long long> copied_{0}, evaluated_{0};
  mutable long long prefetches_ = 0;
};

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_BLOCK_PREFETCH_H_
