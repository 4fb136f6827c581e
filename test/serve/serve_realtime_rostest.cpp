// rostests of ~realtime_priority, read from /proc as `ps -L -o comm,cls,rtprio,ni` would:
//   - with the permission: the control thread ("adr_act") and roscpp's network thread
//     ("ros_poll") run SCHED_FIFO at the priority, the loader ("adr_loader") and the OOD
//     worker (nice 19) and every other thread do not, VmLck is above zero, diagnostics say so;
//     as a node, and in a nodelet manager (the manager's threads);
//   - without it (CAP_SYS_NICE dropped from the bounding set, RLIMIT_RTPRIO 0): with
//     ~realtime_required the node exits 1 naming the parameter and the missing permission;
//     with ~realtime_required false it serves at normal priority and says so;
//   - the simulator's real-time loop ("adr_sim_loop") SCHED_FIFO with ~realtime_priority, and
//     its refusal without the permission.
#include <dirent.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <ros/network.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include "../common/node_process.h"
#include "adr_imitation/serve/realtime.h"
#include "serve_client.h"

namespace adr_imitation {
namespace {

using namespace serve_test;
using test_support::node_pid;

constexpr int kPriority = 40;  // serve_realtime.test's

// one thread of a process as /proc/<pid>/task/<tid>/stat shows it
struct ThreadInfo {
  std::string name;
  int policy = -1;  // 0 SCHED_OTHER, 1 SCHED_FIFO, 2 SCHED_RR, ...
  int rt_priority = 0;
  int nice = 0;
};

std::vector<ThreadInfo> threads_of(int pid) {
  std::vector<ThreadInfo> threads;
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* tasks = opendir(dir.c_str());
  if (tasks == nullptr)
    return threads;
  while (const dirent* entry = readdir(tasks)) {
    if (entry->d_name[0] == '.')
      continue;
    const std::string stat = read_text(dir + "/" + entry->d_name + "/stat");
    // the fields after "(comm)": state is field 3, nice 19, rt_priority 40, policy 41
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos)
      continue;
    std::istringstream fields(stat.substr(close + 2));
    std::vector<std::string> values;
    for (std::string value; fields >> value;)
      values.push_back(value);
    if (values.size() < 39)
      continue;
    ThreadInfo info;
    info.name = stat.substr(stat.find('(') + 1, close - stat.find('(') - 1);
    info.nice = std::stoi(values[19 - 3]);
    info.rt_priority = std::stoi(values[40 - 3]);
    info.policy = std::stoi(values[41 - 3]);
    threads.push_back(info);
  }
  closedir(tasks);
  return threads;
}

std::string describe(const std::vector<ThreadInfo>& threads) {
  std::ostringstream text;
  for (const ThreadInfo& t : threads)
    text << "  " << t.name << ": policy " << t.policy << ", rtprio " << t.rt_priority << ", nice "
         << t.nice << "\n";
  return text.str();
}

long locked_kb(int pid) {
  std::istringstream status(read_text("/proc/" + std::to_string(pid) + "/status"));
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmLck:", 0) == 0)
      return std::stol(line.substr(6));
  }
  return -1;
}

// the server's process: the manager's in a nodelet test, else the node's
int server_pid() {
  const int manager = node_pid("/adr_test_manager", false);
  return manager > 0 ? manager : node_pid("/policy_server", false);
}

// launch: serve_realtime.test (a node, or a nodelet with inline callbacks)
TEST(ServeRealtime, ActPathIsFifoLoaderAndOodAreNot) {
  if (const std::string refused = serve::check_fifo_permission(kPriority); !refused.empty())
    GTEST_SKIP() << "this machine does not permit SCHED_FIFO: " << refused;
  Client client;
  ASSERT_TRUE(client.load(models().a_path).success);
  const Eigen::VectorXd state = typical_state(models().a);
  for (int k = 0; k < 50; ++k)
    expect_near(client.ask(state), infer(models().a, state));
  const int pid = server_pid();
  ASSERT_GT(pid, 0);

  std::vector<ThreadInfo> threads;
  // the network thread switches itself at its next poll (within 100 ms)
  EXPECT_TRUE(wait_for(
      [&] {
        threads = threads_of(pid);
        int fifo = 0;
        for (const ThreadInfo& t : threads)
          fifo += (t.name == "adr_act" || t.name == "ros_poll") && t.policy == 1 &&
                  t.rt_priority == kPriority;
        return fifo == 2;
      },
      5.0))
      << "adr_act and ros_poll not both SCHED_FIFO " << kPriority << ":\n"
      << describe(threads);
  int loaders = 0, ood_workers = 0;
  for (const ThreadInfo& t : threads) {
    if (t.name == "adr_act" || t.name == "ros_poll")
      continue;
    // everything else at normal priority: the loader, the OOD worker, spinners, rosout, xmlrpc
    EXPECT_EQ(t.policy, 0) << t.name << " is not SCHED_OTHER:\n" << describe(threads);
    loaders += t.name == "adr_loader";
    ood_workers += t.nice == 19;
  }
  EXPECT_EQ(loaders, 1) << describe(threads);
  EXPECT_EQ(ood_workers, 1) << describe(threads);
  EXPECT_GT(locked_kb(pid), 0) << "VmLck of " << pid;
  client.wait_for_diagnostic("real time", "SCHED_FIFO 40, memory locked");
}

