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
//     Then, unless --no-realtime, quiet and under `stress-ng --cpu <cores>`, with this
//     client's threads SCHED_FIFO at --priority (the driver, as under `chrt -f`):
//       echo_fifo  the responder under `chrt -f <priority>`;
//       process_rt policy_server_node with ~realtime_priority <priority>;
//       process    the same server without it;
//       queued_rt, inline_rt  the nodelets of 1. with ~realtime_priority <priority>;
//     p50 / p99 / p99.9 / max and the targets (process_rt: p99 <= 1.5x echo_fifo's, p99.9
//     <= 2x, every observation answered; inline_rt: p99 <= 30 us under load).
//  2. lockstep control steps per second on the pendulum (/use_sim_time false):
//       two processes  sim_node and policy_server_node, each its own process;
//       queued         SimNodelet and PolicyServerNodelet in this process, ordinary queues;
//       inline         the same with ~inline_callbacks;
//       in-process     adr_evaluate's loop (Environment + PolicyRuntime, no ROS): the bound.
//   nodelet_benchmark [--observations N (5000)] [--seconds S (4)] [--no-realtime]
//                     [--priority P (50)]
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

// Round trips of `endpoints` from the normaliser's mean state (bench::run_interleaved), and
// between their blocks the policy alone as a function call (no ROS), timed the same way on this
// thread: the floor of the machine. Returns the policy's call times in µs.
std::vector<double> interleave_with_policy_alone(const std::vector<RoundTripClient*>& endpoints,
                                                 int observations, const core::Model& model,
                                                 int action_dim) {
  const Eigen::VectorXd state = model.normalizer.state_mean;
  const int state_dim = static_cast<int>(state.size());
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
  return alone_us;
}

