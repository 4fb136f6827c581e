// serve/realtime.h: what can be tested without losing a privilege (the refusals of a process
// without CAP_SYS_NICE are the rostest serve_realtime's): the priority range, the switch of one
// thread and only that one, raise-only, the priority-inheriting mutex, the stack prefault.
#include "adr_imitation/serve/realtime.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>

namespace adr_imitation::serve {
namespace {

// `work` on a thread of its own (a fresh thread at the test process's scheduling)
template <typename Work>
void on_new_thread(Work work) {
  std::thread thread(work);
  thread.join();
}

TEST(Realtime, PrioritiesOutsideTheRangeAreRefusedWithTheRange) {
  EXPECT_NE(check_fifo_permission(0).find("SCHED_FIFO priority must be 1..99, got 0"),
            std::string::npos)
      << check_fifo_permission(0);
  EXPECT_NE(check_fifo_permission(100).find("got 100"), std::string::npos);
  on_new_thread([] { EXPECT_NE(make_current_thread_fifo(-1), ""); });
}

TEST(Realtime, ThePermissionCheckLeavesTheCallerAsItWas) {
  const std::string before = describe_current_thread_scheduling();
  check_fifo_permission(10);
  EXPECT_EQ(describe_current_thread_scheduling(), before);
}

TEST(Realtime, OneThreadSwitchesAndNeverLowersItsPriority) {
  if (const std::string refused = check_fifo_permission(20); !refused.empty())
    GTEST_SKIP() << "this process may not use SCHED_FIFO: " << refused;
  const std::string caller = describe_current_thread_scheduling();
  on_new_thread([] {
    EXPECT_EQ(make_current_thread_fifo(10), "");
    EXPECT_EQ(describe_current_thread_scheduling(), "SCHED_FIFO 10");
    EXPECT_EQ(make_current_thread_fifo(20), "");
    EXPECT_EQ(describe_current_thread_scheduling(), "SCHED_FIFO 20");
    EXPECT_EQ(make_current_thread_fifo(5), "");  // raise only
    EXPECT_EQ(describe_current_thread_scheduling(), "SCHED_FIFO 20");
    prefault_stack();
  });
  EXPECT_EQ(describe_current_thread_scheduling(), caller) << "only the calling thread switches";
}

TEST(Realtime, APriorityInheritingMutexStaysRecursiveAndExclusive) {
  std::recursive_mutex mutex;
  ASSERT_TRUE(make_priority_inheriting(mutex));
  mutex.lock();
  mutex.lock();
  bool taken_elsewhere = true;
  on_new_thread([&] {
    taken_elsewhere = mutex.try_lock();
    if (taken_elsewhere)
      mutex.unlock();
  });
  EXPECT_FALSE(taken_elsewhere);
  mutex.unlock();
  mutex.unlock();
  on_new_thread([&] {
    taken_elsewhere = mutex.try_lock();
    if (taken_elsewhere)
      mutex.unlock();
  });
  EXPECT_TRUE(taken_elsewhere);
}

TEST(Realtime, StatusJoinsTheMissingParts) {
  RealtimeStatus status;
  status.scheduling_error = "no FIFO";
  status.memory_error = "no lock";
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "no FIFO; no lock");
  status.memory_error.clear();
  EXPECT_EQ(status.message(), "no FIFO");
  EXPECT_GE(locked_memory_kb(), 0);
  on_new_thread([] { prefault_stack(64 * 1024); });
}

}  // namespace
}  // namespace adr_imitation::serve
