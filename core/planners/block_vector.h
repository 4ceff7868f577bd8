#ifndef RBPLAN_CORE_PLANNERS_BLOCK_VECTOR_H_
#define RBPLAN_CORE_PLANNERS_BLOCK_VECTOR_H_

// An append-only sequence stored in fixed-size blocks: push_back never moves
// what is stored, so growing it costs one block's allocation, not a copy of
// everything before (std::vector's doubling). A planner's tree appends an
// entry on most steps of every simulation, and an entry of a search-and-
// rescue particle is about 1 KB: past its reservation a std::vector copied
// tens of megabytes inside one iteration, which no deadline check can
// interrupt (docs/SEARCH_AND_RESCUE.md, Speed). Indices and references stay
// valid for the life of the container.

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

namespace rbplan {
namespace planner_internal {

template <typename T, size_t kBlockBits = 10>
class BlockVector {
 public:
  static constexpr size_t kBlockSize = size_t{1} << kBlockBits;

  // Room for the block table of `n` elements (the blocks themselves are
  // allocated as they fill, so memory is touched only as it is used).
  void reserve(size_t n) { blocks_.reserve((n + kBlockSize - 1) / kBlockSize); }
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

  void push_back(T value) {
    if ((size_ & (kBlockSize - 1)) == 0 && (size_ >> kBlockBits) == blocks_.size()) {
      blocks_.push_back(std::make_unique<Block>());
      blocks_.back()->reserve(kBlockSize);
    }
    blocks_[size_ >> kBlockBits]->push_back(std::move(value));
    ++size_;
  }

  T& operator[](size_t i) { return (*blocks_[i >> kBlockBits])[i & (kBlockSize - 1)]; }
  const T& operator[](size_t i) const { return (*blocks_[i >> kBlockBits])[i & (kBlockSize - 1)]; }

 private:
  // A std::vector reserved to kBlockSize once, so that it never reallocates
  // (T need not be default-constructible).
  using Block = std::vector<T>;
  std::vector<std::unique_ptr<Block>> blocks_;
  size_t size_ = 0;
};

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_BLOCK_VECTOR_H_
