#include "src/transcription/block_prefetch.h"

#include <cstring>
#include <utility>

namespace ttc {

class BlockPrefetcher::PrefetchedCost : public ceres::CostFunction {
 public:
  PrefetchedCost(const BlockPrefetcher* owner, ceres::CostFunction* inner,
                 std::vector<double*> parameters, std::vector<bool> constant)
      : owner_(owner),
        inner_(inner),
        parameters_(std::move(parameters)),
        constant_(std::move(constant)) {
    set_num_residuals(inner_->num_residuals());
    *mutable_parameter_block_sizes() = inner_->parameter_block_sizes();
    const std::vector<int32_t>& sizes = inner_->parameter_block_sizes();
    int total = 0;
    for (int32_t s : sizes) {
      offsets_.push_back(total);
      total += s;
    }
    snapshot_.resize(total);
    residuals_.resize(num_residuals());
    jacobians_.resize(sizes.size());
    for (size_t i = 0; i < sizes.size(); ++i)
      if (!constant_[i]) jacobians_[i].resize(static_cast<size_t>(num_residuals()) * sizes[i]);
  }

  // Evaluates the block at the values its parameter blocks hold now.
  void Prefetch(bool with_jacobians) {
    ready_ = false;
    const std::vector<int32_t>& sizes = inner_->parameter_block_sizes();
    for (size_t i = 0; i < sizes.size(); ++i)
      std::memcpy(&snapshot_[offsets_[i]], parameters_[i], sizes[i] * sizeof(double));
    std::vector<double*> jacobians(sizes.size(), nullptr);
    if (with_jacobians)
      for (size_t i = 0; i < sizes.size(); ++i)
        if (!constant_[i]) jacobians[i] = jacobians_[i].data();
    try {
      ok_ = inner_->Evaluate(parameters_.data(), residuals_.data(),
                             with_jacobians ? jacobians.data() : nullptr);
    } catch (...) {
      return;  // not ready: Evaluate asks the block itself, which throws there
    }
    with_jacobians_ = with_jacobians;
    ready_ = true;
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    // Only on the thread that made the prefetcher (Ceres' one-thread loop runs there):
    // another thread could read a block while a prefetch rewrites it.
    const bool own_thread = std::this_thread::get_id() == owner_->owner_thread_;
    if (own_thread && Servable(jacobians) && !Prefetched(parameters, jacobians) &&
        AtTheBlocks(parameters))
      owner_->PrefetchAll(jacobians != nullptr);
    if (own_thread && Prefetched(parameters, jacobians)) {
      owner_->copied_.fetch_add(1, std::memory_order_relaxed);
      if (!ok_) return false;
      std::memcpy(residuals, residuals_.data(), residuals_.size() * sizeof(double));
      if (jacobians != nullptr)
        for (size_t i = 0; i < jacobians_.size(); ++i)
          if (jacobians[i] != nullptr)
            std::memcpy(jacobians[i], jacobians_[i].data(),
                        jacobians_[i].size() * sizeof(double));
      return true;
    }
    owner_->evaluated_.fetch_add(1, std::memory_order_relaxed);
    return inner_->Evaluate(parameters, residuals, jacobians);
  }

 private:
  // The caller asks at the values the parameter blocks hold (Ceres passes pointers into
  // its own state vector, having copied it to the blocks first), so a prefetch from the
  // blocks will match.
  bool AtTheBlocks(double const* const* parameters) const {
    const std::vector<int32_t>& sizes = inner_->parameter_block_sizes();
    for (size_t i = 0; i < sizes.size(); ++i)
      if (parameters[i] != parameters_[i] &&
          std::memcmp(parameters[i], parameters_[i], sizes[i] * sizeof(double)))
        return false;
    return true;
  }
  // A prefetch holds no Jacobian for a constant block (Ceres asks for none).
  bool Servable(double** jacobians) const {
    if (jacobians != nullptr)
      for (size_t i = 0; i < constant_.size(); ++i)
        if (jacobians[i] != nullptr && constant_[i]) return false;
    return true;
  }
  bool Prefetched(double const* const* parameters, double** jacobians) const {
    if (!ready_ || !Servable(jacobians)) return false;
    if (jacobians != nullptr && !with_jacobians_) return false;
    const std::vector<int32_t>& sizes = inner_->parameter_block_sizes();
    for (size_t i = 0; i < sizes.size(); ++i)
      if (std::memcmp(&snapshot_[offsets_[i]], parameters[i], sizes[i] * sizeof(double)))
        return false;
    return true;
  }

  const BlockPrefetcher* owner_;
  std::unique_ptr<ceres::CostFunction> inner_;
  std::vector<double*> parameters_;
  std::vector<bool> constant_;
  std::vector<int> offsets_;
  std::vector<double> snapshot_, residuals_;
  std::vector<std::vector<double>> jacobians_;
  bool ready_ = false, ok_ = false, with_jacobians_ = false;
};

BlockPrefetcher::BlockPrefetcher(ceres::EvaluationCallback* chained, int threads)
    : chained_(chained),
      threads_(threads < 1 ? 1 : threads),
      owner_thread_(std::this_thread::get_id()) {
  // threads_ workers; the calling thread only waits. Its heap then sees the same
  // allocations whoever evaluated what, which matters under ATLAS, whose sums follow
  // the alignment of the arrays they are given (docs/determinism.md).
  if (threads_ > 1)
    for (int k = 0; k < threads_; ++k) workers_.emplace_back([this] { WorkerLoop(); });
}

BlockPrefetcher::~BlockPrefetcher() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  start_.notify_all();
  for (std::thread& w : workers_) w.join();
}

ceres::CostFunction* BlockPrefetcher::Wrap(ceres::CostFunction* inner,
                                           std::vector<double*> parameters,
                                           std::vector<bool> constant) {
  auto* cost = new PrefetchedCost(this, inner, std::move(parameters), std::move(constant));
  blocks_.push_back(cost);
  return cost;
}

BlockPrefetcher::Stats BlockPrefetcher::stats() const {
  return {copied_.load(), evaluated_.load(), prefetches_};
}

void BlockPrefetcher::PrepareForEvaluation(bool evaluate_jacobians,
                                           bool new_evaluation_point) {
  if (chained_ != nullptr)
    chained_->PrepareForEvaluation(evaluate_jacobians, new_evaluation_point);
}

void BlockPrefetcher::PrefetchAll(bool with_jacobians) const {
  ++prefetches_;
  const std::function<void(int)> work = [this, with_jacobians](int i) {
    blocks_[i]->Prefetch(with_jacobians);
  };
  RunOnAllThreads(static_cast<int>(blocks_.size()), work);
}

void BlockPrefetcher::RunOnAllThreads(int count,
                                      const std::function<void(int)>& work) const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    work_ = &work;
    count_ = count;
    next_.store(0);
    busy_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  start_.notify_all();
  if (workers_.empty())
    for (int i = next_.fetch_add(1); i < count; i = next_.fetch_add(1)) work(i);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return busy_ == 0; });
  work_ = nullptr;
}

void BlockPrefetcher::WorkerLoop() const {
  long long seen = 0;
  for (;;) {
    const std::function<void(int)>* work = nullptr;
    int count = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      work = work_;
      count = count_;
    }
    for (int i = next_.fetch_add(1); i < count; i = next_.fetch_add(1)) (*work)(i);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      --busy_;
    }
    done_.notify_one();
  }
}

}  // namespace ttc
