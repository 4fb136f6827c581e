// The nodelets against separate processes, in one run (prints figures; not a test):
//  1. round trip observation -> action: this process publishes each observation (by shared
//     pointer) and waits for its action, one in flight, to
//       echo       the C++ responder in another process (the TCPROS floor),
//       process    policy_server_node in another process,
//       queued     PolicyServerNodelet loaded into this process (nodelet::Loader): no
//                  serialisation, no socket; the observation waits in the nodelet's queue
//                  for a worker thread, the answer in this process's queue for a spinner;
//       inline     the same with ~inline_callbacks on both sides: the server acts inside
//                  the observation's publish() and the answer is handled inside the
//                  action's, i.e. the round trip of the simulator nodelet, as function calls;
//     interleaved in blocks; the server with ~ood_enabled false (the monitor runs after the
//     action anyway) and a model of the default network sizes; the echo and process clients
//     handle their answers inline too (on the network thread); next to them the policy alone
//     (PolicyRuntime::act, no ROS), timed the same way: the floor of the machine.
//  2. lockstep control steps per second on the pendulum (/use_sim_time false):
//       two processes  sim_node and policy_server_node, each its own process;
//       queued         SimNodelet and PolicyServerNodelet in this process, ordinary queues;
//       inline         the same with ~inline_callbacks;
//       in-process     adr_evaluate's loop (Environment + PolicyRuntime, no ROS): the bound.
//   nodelet_benchmark [--observations N (5000)] [--seconds S (4)]
#include <adr_imitation/Observation.h>
#include <nodelet/loader.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/trainer.h"
#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/ros/inline_callback_queue.h"
#include "adr_imitation/sim/builtin_tasks.h"
#include "adr_imitation/sim/environment.h"
#include "private_master.h"
#include "process_group.h"
#include "round_trip_client.h"
#include "timing.h"

namespace {

using namespace adr_imitation;
using bench::now_seconds;
using bench::percentile;
using bench::RoundTripClient;
using bench::spawn;
using bench::stop_group;
using bench::wait_connected;

// Counts observations on one topic: the lockstep's control steps (inline, in the delivering
// thread, so that counting wakes no thread of this process).
class StepCounter {
 public:
  explicit StepCounter(const std::string& topic) {
    ros::NodeHandle node;
    node.setCallbackQueue(&queue_);
    sub_ = node.subscribe(topic, 100, &StepCounter::on_observation, this);
  }
  long count() const { return count_.load(); }

