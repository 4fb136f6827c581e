#include "adr_imitation/ros/inline_callback_queue.h"

#include <boost/make_shared.hpp>

namespace adr_imitation::ros_common {

namespace {
// A callback handed to the ordinary queue: it takes the owner's mutex when it runs there.
class SerialCallback : public ros::CallbackInterface {
 public:
  SerialCallback(ros::CallbackInterfacePtr callback, std::recursive_mutex& serial)
      : callback_(std::move(callback)), serial_(serial) {}
  CallResult call() override {
    std::lock_guard<std::recursive_mutex> lock(serial_);
    return callback_->call();
  }
  bool ready() override { return callback_->ready(); }

 private:
  ros::CallbackInterfacePtr callback_;
  std::recursive_mutex& serial_;
};
}  // namespace

InlineCallbackQueue::InlineCallbackQueue(std::recursive_mutex& serial,
                                         ros::CallbackQueueInterface* ordinary)
    : serial_(serial), ordinary_(ordinary) {}

void InlineCallbackQueue::addCallback(const ros::CallbackInterfacePtr& callback,
                                      std::uint64_t owner_id) {
  {
    std::unique_lock<std::recursive_mutex> lock(serial_, std::try_to_lock);
    // TryAgain (the subscription's previous call still runs in another thread) or Invalid
    // (unsubscribed meanwhile): the ordinary queue deals with it as it always does
    if (lock.owns_lock() && callback->ready() &&
        callback->call() == ros::CallbackInterface::Success) {
      inline_calls_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
  queued_calls_.fetch_add(1, std::memory_order_relaxed);
  ordinary_->addCallback(boost::make_shared<SerialCallback>(callback, serial_), owner_id);
}

void InlineCallbackQueue::removeByID(std::uint64_t owner_id) {
  ordinary_->removeByID(owner_id);
}

}  // namespace adr_imitation::ros_common
