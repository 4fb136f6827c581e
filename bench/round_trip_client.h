// The client side of the round-trip benchmarks: publishes observations in one namespace (by
// shared pointer from a pool, so an answerer in the same process gets them without
// serialisation), waits for each answer (one in flight) and records the round trips. With the
// answerer's pid it also measures the CPU time the answerer spends per observation (all its
// threads, /proc/<pid>/task/*/schedstat). With `inline_answers` the answer is handled in the
// thread that delivers it (ros_common::InlineCallbackQueue): from an answerer in this process
// inside the observation's publish() call, as the simulator nodelet does with
// ~inline_callbacks; from another process on roscpp's network thread.
#pragma once

#include <adr_imitation/Action.h>
#include <adr_imitation/Observation.h>
#include <dirent.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "adr_imitation/ros/inline_callback_queue.h"
#include "adr_imitation/ros/message_pool.h"
#include "timing.h"

namespace adr_imitation::bench {

/// CPU time (s) of every thread of a process.
inline double cpu_seconds(pid_t pid) {
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* tasks = opendir(dir.c_str());
  if (tasks == nullptr)
    return 0.0;
  double total = 0.0;
  while (const dirent* entry = readdir(tasks)) {
    if (entry->d_name[0] == '.')
      continue;
    std::ifstream stat(dir + "/" + entry->d_name + "/schedstat");
    double on_cpu_ns = 0.0;
    if (stat >> on_cpu_ns)
      total += on_cpu_ns * 1e-9;
  }
  closedir(tasks);
  return total;
}

class RoundTripClient {
 public:
  /// Talks to adr/observation and adr/action under /`name`; `pid` 0: no CPU measurement.
  RoundTripClient(const std::string& name, int state_dim, pid_t pid = 0,
                  bool inline_answers = false)
      : name_(name), pid_(pid), state_dim_(state_dim), node_("/" + name) {
    pub_ = node_.advertise<adr_imitation::Observation>("adr/observation", 10);
    ros::NodeHandle answers(node_);
    if (inline_answers)
      answers.setCallbackQueue(&inline_queue_);
    sub_ = answers.subscribe("adr/action", 10, &RoundTripClient::on_action, this,
                             ros::TransportHints().tcpNoDelay());
  }
  bool connected() const { return pub_.getNumSubscribers() > 0 && sub_.getNumPublishers() > 0; }
  const std::string& name() const { return name_; }

  /// `count` observations near `state`, one in flight; an answer missing after 1 s is counted.
  void run_block(int count, const Eigen::VectorXd& state) {
    const double cpu_before = pid_ > 0 ? cpu_seconds(pid_) : 0.0;
    for (int i = 0; i < count; ++i) {
      const std::uint32_t id = ++sent_;
      boost::shared_ptr<adr_imitation::Observation>& msg = pool_.next();
      msg->header.stamp = ros::Time(1.0 + 1e-6 * id);
      msg->data.resize(state_dim_);
      for (int k = 0; k < state_dim_; ++k)
        msg->data[k] = state(k) + 1e-4 * (id % 100);
      const double start = now_seconds();
      pub_.publish(msg);
      std::unique_lock<std::mutex> lock(mutex_);
      if (cv_.wait_for(lock, std::chrono::seconds(1), [&] { return answered_ >= id; }))
        round_trips_us_.push_back((arrival_ - start) * 1e6);
      else
        ++missed_;
    }
    if (pid_ > 0)
      cpu_ += cpu_seconds(pid_) - cpu_before;
    observations_ += count;
  }

  void reset() {
    round_trips_us_.clear();
    missed_ = 0;
    cpu_ = 0.0;
    observations_ = 0;
  }
  const std::vector<double>& round_trips() const { return round_trips_us_; }
  int missed() const { return missed_; }
  double cpu_per_observation_us() const {
    return observations_ > 0 ? cpu_ / observations_ * 1e6 : 0.0;
  }

 private:
  void on_action(const adr_imitation::Action::ConstPtr& msg) {
    const double t = now_seconds();
    const auto id =
        static_cast<std::uint32_t>(std::llround((msg->observation_stamp.toSec() - 1.0) * 1e6));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (id > answered_) {
        answered_ = id;
        arrival_ = t;
      }
    }
    cv_.notify_one();
  }

  std::recursive_mutex serial_;
  ros_common::InlineCallbackQueue inline_queue_{serial_, ros::getGlobalCallbackQueue()};
  std::string name_;
  pid_t pid_;
  int state_dim_;
  ros::NodeHandle node_;
  ros::Publisher pub_;
  ros::Subscriber sub_;
  ros_common::MessagePool<adr_imitation::Observation> pool_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::uint32_t sent_ = 0, answered_ = 0;
  double arrival_ = 0.0;
  std::vector<double> round_trips_us_;
  int missed_ = 0;
  double cpu_ = 0.0;
  int observations_ = 0;
};

/// Round trips per block of the interleaved measurement.
inline constexpr int kBlockSize = 250;

/// Warms every client up (200 round trips, then reset()), then runs `observations` round
/// trips with each, interleaved in blocks of kBlockSize so that a drift of the machine hits
/// all of them alike. `after_blocks(done, count)`, when given, runs after each round of blocks
/// (`done` round trips before it, `count` in it): another measurement in the same blocks.
inline void run_interleaved(const std::vector<RoundTripClient*>& clients, int observations,
                            const Eigen::VectorXd& state,
                            const std::function<void(int done, int count)>& after_blocks = {}) {
  for (RoundTripClient* c : clients) {
    c->run_block(200, state);
    c->reset();
  }
  for (int done = 0; done < observations; done += kBlockSize) {
    const int count = std::min(kBlockSize, observations - done);
    for (RoundTripClient* c : clients)
      c->run_block(count, state);
    if (after_blocks)
      after_blocks(done, count);
  }
}

/// True once every client is connected (up to 15 s).
inline bool wait_connected(const std::vector<RoundTripClient*>& clients) {
  for (int i = 0; i < 300; ++i) {
    if (std::all_of(clients.begin(), clients.end(),
                    [](const RoundTripClient* c) { return c->connected(); }))
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

}  // namespace adr_imitation::bench
