// A callback queue that runs a callback at once, in the thread that delivers the message, when
// its owner's serial mutex is free (or already held by that thread), and hands it to the
// owner's ordinary queue otherwise. Inside one nodelet manager roscpp delivers a message
// published by pointer from the publisher's thread, so with this queue the round trip
// observation -> policy server -> action -> simulator becomes nested function calls instead of
// two thread wake-ups.
//
//   std::recursive_mutex serial;                   // held by each of the owner's callbacks
//   InlineCallbackQueue queue(serial, &ordinary);  // ordinary: the queue a spinner serves
//   ros::NodeHandle node; node.setCallbackQueue(&queue); node.subscribe(...);
//
// Rules, which keep it free of deadlocks and of reordering:
// - The mutex is only tried (never waited for) on the delivering thread; a callback queued
//   instead takes it, waiting, on the spinner thread, which holds nothing else. Every other
//   callback of the owner (timers, services) must take the same mutex, so the owner still
//   runs one callback at a time.
// - Messages stay in the order they were delivered, within a subscription (each call takes the
//   oldest message waiting) and across the owner's subscriptions: while any callback waits on
//   the ordinary queue, a new one is queued behind it instead of running inline.
// - A callback run inline runs under roscpp's locks of the delivering publication: it must not
//   wait for a lock whose holder may publish, and must not publish on a topic whose delivery
//   leads back to the same subscription.
// - A message from another process is delivered by roscpp's network thread; inline, the
//   callback then runs there (and delays the process's other network input by its duration).
#pragma once

#include <ros/callback_queue_interface.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>

namespace adr_imitation::ros_common {

class InlineCallbackQueue : public ros::CallbackQueueInterface {
 public:
  /// `serial`: the owner's mutex, held by each of its callbacks; `ordinary`: where callbacks go
  /// when `serial` is busy (must outlive this queue).
  InlineCallbackQueue(std::recursive_mutex& serial, ros::CallbackQueueInterface* ordinary);

  /// Runs `callback` now if `serial` can be taken without waiting, else queues it on the
  /// ordinary queue wrapped so that it takes `serial` when it runs there.
  void addCallback(const ros::CallbackInterfacePtr& callback, std::uint64_t owner_id) override;
  /// Removes the owner's callbacks queued on the ordinary queue.
  void removeByID(std::uint64_t owner_id) override;

  /// Callbacks run inline, and handed to the ordinary queue, so far.
  std::uint64_t inline_calls() const { return inline_calls_.load(std::memory_order_relaxed); }
  std::uint64_t queued_calls() const { return queued_calls_.load(std::memory_order_relaxed); }

 private:
  std::recursive_mutex& serial_;
  ros::CallbackQueueInterface* ordinary_;
  std::atomic<std::uint64_t> inline_calls_{0}, queued_calls_{0};
  // callbacks handed to the ordinary queue and not yet dropped by it (shared with them: the
  // ordinary queue may drop one after this queue is gone)
  std::shared_ptr<std::atomic<std::int64_t>> waiting_;
};

}  // namespace adr_imitation::ros_common
