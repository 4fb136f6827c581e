// Real-time scheduling for a control path, without ROS: SCHED_FIFO for the calling thread,
// locked memory, a pre-faulted stack and a priority-inheriting mutex. What the process may do
// is checked first, and a refusal is worded with its cause (the capability or the limit to
// grant), so that a node can say so by name at start-up.
//
//   RealtimeStatus status = prepare_realtime(50);   // start-up: permission + mlockall
//   if (!status.ok()) fail_or_warn(status.message());
//   ...
//   make_current_thread_fifo(50);                   // on each thread of the control path
//   prefault_stack();
//
// On a kernel without PREEMPT_RT this bounds the wait for a CPU behind normal-priority load;
// it does not bound interrupts, softirqs or the kernel's own non-preemptible sections.
#pragma once

#include <cstddef>
#include <mutex>
#include <string>

namespace adr_imitation::serve {

/// Bytes of stack prefault_stack() touches by default.
inline constexpr std::size_t kPrefaultStackBytes = 256 * 1024;

/// The outcome of prepare_realtime(): each part, and why a part is missing.
struct RealtimeStatus {
  bool scheduling = false;                     ///< SCHED_FIFO at the priority is permitted
  bool memory_locked = false;                  ///< mlockall(MCL_CURRENT | MCL_FUTURE) is in force
  std::string scheduling_error, memory_error;  ///< "" where the part is there

  bool ok() const { return scheduling && memory_locked; }
  /// The errors joined ("" when ok()).
  std::string message() const;
};

/// "" when threads of this process may run SCHED_FIFO at `priority` (tried on a short-lived
/// thread of its own; the caller's scheduling is untouched). Else why not, e.g. "SCHED_FIFO
/// priority 50 not permitted: the process has no CAP_SYS_NICE and its RLIMIT_RTPRIO is 0
/// (grant rtprio in /etc/security/limits.conf, or the capability)".
std::string check_fifo_permission(int priority);

/// "" when the memory can be locked, tried with mlockall(MCL_CURRENT | MCL_FUTURE) (which then
/// stays in force). Without CAP_IPC_LOCK and an unlimited RLIMIT_MEMLOCK nothing is tried:
/// MCL_FUTURE under a finite limit would make later allocations fail.
std::string lock_memory();

/// The start-up of a real-time path: check_fifo_permission(priority), then, when that is
/// permitted, lock_memory() (locked memory is of no use to a path at normal priority).
RealtimeStatus prepare_realtime(int priority);

/// Switches the calling thread to SCHED_FIFO at `priority`, unless it already runs SCHED_FIFO
/// or SCHED_RR at that priority or above (never lowers it). "" on success, else the reason.
std::string make_current_thread_fifo(int priority);

/// Touches `bytes` of the calling thread's stack, so that its pages are mapped (and, with
/// locked memory, resident) before the first real-time call.
void prefault_stack(std::size_t bytes = kPrefaultStackBytes);

/// The calling thread's policy and priority: "SCHED_FIFO 50", "SCHED_OTHER".
std::string describe_current_thread_scheduling();

/// Gives the calling thread a name (at most 15 characters; shown by top -H, /proc/.../comm).
void name_current_thread(const char* name);

/// Re-initialises `mutex` as a recursive, priority-inheriting pthread mutex: a normal-priority
/// thread that holds it runs at the priority of a real-time thread waiting for it. Only before
/// the mutex is used for the first time. False when the system refuses it (it stays as it was).
bool make_priority_inheriting(std::recursive_mutex& mutex);

/// VmLck of /proc/self/status in kB (memory locked by this process); -1 when unreadable.
long locked_memory_kb();

}  // namespace adr_imitation::serve
