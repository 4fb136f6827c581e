// Simulator benchmark (prints figures; run under the machine's build lock, nothing else busy):
//  1. in-process: Environment::step (with observation and reward terms) against a bare mj_step
//     loop on the same model, in physics steps per second (target ratio >= 0.8);
//  2. through ROS: lockstep control steps per second of the SimNode (in this process) against
//     the C++ responder in another process, on a private roscore (target >= 3000/s, pendulum).
//   sim_benchmark [--no-ros]
#include <fcntl.h>
#include <ros/ros.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "adr_imitation/ros/sim_node.h"
#include "adr_imitation/sim/builtin_tasks.h"
#include "adr_imitation/sim/environment.h"
#include "private_master.h"
#include "process_group.h"

namespace {

using namespace adr_imitation;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// physics steps per second of a bare mj_step loop and of Environment::step
void bench_in_process(const std::string& task) {
  auto loaded = sim::Environment::load(sim::builtin_task_path(task));
  if (!loaded.ok()) {
    std::printf("%s\n", loaded.error.c_str());
    return;
  }
  sim::Environment& env = *loaded.env;
  const int frame_skip = env.spec().frame_skip;
  const long physics_steps = 1000000;

  std::string error;
  sim::ModelPtr model = sim::load_model(env.spec().model_path, error);
  sim::DataPtr data = sim::make_data(model.get());
  double best_bare = 0, best_env = 0;
  for (int repeat = 0; repeat < 3; ++repeat) {
    mj_resetData(model.get(), data.get());
    auto start = Clock::now();
    for (long i = 0; i < physics_steps; ++i) {
      data->ctrl[0] = (i % 100) < 50 ? 0.1 : -0.1;
      mj_step(model.get(), data.get());
    }
    best_bare = std::max(best_bare, physics_steps / seconds_since(start));

    env.set_max_episode_steps(1 << 30);
    env.reset(0);
    Eigen::VectorXd action = Eigen::VectorXd::Zero(env.action_dim());
    const long control_steps = physics_steps / frame_skip;
    double checksum = 0;
    start = Clock::now();
    for (long i = 0; i < control_steps; ++i) {
      action[0] = (i % 20) < 10 ? 0.05 : -0.05;
      checksum += env.step(action).reward;
    }
    best_env = std::max(best_env, control_steps * frame_skip / seconds_since(start));
    if (checksum == 12345.678)
      std::printf(" ");  // keep the loop
  }
  std::printf(
      "  %-9s frame_skip %d  bare mj_step %10.0f steps/s  Environment::step %10.0f "
      "physics steps/s (%8.0f control steps/s)  ratio %.3f %s\n",
      task.c_str(), frame_skip, best_bare, best_env, best_env / frame_skip, best_env / best_bare,
      best_env / best_bare >= 0.8 ? "(>= 0.8 ok)" : "(< 0.8 !)");
}

using adr_imitation::bench::spawn;
using adr_imitation::bench::stop_group;

// lockstep control steps per second through TCPROS (responder in another process)
void bench_lockstep(const std::string& task, int tf_every, int markers_every) {
  ros::param::set("~task", task);
  ros::param::set("~mode", std::string("lockstep"));
  ros::param::set("~lockstep_timeout", 0.2);
  ros::param::set("~tf_every", tf_every);
  ros::param::set("~markers_every", markers_every);
  ros::param::set("~max_control_steps", 0);
  ros_sim::SimNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.ok()) {
    std::printf("%s\n", node.error().c_str());
    return;
  }
  std::thread loop([&] { node.run(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // connect and warm up
  const long steps_before = node.control_steps();
  const auto start = Clock::now();
  std::this_thread::sleep_for(std::chrono::seconds(4));
  const long steps = node.control_steps() - steps_before;
  const double elapsed = seconds_since(start);
  node.stop();
  loop.join();
  const double rate = steps / elapsed;
  std::printf(
      "  %-9s tf_every %d markers_every %2d: %8.0f lockstep control steps/s "
      "(%.1f us per observation->action->step) %s\n",
      task.c_str(), tf_every, markers_every, rate, 1e6 / rate,
      task == "pendulum" ? (rate >= 3000 ? "(>= 3000 ok)" : "(< 3000 !)") : "");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--help") == 0) {
    std::printf(
        "usage: sim_benchmark [--no-ros]\nThe simulator's steps per second, in-process and through "
        "ROS in lockstep (a private roscore;\n"
        "--no-ros: in-process only).\n");
    return 0;
  }
  const bool with_ros = !(argc > 1 && std::strcmp(argv[1], "--no-ros") == 0);
  std::printf("in-process, physics steps per second (best of 3, 1e6 physics steps each):\n");
  for (const auto& task : sim::builtin_task_names())
    bench_in_process(task);
  if (!with_ros)
    return 0;

  const pid_t roscore = adr_imitation::bench::start_private_master(argc, argv, "sim_benchmark");
  if (roscore < 0)
    return 1;
  ros::param::set("/use_sim_time", true);  // as launch/sim.launch: /clock is published
  const pid_t responder = spawn({RESPONDER_BIN, "__name:=bench_responder"});
  std::printf(
      "lockstep through ROS (SimNode here, C++ responder in another process, "
      "/use_sim_time true, 4 s each):\n");
  bench_lockstep("pendulum", 1, 10);
  bench_lockstep("pendulum", 0, 0);
  bench_lockstep("cartpole", 1, 10);
  ros::shutdown();
  stop_group(responder);
  stop_group(roscore);
  return 0;
}
