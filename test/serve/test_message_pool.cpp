// MessagePool: a published message is never handed out again while someone still holds it.
#include <adr_imitation/Action.h>
#include <gtest/gtest.h>

#include <set>

#include "adr_imitation/ros/message_pool.h"

namespace adr_imitation::ros_common {
namespace {

TEST(MessagePool, HandsOutOnlyMessagesNobodyHolds) {
  MessagePool<adr_imitation::Action> pool(2);
  boost::shared_ptr<const adr_imitation::Action> held = pool.next();  // a subscriber keeps it
  const adr_imitation::Action* first = held.get();
  for (int i = 0; i < 10; ++i)
    EXPECT_NE(pool.next().get(), first);  // the other message, each time
  EXPECT_EQ(pool.size(), 2u);
  held.reset();  // released: it may come back
  std::set<const adr_imitation::Action*> seen;
  for (int i = 0; i < 4; ++i)
    seen.insert(pool.next().get());
  EXPECT_TRUE(seen.count(first));
  EXPECT_EQ(pool.size(), 2u);
}

TEST(MessagePool, GrowsWhenEveryMessageIsHeldAndKeepsTheArraysCapacity) {
  MessagePool<adr_imitation::Action> pool(1);
  boost::shared_ptr<adr_imitation::Action>& message = pool.next();
  message->data.assign(64, 1.0);
  const double* storage = message->data.data();
  boost::shared_ptr<const adr_imitation::Action> held_a = message, held_b = pool.next();
  EXPECT_EQ(pool.size(), 2u);  // both held: a new one
  EXPECT_NE(held_b.get(), held_a.get());
  held_a.reset();
  boost::shared_ptr<adr_imitation::Action>& again = pool.next();
  EXPECT_EQ(again->data.data(), storage);  // the same message, its array not reallocated
  again->data.assign(64, 2.0);
  EXPECT_EQ(again->data.data(), storage);
}

TEST(MessagePool, StopsGrowingAtItsLimit) {
  MessagePool<adr_imitation::Action> pool(1);
  std::vector<boost::shared_ptr<const adr_imitation::Action>> held;
  for (int i = 0; i < 100; ++i)
    held.push_back(pool.next());
  EXPECT_EQ(pool.size(), 64u);
  std::set<const adr_imitation::Action*> distinct;
  for (const auto& message : held)
    distinct.insert(message.get());
  EXPECT_EQ(distinct.size(), 100u);  // never one message twice while held
}

}  // namespace
}  // namespace adr_imitation::ros_common
