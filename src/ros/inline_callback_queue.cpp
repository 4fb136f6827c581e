#include "adr_imitation/ros/inline_callback_queue.h"

#include <boost/make_shared.hpp>

namespace adr_imitation::ros_common {

namespace {
// A callback handed to the ordinary queue: it takes the owner's mutex when it runs there. It
// counts as waiting from being queued until it starts to run (or is dropped unrun); a callback
// that runs holds the owner's mutex, so a later one cannot overtake it anyway, and one
// delivered from inside it (a nested publication) may run inline.
class SerialCallback : public ros::CallbackInterface {
 public:
  SerialCallback(ros::CallbackInterfacePtr callback, std::recursive_mutex& serial,
                 std::shared_ptr<std::atomic<std::int64_t>> waiting)
      : callback_(std::move(callback)), serial_(serial), waiting_(std::move(waiting)) {
    waiting_->fetch_add(1, std::memory_order_acq_rel);
  }
  ~SerialCallback() override {
    if (counted_)
      waiting_->fetch_sub(1, std::memory_order_acq_rel);
  }
  CallResult call() override {
    std::lock_guard<std::recursive_mutex> lock(serial_);
    if (counted_) {
      waiting_->fetch_sub(1, std::memory_order_acq_rel);
      counted_ = false;
    }
    const CallResult result = callback_->call();
    if (result == TryAgain) {  // back on the ordinary queue: waiting again
      waiting_->fetch_add(1, std::memory_order_acq_rel);
      counted_ = true;
    }
    return result;
  }
  bool ready() override { return callback_->ready(); }

 private:
  ros::CallbackInterfacePtr callback_;
  std::recursive_mutex& serial_;
  std::shared_ptr<std::atomic<std::int64_t>> waiting_;
  bool counted_ = true;
};
}  // namespace

InlineCallbackQueue::InlineCallbackQueue(std::recursive_mutex& serial,
                                         ros::CallbackQueueInterface* ordinary)
    : serial_(serial),
      ordinary_(ordinary),
      waiting_(std::make_shared<std::atomic<std::int64_t>>(0)) {}

void InlineCallbackQueue::addCallback(const ros::CallbackInterfacePtr& callback,
                                      std::uint64_t owner_id) {
  // while an earlier callback waits on the ordinary queue this one waits behind it: a message
  // of one subscription must not overtake another subscription's earlier message (a data-spec
  // composer would pair an observation with the previous step's joint states)
  if (waiting_->load(std::memory_order_acquire) == 0) {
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
  ordinary_->addCallback(boost::make_shared<SerialCallback>(callback, serial_, waiting_), owner_id);
}

void InlineCallbackQueue::removeByID(std::uint64_t owner_id) {
  ordinary_->removeByID(owner_id);
}

}  // namespace adr_imitation::ros_common
