// A node of the package started by a rostest with arguments of its own (`__name:=NAME`,
// `_param:=value`), its stdout and stderr in one file: for the cases that check how a node
// starts (a refused parameter, its exit code, what it logs).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <ros/master.h>
#include <ros/network.h>
#include <ros/this_node.h>
#include <ros/time.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace adr_imitation::test_support {

class NodeProcess {
 public:
  /// Starts `binary` with `args`; its output goes to `output_path`. ROS_INFO lines reach the
  /// file as they are logged (ROSCONSOLE_STDOUT_LINE_BUFFERED), not only at exit, and every
  /// line has rosconsole's default form "[ WARN] [TIME]: MESSAGE" (ROSCONSOLE_FORMAT).
  NodeProcess(const std::string& binary, const std::vector<std::string>& args,
              const std::string& output_path)
      : output_(output_path) {
    setenv("ROSCONSOLE_STDOUT_LINE_BUFFERED", "1", 1);
    setenv("ROSCONSOLE_FORMAT", "[${severity}] [${time}]: ${message}", 1);
    std::vector<std::string> argv_text = {binary};
    argv_text.insert(argv_text.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& arg : argv_text)
      argv.push_back(arg.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, output_.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    if (posix_spawn(&pid_, argv[0], &actions, nullptr, argv.data(), environ) != 0)
      pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  NodeProcess(const NodeProcess&) = delete;
  NodeProcess& operator=(const NodeProcess&) = delete;
  ~NodeProcess() { stop(); }

  /// True while the process runs (it has not ended by itself or been stopped).
  bool running() { return wait_exit(0.0) == -1 && pid_ > 0; }

  /// Waits up to `seconds` for the process to end by itself; its exit code, or -1 if it runs on.
  int wait_exit(double seconds) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (pid_ > 0) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return exit_code_;
      }
      if (ros::WallTime::now() >= end)
        break;
      ros::WallDuration(0.02).sleep();
    }
    return pid_ > 0 ? -1 : exit_code_;
  }

  /// SIGINT (as Ctrl-C), then SIGKILL after 10 s.
  void stop() {
    if (pid_ <= 0)
      return;
    kill(pid_, SIGINT);
    if (wait_exit(10.0) == -1) {
      kill(pid_, SIGKILL);
      wait_exit(5.0);
    }
  }

  std::string output() const {
    std::ifstream file(output_);
    std::ostringstream text;
    text << file.rdbuf();
    return text.str();
  }

 private:
  pid_t pid_ = -1;
  int exit_code_ = -1;
  std::string output_;
};

/// The text of the log lines of `output` that contain `text`, each without its rosconsole
/// prefix ("[ WARN] [1700000000.123]: ") and colour codes: "adr sim: unknown parameter ...".
inline std::vector<std::string> log_messages(const std::string& output, const std::string& text) {
  std::vector<std::string> messages;
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    // colour codes: ESC [ ... m
    std::string plain;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '\033') {
        const std::size_t end = line.find('m', i);
        if (end == std::string::npos)
          break;
        i = end;
        continue;
      }
      plain += line[i];
    }
    if (plain.find(text) == std::string::npos)
      continue;
    const std::size_t prefix = plain.find("]: ");
    messages.push_back(prefix == std::string::npos ? plain : plain.substr(prefix + 3));
  }
  return messages;
}

/// The process id of a running node, asked through its slave API (getPid); -1 when the master
/// does not know it or the node does not answer. With `wait_for_master` the lookup waits for the
/// master to come up; without, a missing master is a -1 at once (for polling).
inline int node_pid(const std::string& node, bool wait_for_master = true) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, wait_for_master))
    return -1;
  std::string host;
  std::uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port))
    return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue pid_args, pid_result;
  pid_args[0] = ros::this_node::getName();
  if (!client.execute("getPid", pid_args, pid_result) || pid_result.size() < 3)
    return -1;
  return static_cast<int>(pid_result[2]);
}

}  // namespace adr_imitation::test_support
