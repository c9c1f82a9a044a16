#include "services/recorder/bounded_queue.h"

#include <gtest/gtest.h>

#include <thread>

namespace rockex::recorder {
namespace {

TEST(BoundedQueue, RefusesAndCountsWhenFull) {
  BoundedQueue<int> q(2);
  EXPECT_TRUE(q.TryPush(1));
  EXPECT_TRUE(q.TryPush(2));
  EXPECT_FALSE(q.TryPush(3));
  EXPECT_EQ(q.dropped(), 1u);
  EXPECT_EQ(q.high_water(), 2u);
  std::vector<int> out;
  EXPECT_EQ(q.PopBatch(out, 10, std::chrono::milliseconds(0)), 2u);
  EXPECT_EQ(out, (std::vector<int>{1, 2}));
  EXPECT_TRUE(q.TryPush(4));
  EXPECT_EQ(q.dropped(), 1u);
}

TEST(BoundedQueue, PopBatchRespectsMaxAndOrder) {
  BoundedQueue<int> q(10);
  for (int i = 0; i < 5; ++i) q.TryPush(i);
  std::vector<int> out;
  EXPECT_EQ(q.PopBatch(out, 3, std::chrono::milliseconds(0)), 3u);
  EXPECT_EQ(q.PopBatch(out, 3, std::chrono::milliseconds(0)), 2u);
  EXPECT_EQ(out, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(q.PopBatch(out, 3, std::chrono::milliseconds(1)), 0u);
}

TEST(BoundedQueue, CloseDrainsThenRefuses) {
  BoundedQueue<int> q(4);
  q.TryPush(7);
  q.Close();
  EXPECT_FALSE(q.TryPush(8));
  EXPECT_EQ(q.dropped(), 1u);
  std::vector<int> out;
  EXPECT_EQ(q.PopBatch(out, 4, std::chrono::seconds(5)), 1u);
  EXPECT_EQ(q.PopBatch(out, 4, std::chrono::seconds(5)), 0u);  // returns at once: closed and empty
}

TEST(BoundedQueue, ProducerConsumerLosesNothingBelowCapacity) {
  BoundedQueue<int> q(100000);
  constexpr int kN = 50000;
  std::thread producer([&] {
    for (int i = 0; i < kN; ++i) q.TryPush(i);
    q.Close();
  });
  std::vector<int> out;
  for (;;) {
    if (q.PopBatch(out, 512, std::chrono::milliseconds(100)) == 0 && q.closed() && q.size() == 0) break;
  }
  producer.join();
  ASSERT_EQ(out.size(), static_cast<std::size_t>(kN));
  for (int i = 0; i < kN; ++i) ASSERT_EQ(out[static_cast<std::size_t>(i)], i);
  EXPECT_EQ(q.dropped(), 0u);
}

TEST(BoundedQueue, ZeroCapacityThrows) { EXPECT_THROW(BoundedQueue<int>(0), std::invalid_argument); }

}  // namespace
}  // namespace rockex::recorder