// 1b: the real-time answerers, quiet and loaded, the client's threads SCHED_FIFO `priority`
void realtime_round_trips(nodelet::Loader& loader, const core::Model& model,
                          const std::string& model_path, int action_dim, int observations,
                          int priority, const std::vector<pid_t>& client_threads) {
  const std::string fifo = std::to_string(priority);
  for (const char* ns : {"/process_rt", "/queued_rt", "/inline_rt"}) {
    set_server_params(ns, model_path, std::string(ns) == "/inline_rt");
    ros::param::set(std::string(ns) + "/policy_server/realtime_priority", priority);
  }
  const pid_t echo = spawn({"/usr/bin/chrt", "-f", fifo, RESPONDER_BIN, "__ns:=echo_fifo",
                            "__name:=echo", "_action_dim:=" + std::to_string(action_dim)});
  const pid_t server = spawn({POLICY_SERVER_BIN, "__ns:=process_rt", "__name:=policy_server"});
  const nodelet::M_string no_remappings;
  const std::vector<std::string> no_args;
  // loaded while this thread is at normal priority: the nodelets' loader and OOD threads
  // inherit it
  for (const char* ns : {"/queued_rt", "/inline_rt"})
    loader.load(std::string(ns) + "/policy_server", "adr_imitation/PolicyServerNodelet",
                no_remappings, no_args);
  const int state_dim = static_cast<int>(model.normalizer.state_mean.size());
  {
    RoundTripClient e_echo("echo_fifo", state_dim, 0, true), e_rt("process_rt", state_dim, 0, true),
        e_process("process", state_dim, 0, true), e_queued("queued_rt", state_dim),
        e_inline("inline_rt", state_dim, 0, true);
    const std::vector<RoundTripClient*> endpoints = {&e_echo, &e_rt, &e_process, &e_queued,
                                                     &e_inline};
    if (!wait_connected(endpoints)) {
      std::printf("a real-time answerer did not connect\n");
    } else {
      const std::string cores = std::to_string(std::thread::hardware_concurrency());
      for (const bool loaded : {false, true}) {
        const pid_t stress = loaded ? spawn({"/usr/bin/stress-ng", "--cpu", cores, "--quiet"}) : -1;
        if (loaded)
          std::this_thread::sleep_for(std::chrono::seconds(1));
        // the floor: the policy alone, timed in the same blocks on this (SCHED_FIFO) thread
        bench::set_thread_scheduling(client_threads, priority);
        const std::vector<double> alone_us =
            interleave_with_policy_alone(endpoints, observations, model, action_dim);
        bench::set_thread_scheduling(client_threads, 0);
        stop_group(stress);
        std::printf("\nreal time, %s, client SCHED_FIFO %d (%d each, blocks of 250):\n",
                    loaded ? ("stress-ng --cpu " + cores).c_str() : "quiet", priority,
                    observations);
        std::printf("  %-10s %9s %9s %9s %9s %9s %8s\n", "answerer", "p50 us", "p99 us", "p99.9 us",
                    "max us", "p99 warm", "missed");
        for (const RoundTripClient* e : endpoints) {
          const auto& rt = e->round_trips();
          std::printf("  %-10s %9.1f %9.1f %9.1f %9.1f %9.1f %8d\n", e->name().c_str(),
                      percentile(rt, 0.5), percentile(rt, 0.99), percentile(rt, 0.999),
                      rt.empty() ? 0.0 : *std::max_element(rt.begin(), rt.end()),
                      percentile(warm(rt), 0.99), e->missed());
        }
        std::printf("  %-10s %9.1f %9.1f %9.1f %9.1f %9.1f %8s  (the policy alone, no ROS)\n",
                    "alone", percentile(alone_us, 0.5), percentile(alone_us, 0.99),
                    percentile(alone_us, 0.999),
                    *std::max_element(alone_us.begin(), alone_us.end()),
                    percentile(warm(alone_us), 0.99), "-");
        const auto& echo_rt = e_echo.round_trips();
        const auto& server_rt = e_rt.round_trips();
        const double p99_ratio = percentile(server_rt, 0.99) / percentile(echo_rt, 0.99);
        const double p999_ratio = percentile(server_rt, 0.999) / percentile(echo_rt, 0.999);
        const double inline_p99 = percentile(e_inline.round_trips(), 0.99);
        std::printf(
            "  process_rt: p99 %.2fx echo_fifo (target <= 1.5: %s), p99.9 %.2fx (target <= 2: "
            "%s), %d unanswered; process (no option): p99 %.2fx\n",
            p99_ratio, p99_ratio <= 1.5 ? "met" : "MISSED", p999_ratio,
            p999_ratio <= 2.0 ? "met" : "MISSED", e_rt.missed(),
            percentile(e_process.round_trips(), 0.99) / percentile(echo_rt, 0.99));
        std::printf("  inline_rt: p99 %.1f us (target <= 30%s: %s)\n", inline_p99,
                    loaded ? " under load" : "", inline_p99 <= 30.0 ? "met" : "MISSED");
      }
    }
  }
  loader.unload("/queued_rt/policy_server");
  loader.unload("/inline_rt/policy_server");
  stop_group(server);
  stop_group(echo);
}

}  // namespace

int main(int argc, char** argv) {
  int observations = 5000;
  double seconds = 4.0;
  bool with_realtime = true;
  int priority = 50;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--observations") == 0 && i + 1 < argc) {
      observations = std::max(250, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      seconds = std::max(1.0, std::atof(argv[++i]));
    } else if (std::strcmp(argv[i], "--no-realtime") == 0) {
      with_realtime = false;
    } else if (std::strcmp(argv[i], "--priority") == 0 && i + 1 < argc) {
      priority = std::min(99, std::max(1, std::atoi(argv[++i])));
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf(
          "usage: nodelet_benchmark [--observations N (5000)] [--seconds S (4)] "
          "[--no-realtime] [--priority P (50)]\n"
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
  // the client's threads (main, spinners, roscpp's), before the manager's are started
  const std::vector<pid_t> client_threads = bench::thread_ids();
  if (with_realtime && (!bench::set_thread_scheduling(client_threads, priority) ||
                        !bench::set_thread_scheduling(client_threads, 0))) {
    std::printf("SCHED_FIFO %d not permitted (CAP_SYS_NICE or rtprio): no real-time runs\n",
                priority);
    bench::set_thread_scheduling(client_threads, 0);
    with_realtime = false;
  }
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
      // the floor of this machine: the policy alone, as a function call (no ROS), timed the
      // same way in the same blocks; its tail is the VM's (interrupts, preemption)
      const std::vector<double> alone_us =
          interleave_with_policy_alone(endpoints, observations, model, action_dim);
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
  if (with_realtime) {
    realtime_round_trips(loader, model, model_path, action_dim, observations, priority,
                         client_threads);
  }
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
