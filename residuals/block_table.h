// The parameter blocks one residual block depends on, in the order Ceres sees them.
#ifndef TTC_RESIDUALS_BLOCK_TABLE_H_
#define TTC_RESIDUALS_BLOCK_TABLE_H_

#include <unordered_map>
#include <vector>

#include "src/transcription/trajectory_evaluator.h"

namespace ttc {

class BlockTable {
 public:
  // Adds b if new; returns its position.
  int Add(const BlockRef& b) {
    const auto [it, inserted] =
        position_.emplace(b.key(), static_cast<int>(blocks_.size()));
    if (inserted) blocks_.push_back(b);
    return it->second;
  }
  int Position(const BlockRef& b) const { return position_.at(b.key()); }
  const std::vector<BlockRef>& blocks() const { return blocks_; }

 private:
  std::vector<BlockRef> blocks_;
  std::unordered_map<int64_t, int> position_;
};

}  // namespace ttc

#endif  // TTC_RESIDUALS_BLOCK_TABLE_H_
