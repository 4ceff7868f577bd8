// BlockVector against std::vector: the same elements at the same indices
// across many blocks, references that stay where they were through growth,
// and a type that std::vector would have to move (not default-constructible).

#include "core/planners/block_vector.h"

#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace rbplan::planner_internal {
namespace {

TEST(BlockVectorTest, HoldsWhatAVectorHoldsAcrossBlocks) {
  BlockVector<int, 3> blocks;  // blocks of 8
  std::vector<int> reference;
  blocks.reserve(5);  // less than it will hold: growth past the reservation
  for (int i = 0; i < 1000; ++i) {
    const int value = (i * 7919) % 1013;
    blocks.push_back(value);
    reference.push_back(value);
  }
  ASSERT_EQ(blocks.size(), reference.size());
  for (size_t i = 0; i < reference.size(); ++i) EXPECT_EQ(blocks[i], reference[i]) << i;
  blocks[500] = -1;
  EXPECT_EQ(blocks[500], -1);
  EXPECT_EQ(blocks[499], reference[499]);
}

TEST(BlockVectorTest, ElementsNeverMove) {
  BlockVector<std::string, 2> blocks;
  blocks.push_back("first");
  const std::string* first = &blocks[0];
  std::vector<const std::string*> addresses;
  for (int i = 0; i < 200; ++i) {
    blocks.push_back(std::to_string(i));
    addresses.push_back(&blocks[blocks.size() - 1]);
  }
  EXPECT_EQ(first, &blocks[0]);
  EXPECT_EQ(*first, "first");
  for (int i = 0; i < 200; ++i) {
    EXPECT_EQ(addresses[i], &blocks[static_cast<size_t>(i) + 1]);
    EXPECT_EQ(*addresses[i], std::to_string(i));
  }
}

struct NoDefault {
  explicit NoDefault(int v) : value(std::make_unique<int>(v)) {}
  std::unique_ptr<int> value;  // move-only
};

TEST(BlockVectorTest, TakesMoveOnlyTypesWithoutADefault) {
  BlockVector<NoDefault, 1> blocks;
  for (int i = 0; i < 9; ++i) blocks.push_back(NoDefault(i));
  for (int i = 0; i < 9; ++i) EXPECT_EQ(*blocks[static_cast<size_t>(i)].value, i);
  EXPECT_FALSE(blocks.empty());
}

}  // namespace
}  // namespace rbplan::planner_internal
