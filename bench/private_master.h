// The ROS benchmarks' private master: a roscore on its own port (never the default 11311, so a
// running system's master is neither used nor disturbed),
// with this process pointed at it and initialised as a node.
#pragma once

#include <ros/ros.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "process_group.h"

namespace adr_imitation::bench {

/// Starts roscore on a port derived from the pid, sets ROS_MASTER_URI / ROS_HOSTNAME / PATH
/// (Debian's python first) and calls ros::init(`node_name`). Returns the roscore's process group
/// (stop it with stop_group), or -1 after printing why when the master did not come up.
inline pid_t start_private_master(int argc, char** argv, const char* node_name) {
  const std::string port = std::to_string(20000 + getpid() % 20000);
  setenv("ROS_MASTER_URI", ("http://localhost:" + port).c_str(), 1);
  setenv("ROS_HOSTNAME", "localhost", 1);
  const std::string path = std::string("/usr/sbin:/usr/bin:/sbin:/bin:") + getenv("PATH");
  setenv("PATH", path.c_str(), 1);
  const pid_t roscore = spawn({"/usr/bin/roscore", "-p", port});
  ros::init(argc, argv, node_name, ros::init_options::NoSigintHandler);
  for (int i = 0; i < 100; ++i) {
    if (ros::master::check())
      return roscore;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::printf("roscore on port %s did not come up\n", port.c_str());
  stop_group(roscore);
  return -1;
}

}  // namespace adr_imitation::bench
