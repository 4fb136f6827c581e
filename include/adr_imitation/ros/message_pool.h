// Messages published by shared pointer without an allocation per message. roscpp hands a
// message published as a boost::shared_ptr to subscribers in the same process (nodelets of one
// manager) as that pointer, without serialising it, and serialises it once for subscribers in
// other processes. The message must not change once published, so each publication needs a
// message nobody holds any more: the pool keeps a few and hands out one whose only owner is the
// pool (a subscriber still holding the previous ones keeps those).
//
//   MessagePool<adr_imitation::Action> pool;
//   boost::shared_ptr<adr_imitation::Action>& msg = pool.next();  // fill it ...
//   publisher.publish(msg);                                          // ... then publish it
#pragma once

#include <boost/make_shared.hpp>
#include <boost/shared_ptr.hpp>

#include <cstddef>
#include <vector>

namespace adr_imitation::ros_common {

template <typename Message>
class MessagePool {
 public:
  /// `size` messages allocated up front.
  explicit MessagePool(std::size_t size = 4) {
    for (std::size_t i = 0; i < size; ++i)
      messages_.push_back(boost::make_shared<Message>());
  }

  /// A message only the pool holds, with the contents it had when it was last published (its
  /// arrays keep their capacity, so refilling them does not allocate). When every message is
  /// still held elsewhere, a new one (the pool grows up to kMaxSize, then stops keeping them).
  boost::shared_ptr<Message>& next() {
    for (std::size_t k = 0; k < messages_.size(); ++k) {
      cursor_ = (cursor_ + 1) % messages_.size();
      if (messages_[cursor_].use_count() == 1)
        return messages_[cursor_];
    }
    if (messages_.size() < kMaxSize) {
      messages_.push_back(boost::make_shared<Message>());
      cursor_ = messages_.size() - 1;
      return messages_.back();
    }
    overflow_ = boost::make_shared<Message>();
    return overflow_;
  }

  std::size_t size() const { return messages_.size(); }

 private:
  static constexpr std::size_t kMaxSize = 64;
  std::vector<boost::shared_ptr<Message>> messages_;
  boost::shared_ptr<Message> overflow_;
  std::size_t cursor_ = 0;
};

}  // namespace adr_imitation::ros_common
