#include "adr_imitation/serve/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>
#include <type_traits>

namespace adr_imitation::serve {

namespace {

constexpr int kCapIpcLock = 14;
constexpr int kCapSysNice = 23;

// a line "Name:\tvalue" of /proc/self/status, "" when absent
std::string status_field(const std::string& name) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.compare(0, name.size() + 1, name + ":") == 0)
      return line.substr(name.size() + 1);
  }
  return "";
}

bool has_capability(int capability) {
  const std::string effective = status_field("CapEff");
  if (effective.empty())
    return false;
  const std::uint64_t bits = std::stoull(effective, nullptr, 16);
  return (bits >> capability) & 1u;
}

std::string limit_text(rlim_t value) {
  return value == RLIM_INFINITY ? std::string("unlimited") : std::to_string(value);
}

// why SCHED_FIFO at `priority` was refused with `error`
std::string explain_fifo_refusal(int priority, int error) {
  std::ostringstream text;
  text << "SCHED_FIFO priority " << priority << " not permitted (" << std::strerror(error) << "): ";
  rlimit rtprio{};
  getrlimit(RLIMIT_RTPRIO, &rtprio);
  if (!has_capability(kCapSysNice)) {
    text << "the process has no CAP_SYS_NICE and its RLIMIT_RTPRIO is "
         << limit_text(rtprio.rlim_cur)
         << " (grant rtprio in /etc/security/limits.conf, e.g. '@realtime - rtprio 98', or the "
            "capability: setcap cap_sys_nice+ep on the executable)";
  } else {
    text << "refused although the process has CAP_SYS_NICE (RLIMIT_RTPRIO "
         << limit_text(rtprio.rlim_cur)
         << "): a cgroup without real-time runtime (cpu.rt_runtime_us 0)?";
  }
  return text.str();
}

std::string check_priority_range(int priority) {
  const int low = sched_get_priority_min(SCHED_FIFO), high = sched_get_priority_max(SCHED_FIFO);
  if (priority >= low && priority <= high)
    return "";
  return "SCHED_FIFO priority must be " + std::to_string(low) + ".." + std::to_string(high) +
         ", got " + std::to_string(priority);
}

}  // namespace

std::string RealtimeStatus::message() const {
  if (scheduling_error.empty() || memory_error.empty())
    return scheduling_error + memory_error;
  return scheduling_error + "; " + memory_error;
}

std::string check_fifo_permission(int priority) {
  if (std::string range = check_priority_range(priority); !range.empty())
    return range;
  int error = 0;
  // on a thread of its own: the caller's scheduling stays as it is
  std::thread trial([&] {
    sched_param param{};
    param.sched_priority = priority;
    error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  });
  trial.join();
  return error == 0 ? std::string() : explain_fifo_refusal(priority, error);
}

std::string lock_memory() {
  rlimit memlock{};
  getrlimit(RLIMIT_MEMLOCK, &memlock);
  if (!has_capability(kCapIpcLock) && memlock.rlim_cur != RLIM_INFINITY) {
    return "memory not locked: the process has no CAP_IPC_LOCK and its RLIMIT_MEMLOCK is " +
           std::to_string(memlock.rlim_cur / 1024) +
           " KiB (set 'memlock unlimited' in /etc/security/limits.conf, or the capability)";
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    return std::string("memory not locked: mlockall failed (") + std::strerror(errno) + ")";
  return "";
}

RealtimeStatus prepare_realtime(int priority) {
  RealtimeStatus status;
  status.scheduling_error = check_fifo_permission(priority);
  status.scheduling = status.scheduling_error.empty();
  if (!status.scheduling)
    return status;
  status.memory_error = lock_memory();
  status.memory_locked = status.memory_error.empty();
  return status;
}

std::string make_current_thread_fifo(int priority) {
  if (std::string range = check_priority_range(priority); !range.empty())
    return range;
  int policy = SCHED_OTHER;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &policy, &param);
  if ((policy == SCHED_FIFO || policy == SCHED_RR) && param.sched_priority >= priority)
    return "";
  param.sched_priority = priority;
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  return error == 0 ? std::string() : explain_fifo_refusal(priority, error);
}

void prefault_stack(std::size_t bytes) {
  // a volatile buffer, written page by page: the compiler keeps it
  constexpr std::size_t kPage = 4096;
  volatile char* stack = static_cast<volatile char*>(__builtin_alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += kPage)
    stack[i] = 0;
}

std::string describe_current_thread_scheduling() {
  int policy = SCHED_OTHER;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &policy, &param);
  switch (policy) {
    case SCHED_FIFO:
      return "SCHED_FIFO " + std::to_string(param.sched_priority);
    case SCHED_RR:
      return "SCHED_RR " + std::to_string(param.sched_priority);
    case SCHED_BATCH:
      return "SCHED_BATCH";
    case SCHED_IDLE:
      return "SCHED_IDLE";
    default:
      return "SCHED_OTHER";
  }
}

void name_current_thread(const char* name) {
  char text[16];
  std::strncpy(text, name, sizeof(text) - 1);
  text[sizeof(text) - 1] = '\0';
  pthread_setname_np(pthread_self(), text);
}

bool make_priority_inheriting(std::recursive_mutex& mutex) {
  static_assert(std::is_same_v<std::recursive_mutex::native_handle_type, pthread_mutex_t*>,
                "std::recursive_mutex is not a pthread mutex here");
  pthread_mutexattr_t attributes;
  pthread_mutexattr_init(&attributes);
  pthread_mutexattr_settype(&attributes, PTHREAD_MUTEX_RECURSIVE);
  const bool inherit = pthread_mutexattr_setprotocol(&attributes, PTHREAD_PRIO_INHERIT) == 0;
  // glibc checks the attributes (priority inheritance supported) before it writes the mutex
  const bool ok = inherit && pthread_mutex_init(mutex.native_handle(), &attributes) == 0;
  pthread_mutexattr_destroy(&attributes);
  return ok;
}

long locked_memory_kb() {
  const std::string value = status_field("VmLck");
  if (value.empty())
    return -1;
  return std::stol(value);
}

}  // namespace adr_imitation::serve
