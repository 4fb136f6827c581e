// The inline callback queue: a callback runs in the delivering thread when its owner's mutex is
// free or already held by that thread, and goes to the ordinary queue, taking the mutex there,
// when another thread holds it.
#include <gtest/gtest.h>
#include <ros/callback_queue.h>

#include <boost/make_shared.hpp>
#include <future>
#include <thread>

#include "adr_imitation/ros/inline_callback_queue.h"

namespace {

using adr_imitation::ros_common::InlineCallbackQueue;

// Records where and how it ran; answers `result`.
class RecordingCallback : public ros::CallbackInterface {
 public:
  RecordingCallback(std::recursive_mutex& serial, CallResult result = Success)
      : serial_(serial), result_(result) {}
  CallResult call() override {
    ++calls;
    thread = std::this_thread::get_id();
    // is the owner's mutex held while the callback runs? (asked from another thread)
    serial_held = std::async(std::launch::async, [this] {
                    std::unique_lock<std::recursive_mutex> probe(serial_, std::try_to_lock);
                    return !probe.owns_lock();
                  }).get();
    return result_;
  }
  int calls = 0;
  std::thread::id thread;
  bool serial_held = false;

 private:
  std::recursive_mutex& serial_;
  CallResult result_;
};

// Holds `serial` on a thread of its own from construction until release().
class HeldElsewhere {
 public:
  explicit HeldElsewhere(std::recursive_mutex& serial)
      : owner_([this, &serial] {
          std::lock_guard<std::recursive_mutex> held(serial);  // e.g. a timer callback running
          locked_.set_value();
          release_.get_future().wait();
        }) {
    locked_.get_future().wait();
  }
  ~HeldElsewhere() { release(); }
  void release() {
    if (owner_.joinable()) {
      release_.set_value();
      owner_.join();
    }
  }

 private:
  std::promise<void> locked_, release_;
  std::thread owner_;
};

TEST(InlineCallbackQueue, RunsInTheDeliveringThreadWhenTheOwnerIsIdle) {
  std::recursive_mutex serial;
  ros::CallbackQueue ordinary;
  InlineCallbackQueue queue(serial, &ordinary);
  auto callback = boost::make_shared<RecordingCallback>(serial);
  queue.addCallback(callback, 1);
  EXPECT_EQ(callback->calls, 1);
  EXPECT_EQ(callback->thread, std::this_thread::get_id());
  EXPECT_TRUE(callback->serial_held);
  EXPECT_TRUE(ordinary.empty());
  EXPECT_EQ(queue.inline_calls(), 1u);
  EXPECT_EQ(queue.queued_calls(), 0u);
}

TEST(InlineCallbackQueue, RunsInlineWhenTheDeliveringThreadAlreadyHoldsTheMutex) {
  std::recursive_mutex serial;
  ros::CallbackQueue ordinary;
  InlineCallbackQueue queue(serial, &ordinary);
  auto callback = boost::make_shared<RecordingCallback>(serial);
  std::lock_guard<std::recursive_mutex> held(serial);  // e.g. the simulator's loop publishing
  queue.addCallback(callback, 1);
  EXPECT_EQ(callback->calls, 1);
  EXPECT_TRUE(ordinary.empty());
}

TEST(InlineCallbackQueue, QueuesWhenAnotherThreadHoldsTheMutexAndTakesItWhenRun) {
  std::recursive_mutex serial;
  ros::CallbackQueue ordinary;
  InlineCallbackQueue queue(serial, &ordinary);
  auto callback = boost::make_shared<RecordingCallback>(serial);
  HeldElsewhere owner(serial);
  queue.addCallback(callback, 1);  // must not wait for the owner
  EXPECT_EQ(callback->calls, 0);
  EXPECT_FALSE(ordinary.empty());
  EXPECT_EQ(queue.queued_calls(), 1u);
  owner.release();
  ordinary.callAvailable();
  EXPECT_EQ(callback->calls, 1);
  EXPECT_TRUE(callback->serial_held);  // the queued call took the owner's mutex
  EXPECT_EQ(queue.inline_calls(), 0u);
}

TEST(InlineCallbackQueue, HandsACallbackThatMustTryAgainToTheOrdinaryQueue) {
  std::recursive_mutex serial;
  ros::CallbackQueue ordinary;
  InlineCallbackQueue queue(serial, &ordinary);
  auto busy = boost::make_shared<RecordingCallback>(serial, ros::CallbackInterface::TryAgain);
  queue.addCallback(busy, 1);
  EXPECT_EQ(busy->calls, 1);
  EXPECT_FALSE(ordinary.empty());
  EXPECT_EQ(queue.queued_calls(), 1u);
}

TEST(InlineCallbackQueue, RemovesQueuedCallbacksByOwner) {
  std::recursive_mutex serial;
  ros::CallbackQueue ordinary;
  InlineCallbackQueue queue(serial, &ordinary);
  auto mine = boost::make_shared<RecordingCallback>(serial);
  auto other = boost::make_shared<RecordingCallback>(serial);
  HeldElsewhere owner(serial);
  queue.addCallback(mine, 7);
  queue.addCallback(other, 8);
  queue.removeByID(7);
  owner.release();
  ordinary.callAvailable();
  EXPECT_EQ(mine->calls, 0);
  EXPECT_EQ(other->calls, 1);
}

// The policy server's data-spec input: /joint_states arrives while the control path is busy and
// is queued; the observation that follows must not overtake it by running inline once the path
// is free, or it would be composed with the previous step's joint states.
TEST(InlineCallbackQueue, KeepsTheOrderAcrossSubscriptionsWhileACallbackWaits) {
  std::recursive_mutex serial;
  ros::CallbackQueue ordinary;
  InlineCallbackQueue queue(serial, &ordinary);
  auto joint_states = boost::make_shared<RecordingCallback>(serial);
  auto observation = boost::make_shared<RecordingCallback>(serial);
  HeldElsewhere owner(serial);
  queue.addCallback(joint_states, 1);
  owner.release();  // the control path is free again
  queue.addCallback(observation, 2);
  EXPECT_EQ(observation->calls, 0);  // waits behind the queued message
  EXPECT_EQ(queue.queued_calls(), 2u);
  ordinary.callOne();
  EXPECT_EQ(joint_states->calls, 1);
  EXPECT_EQ(observation->calls, 0);
  ordinary.callOne();
  EXPECT_EQ(observation->calls, 1);
  // nothing waits any more: the next message runs inline again
  auto next = boost::make_shared<RecordingCallback>(serial);
  queue.addCallback(next, 2);
  EXPECT_EQ(next->calls, 1);
  EXPECT_EQ(next->thread, std::this_thread::get_id());
  EXPECT_EQ(queue.inline_calls(), 1u);
}

}  // namespace