// the command that starts the server without the permission: CAP_SYS_NICE out of the bounding
// set (root), RLIMIT_RTPRIO 0
std::vector<std::string> without_permission(const std::vector<std::string>& args) {
  std::vector<std::string> command;
  if (geteuid() == 0)
    command = {"--bounding-set=-sys_nice", "/usr/bin/prlimit", "--rtprio=0"};
  else
    command = {"--rtprio=0"};
  command.push_back(POLICY_SERVER_BIN);
  command.insert(command.end(), args.begin(), args.end());
  return command;
}
const char* without_permission_binary() {
  return geteuid() == 0 ? "/usr/bin/setpriv" : "/usr/bin/prlimit";
}

// launch: no server
TEST(ServeRealtime, WithoutThePermissionTheNodeStopsOrSaysItRunsWithout) {
  if (access("/usr/bin/prlimit", X_OK) != 0 ||
      (geteuid() == 0 && access("/usr/bin/setpriv", X_OK) != 0))
    GTEST_SKIP() << "needs prlimit and setpriv (util-linux)";
  const std::string dir = temp_dir();
  {
    // ~realtime_required (default true): exit code 1, the parameter and the cause named
    test_support::NodeProcess server(
        without_permission_binary(),
        without_permission({"__name:=rt_required", "_realtime_priority:=40"}),
        dir + "/rt_required.log");
    EXPECT_EQ(server.wait_exit(30.0), 1) << server.output();
    const std::string output = server.output();
    for (const char* expected : {"~realtime_priority 40: SCHED_FIFO priority 40 not permitted",
                                 "no CAP_SYS_NICE and its RLIMIT_RTPRIO is 0",
                                 "not starting (~realtime_required true; false runs without it)"}) {
      EXPECT_NE(output.find(expected), std::string::npos) << "expected '" << expected << "' in:\n"
                                                          << output;
    }
  }
  // ~realtime_required false: serves at normal priority, and says so
  test_support::NodeProcess server(
      without_permission_binary(),
      without_permission({"__name:=rt_optional", "_realtime_priority:=40",
                          "_realtime_required:=false", "_diagnostic_period:=0.2"}),
      dir + "/rt_optional.log");
  Client client(false, "", "rt_optional");
  ASSERT_TRUE(client.load(models().a_path).success);
  const Eigen::VectorXd state = typical_state(models().a);
  for (int k = 0; k < 20; ++k)
    expect_near(client.ask(state), infer(models().a, state));
  EXPECT_TRUE(
      wait_for([&] { return client.diagnostic("real time").find("normal priority") == 0; }, 5.0))
      << client.diagnostic("real time");
  const int pid = node_pid("/rt_optional", false);
  ASSERT_GT(pid, 0);
  const std::vector<ThreadInfo> threads = threads_of(pid);
  for (const ThreadInfo& t : threads)
    EXPECT_EQ(t.policy, 0) << t.name << ":\n" << describe(threads);
  const std::vector<std::string> warnings =
      test_support::log_messages(server.output(), "running with normal priority");
  ASSERT_EQ(warnings.size(), 1u) << server.output();
  EXPECT_NE(warnings[0].find("adr policy server: ~realtime_priority 40: SCHED_FIFO priority 40 "
                             "not permitted"),
            std::string::npos)
      << warnings[0];
  EXPECT_NE(warnings[0].find("(~realtime_required false)"), std::string::npos) << warnings[0];
}

// launch: no node (the case starts its simulators)
TEST(ServeRealtime, SimulatorLoopIsFifoAndStopsWithoutThePermission) {
  if (const std::string refused = serve::check_fifo_permission(kPriority); !refused.empty())
    GTEST_SKIP() << "this machine does not permit SCHED_FIFO: " << refused;
  const std::string dir = temp_dir();
  {
    test_support::NodeProcess sim(SIM_NODE_BIN,
                                  {"__name:=rt_sim", "_mode:=realtime", "_tf_every:=0",
                                   "_markers_every:=0", "_realtime_priority:=40"},
                                  dir + "/rt_sim.log");
    int pid = -1;
    std::vector<ThreadInfo> threads;
    EXPECT_TRUE(wait_for(
        [&] {
          pid = node_pid("/rt_sim", false);
          threads = pid > 0 ? threads_of(pid) : std::vector<ThreadInfo>();
          for (const ThreadInfo& t : threads) {
            if (t.name == "adr_sim_loop")
              return t.policy == 1 && t.rt_priority == kPriority;
          }
          return false;
        },
        20.0))
        << "no SCHED_FIFO " << kPriority << " loop thread:\n"
        << describe(threads) << sim.output();
    for (const ThreadInfo& t : threads)
      EXPECT_TRUE(t.name == "adr_sim_loop" || t.policy == 0) << t.name << ":\n"
                                                             << describe(threads);
    EXPECT_GT(locked_kb(pid), 0) << "VmLck of " << pid;
  }
  // without the permission: exit code 1, the parameter named
  std::vector<std::string> args =
      without_permission({"__name:=rt_sim_refused", "_mode:=realtime", "_realtime_priority:=40"});
  std::replace(args.begin(), args.end(), std::string(POLICY_SERVER_BIN), std::string(SIM_NODE_BIN));
  test_support::NodeProcess refused(without_permission_binary(), args, dir + "/rt_sim_refused.log");
  EXPECT_EQ(refused.wait_exit(30.0), 1) << refused.output();
  EXPECT_NE(refused.output().find("adr sim: ~realtime_priority 40: SCHED_FIFO priority 40 not "
                                  "permitted"),
            std::string::npos)
      << refused.output();
}

}  // namespace
}  // namespace adr_imitation

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "serve_realtime_rostest");
  ros::NodeHandle node;
  return RUN_ALL_TESTS();
}