 private:
  void on_observation(const adr_imitation::Observation::ConstPtr&) { ++count_; }
  std::recursive_mutex serial_;
  ros_common::InlineCallbackQueue queue_{serial_, ros::getGlobalCallbackQueue()};
  ros::Subscriber sub_;
  std::atomic<long> count_{0};
};

double steps_per_second(const std::string& topic, double seconds) {
  StepCounter counter(topic);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // connect, warm up
  const long before = counter.count();
  const double start = now_seconds();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  return (counter.count() - before) / (now_seconds() - start);
}

// The round trips of each block of 250 without its first 10: after another answerer's block
// the policy's weights and roscpp's state are out of the caches, which a control loop, where
// the same server answers every step, does not see.
std::vector<double> warm(const std::vector<double>& round_trips) {
  std::vector<double> kept;
  for (std::size_t i = 0; i < round_trips.size(); ++i)
    if (i % bench::kBlockSize >= 10)
      kept.push_back(round_trips[i]);
  return kept;
}

void set_sim_params(const std::string& ns, bool inline_callbacks = false) {
  ros::param::set(ns + "/adr_sim/inline_callbacks", inline_callbacks);
  ros::param::set(ns + "/adr_sim/task", std::string("pendulum"));
  ros::param::set(ns + "/adr_sim/mode", std::string("lockstep"));
  ros::param::set(ns + "/adr_sim/tf_every", 0);
  ros::param::set(ns + "/adr_sim/markers_every", 0);
  ros::param::set(ns + "/adr_sim/lockstep_timeout", 0.2);
}

void set_server_params(const std::string& ns, const std::string& model_path,
                       bool inline_callbacks = false) {
  ros::param::set(ns + "/policy_server/inline_callbacks", inline_callbacks);
  ros::param::set(ns + "/policy_server/model_path", model_path);
  ros::param::set(ns + "/policy_server/ood_enabled", false);
  ros::param::set(ns + "/policy_server/publish_command", false);
  ros::param::set(ns + "/policy_server/stale_timeout", 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  int observations = 5000;
  double seconds = 4.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--observations") == 0 && i + 1 < argc) {
      observations = std::max(250, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      seconds = std::max(1.0, std::atof(argv[++i]));
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf(
          "usage: nodelet_benchmark [--observations N (5000)] [--seconds S (4)]\n"
          "Round trips and lockstep steps/s of the nodelets against separate processes, in one\n"
          "run, on a private roscore.\n");
      return 0;
    }
  }
  auto loaded = sim::Environment::load(sim::builtin_task_path("pendulum"));
  if (!loaded.ok()) {
    std::printf("%s\n", loaded.error.c_str());
    return 1;
  }
  loaded.env->reset(0);
  const int state_dim = loaded.env->observation_dim(), action_dim = loaded.env->action_dim();
  const core::TrainerConfig defaults;  // the product's network sizes
  const core::Model model = bench::train_sized_model(state_dim, action_dim, defaults.vae_hidden,
                                                     defaults.policy_hidden, 50);
  char pattern[] = "/tmp/nodelet_benchmark_XXXXXX";
  const std::string dir = mkdtemp(pattern);
  const std::string model_path = dir + "/pendulum_default_size.adrmodel";
  if (!core::save_model(model_path, model).ok)
    return 1;
  const pid_t roscore = bench::start_private_master(argc, argv, "nodelet_benchmark");
  if (roscore < 0)
    return 1;
  ros::param::set("/use_sim_time", false);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  nodelet::Loader loader(false);
  const nodelet::M_string no_remappings;
  const std::vector<std::string> no_args;

  // 1. round trips
  set_server_params("/process", model_path);
  set_server_params("/queued", model_path);
  set_server_params("/inline", model_path, true);
  const pid_t echo = spawn(
      {RESPONDER_BIN, "__ns:=echo", "__name:=echo", "_action_dim:=" + std::to_string(action_dim)});
  const pid_t server = spawn({POLICY_SERVER_BIN, "__ns:=process", "__name:=policy_server"});
  for (const char* ns : {"/queued", "/inline"})
    loader.load(std::string(ns) + "/policy_server", "adr_imitation/PolicyServerNodelet",
                no_remappings, no_args);
  std::printf("pendulum (%d -> %d), policy %d-%d, VAEs %d-%d, OOD off; %u hardware threads\n",
              state_dim, action_dim, defaults.policy_hidden[0], defaults.policy_hidden[1],
              defaults.vae_hidden[0], defaults.vae_hidden[1], std::thread::hardware_concurrency());
  {
    RoundTripClient e_echo("echo", state_dim, 0, true), e_process("process", state_dim, 0, true),
        e_queued("queued", state_dim), e_inline("inline", state_dim, 0, true);
    std::vector<RoundTripClient*> endpoints = {&e_echo, &e_process, &e_queued, &e_inline};
    if (!wait_connected(endpoints)) {
      std::printf("an answerer did not connect\n");
    } else {
      const Eigen::VectorXd state = model.normalizer.state_mean;
      // the floor of this machine: the policy alone, as a function call (no ROS), timed the
      // same way in the same blocks; its tail is the VM's (interrupts, preemption)
      const core::PolicyRuntime policy(model);
      Eigen::VectorXd observation(state_dim), action(action_dim);
      std::vector<double> alone_us;
      bench::run_interleaved(endpoints, observations, state, [&](int done, int count) {
        for (int i = 0; i < count; ++i) {
          const double start = now_seconds();
          for (int k = 0; k < state_dim; ++k)
            observation(k) = state(k) + 1e-4 * ((done + i) % 100);
          policy.act(observation, action);
          alone_us.push_back((now_seconds() - start) * 1e6);
        }
      });
      std::printf("\nround trip observation -> action (%d each, one in flight, blocks of 250):\n",
                  observations);
      std::printf("  %-8s %9s %9s %9s %9s %8s\n", "answerer", "p50 us", "p99 us", "p99 warm",
                  "max us", "missed");
      for (const RoundTripClient* e : endpoints) {
        const auto& rt = e->round_trips();
        std::printf("  %-8s %9.1f %9.1f %9.1f %9.1f %8d\n", e->name().c_str(), percentile(rt, 0.5),
                    percentile(rt, 0.99), percentile(warm(rt), 0.99),
                    rt.empty() ? 0.0 : *std::max_element(rt.begin(), rt.end()), e->missed());
      }
      std::printf("  %-8s %9.1f %9.1f %9.1f %9.1f %8s  (the policy as a function call, no ROS)\n",
                  "alone", percentile(alone_us, 0.5), percentile(alone_us, 0.99),
                  percentile(warm(alone_us), 0.99),
                  *std::max_element(alone_us.begin(), alone_us.end()), "-");
      std::printf("  (p99 warm: without the first 10 round trips of each block of 250)\n");
      const auto& in = e_inline.round_trips();
      std::printf("  inline: p50 %.1f us (target <= 10: %s), p99 %.1f us (target <= 30: %s)\n",
                  percentile(in, 0.5), percentile(in, 0.5) <= 10 ? "met" : "MISSED",
                  percentile(in, 0.99), percentile(in, 0.99) <= 30 ? "met" : "MISSED");
    }
  }
  loader.unload("/queued/policy_server");
  loader.unload("/inline/policy_server");
  stop_group(server);
  stop_group(echo);

  // 2. lockstep steps per second
  std::printf("\nlockstep control steps/s, pendulum, tf and markers off (%.0f s each):\n", seconds);
  set_sim_params("/two_processes");
  set_server_params("/two_processes", model_path);
  const pid_t sim = spawn({SIM_NODE_BIN, "__ns:=two_processes", "__name:=adr_sim"});
  const pid_t sim_server =
      spawn({POLICY_SERVER_BIN, "__ns:=two_processes", "__name:=policy_server"});
  const double two_processes = steps_per_second("/two_processes/adr/observation", seconds);
  stop_group(sim_server);
  stop_group(sim);
  double nodelets[2];
  for (const bool inline_callbacks : {false, true}) {
    const std::string ns = inline_callbacks ? "/inline_nodelets" : "/queued_nodelets";
    set_sim_params(ns, inline_callbacks);
    set_server_params(ns, model_path, inline_callbacks);
    loader.load(ns + "/policy_server", "adr_imitation/PolicyServerNodelet", no_remappings, no_args);
    loader.load(ns + "/adr_sim", "adr_imitation/SimNodelet", no_remappings, no_args);
    nodelets[inline_callbacks] = steps_per_second(ns + "/adr/observation", seconds);
    loader.unload(ns + "/adr_sim");
    loader.unload(ns + "/policy_server");
  }
  // the bound: adr_evaluate's loop on the same model
  const int episodes = 20;
  const double start = now_seconds();
  const sim::EvaluationSummary summary = eval::evaluate_model(*loaded.env, model, episodes, 900000);
  long steps = 0;
  for (const auto& episode : summary.episodes)
    steps += episode.length;
  const double in_process = steps / (now_seconds() - start);
  std::printf("  two processes  %9.0f /s\n", two_processes);
  std::printf("  queued         %9.0f /s  (%.1fx two processes)\n", nodelets[0],
              nodelets[0] / two_processes);
  std::printf("  inline         %9.0f /s  (%.1fx two processes; target >= 25000: %s)\n",
              nodelets[1], nodelets[1] / two_processes, nodelets[1] >= 25000 ? "met" : "MISSED");
  std::printf("  in-process     %9.0f /s  (adr_evaluate's loop, no ROS: the bound)\n", in_process);

  spinner.stop();
  ros::shutdown();
  stop_group(roscore);
  std::remove(model_path.c_str());
  rmdir(dir.c_str());
  return 0;
}
