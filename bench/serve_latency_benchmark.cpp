// The policy server against the transport floor (prints figures; not a test). One invocation
// runs its answerers side by side, each in its own process and namespace on a private
// roscore, and measures them interleaved in blocks, closed loop (one observation in flight):
//   echo       a C++ node that answers each observation with a fixed action (sim_responder):
//              the floor any ROS server pays for two TCPROS messages;
//   defaults   policy_server_node with its default parameters (OOD monitor on, scored after
//              the action is published);
//   ood_off    policy_server_node with ~ood_enabled false;
//   ood_every  policy_server_node scoring every action (~ood_max_rate 0): the monitor's cost.
// 11-dim observations, 3-dim actions, a model with the default network sizes (policy 256-256,
// VAEs 256-256; a few training steps: the cost does not depend on the weights). The whole set
// runs on a quiet machine, then again with `stress-ng --cpu <cores>` loading every core.
// Figures: round-trip p50 / p99 / p99.9 / max and their ratios to the echo of the same phase,
// answers missing after 1 s, and CPU time per observation of each answerer process (all its
// threads, from /proc/<pid>/task/*/schedstat).
// Real time (unless --no-realtime), quiet and loaded, with this client's threads SCHED_FIFO at
// --priority (the robot's driver, as under `chrt -f`):
//   echo_fifo  the echo under `chrt -f <priority>` (every thread SCHED_FIFO): the floor;
//   realtime   policy_server_node with ~realtime_priority <priority>;
//   defaults   the same server without it.
//   serve_latency_benchmark [--observations N] [--no-load] [--no-realtime] [--priority P]
//                           [--server-arg _name:=value ...] [--realtime-arg _name:=value ...]
// (--server-arg, --realtime-arg: extra parameters for the "defaults" and the "realtime"
// server, for experiments)
#include <ros/ros.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"
#include "private_master.h"
#include "process_group.h"
#include "round_trip_client.h"
#include "timing.h"

namespace {

using namespace adr_imitation;
using bench::spawn;
using bench::stop_group;
using Clock = std::chrono::steady_clock;

using bench::now_seconds;
using bench::percentile;
using bench::RoundTripClient;

core::Model train_default_size_model() {
  const core::TrainerConfig defaults;  // the product's network sizes
  return bench::train_sized_model(11, 3, defaults.vae_hidden, defaults.policy_hidden, 50);
}

struct PhaseResult {
  std::string phase;
  std::vector<std::string> names;
  std::vector<double> p50, p99, p999, max, cpu;
  std::vector<int> missed;
};

PhaseResult run_phase(const char* phase, std::vector<RoundTripClient*>& endpoints, int observations,
                      const Eigen::VectorXd& state) {
  bench::run_interleaved(endpoints, observations, state);
  PhaseResult out;
  out.phase = phase;
  for (RoundTripClient* e : endpoints) {
    const auto& rt = e->round_trips();
    out.names.push_back(e->name());
    out.p50.push_back(percentile(rt, 0.5));
    out.p99.push_back(percentile(rt, 0.99));
    out.p999.push_back(percentile(rt, 0.999));
    out.max.push_back(rt.empty() ? 0.0 : *std::max_element(rt.begin(), rt.end()));
    out.cpu.push_back(e->cpu_per_observation_us());
    out.missed.push_back(e->missed());
  }
  return out;
}

// one row per answerer: percentiles, ratios to row 0 (the phase's echo), CPU, missed answers
void print_table(const PhaseResult& r) {
  std::printf("  %-9s %9s %9s %10s %10s %8s %8s %9s %10s %7s\n", "answerer", "p50 us", "p99 us",
              "p99.9 us", "max us", "p50/echo", "p99/echo", "p999/echo", "cpu us/obs", "missed");
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    std::printf("  %-9s %9.1f %9.1f %10.1f %10.1f %8.2f %8.2f %9.2f %10.1f %7d\n",
                r.names[i].c_str(), r.p50[i], r.p99[i], r.p999[i], r.max[i], r.p50[i] / r.p50[0],
                r.p99[i] / r.p99[0], r.p999[i] / r.p999[0], r.cpu[i], r.missed[i]);
  }
}

// rows: echo_fifo, realtime, defaults; `quiet_defaults_p50`: the defaults' p50 of the quiet
// phase with this client at normal priority (0 under load)
void print_realtime_phase(const PhaseResult& r, int observations, bool loaded, int priority,
                          double quiet_defaults_p50) {
  std::printf("\n%s, client SCHED_FIFO %d (%d observations each, interleaved in blocks of 250):\n",
              r.phase.c_str(), priority, observations);
  print_table(r);
  const double p99_ratio = r.p99[1] / r.p99[0], p999_ratio = r.p999[1] / r.p999[0];
  if (loaded) {
    std::printf(
        "  realtime: p99 %.2fx echo_fifo (target <= 1.5: %s), p99.9 %.2fx (target <= 2: %s), "
        "%d unanswered (target 0: %s)\n",
        p99_ratio, p99_ratio <= 1.5 ? "met" : "MISSED", p999_ratio,
        p999_ratio <= 2.0 ? "met" : "MISSED", r.missed[1], r.missed[1] == 0 ? "met" : "MISSED");
    std::printf("  without the option (defaults): p99 %.2fx echo_fifo, p99.9 %.2fx\n",
                r.p99[2] / r.p99[0], r.p999[2] / r.p999[0]);
  } else {
    std::printf(
        "  realtime: p50 %.2fx defaults in this phase (no regression, target <= 1.1: %s); the "
        "defaults' p50 with the client at normal priority: %.1f us\n",
        r.p50[1] / r.p50[2], r.p50[1] <= 1.1 * r.p50[2] ? "met" : "MISSED", quiet_defaults_p50);
  }
}

void print_phase(const PhaseResult& r, int observations, bool loaded) {
  std::printf("\n%s (%d observations each, interleaved in blocks of 250):\n", r.phase.c_str(),
              observations);
  print_table(r);
  // targets for the server with its defaults (row 1), as ratios to the echo floor (row 0)
  const double p50_ratio = r.p50[1] / r.p50[0], p99_ratio = r.p99[1] / r.p99[0];
  const double cpu_extra = r.cpu[1] - r.cpu[0];
  if (!loaded) {
    std::printf("  defaults: p50 %.2fx echo (target <= 1.2: %s), p99 %.2fx (target <= 1.5: %s)\n",
                p50_ratio, p50_ratio <= 1.2 ? "met" : "MISSED", p99_ratio,
                p99_ratio <= 1.5 ? "met" : "MISSED");
  } else {
    std::printf("  defaults: p50 %.2fx echo (target <= 1.5: %s), %d unanswered (target 0: %s)\n",
                p50_ratio, p50_ratio <= 1.5 ? "met" : "MISSED", r.missed[1],
                r.missed[1] == 0 ? "met" : "MISSED");
  }
  std::printf(
      "  defaults: CPU %.1f us per observation, echo + %.1f us (target <= echo + 100: %s)\n",
      r.cpu[1], cpu_extra, cpu_extra <= 100.0 ? "met" : "MISSED");
}

}  // namespace

int main(int argc, char** argv) {
  int observations = 5000;
  bool with_load = true, with_realtime = true;
  int priority = 50;
  std::vector<std::string> extra_args, realtime_args;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--observations") == 0 && i + 1 < argc) {
      observations = std::max(250, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--no-load") == 0) {
      with_load = false;
    } else if (std::strcmp(argv[i], "--no-realtime") == 0) {
      with_realtime = false;
    } else if (std::strcmp(argv[i], "--priority") == 0 && i + 1 < argc) {
      priority = std::min(99, std::max(1, std::atoi(argv[++i])));
    } else if (std::strcmp(argv[i], "--realtime-arg") == 0 && i + 1 < argc) {
      realtime_args.push_back(argv[++i]);
    } else if (std::strcmp(argv[i], "--server-arg") == 0 && i + 1 < argc) {
      extra_args.push_back(argv[++i]);
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf(
          "usage: serve_latency_benchmark [--observations N (5000)] [--no-load] "
          "[--no-realtime] [--priority P (50)] [--server-arg _name:=value ...] "
          "[--realtime-arg _name:=value ...]\n");
      return 0;
    }
  }
  const core::Model model = train_default_size_model();
  char pattern[] = "/tmp/serve_latency_XXXXXX";
  const std::string dir = mkdtemp(pattern);
  const std::string model_path = dir + "/default_size.adrmodel";
  if (!core::save_model(model_path, model).ok)
    return 1;
  const pid_t roscore = bench::start_private_master(argc, argv, "serve_latency_benchmark");
  if (roscore < 0)
    return 1;
  const pid_t echo = spawn({RESPONDER_BIN, "__ns:=echo", "__name:=echo", "_action_dim:=3"});
  std::vector<std::string> defaults_command = {
      POLICY_SERVER_BIN, "__ns:=defaults", "__name:=policy_server", "_model_path:=" + model_path};
  defaults_command.insert(defaults_command.end(), extra_args.begin(), extra_args.end());
  const pid_t defaults = spawn(defaults_command);
  const pid_t ood_off = spawn({POLICY_SERVER_BIN, "__ns:=ood_off", "__name:=policy_server",
                               "_model_path:=" + model_path, "_ood_enabled:=false"});
  const pid_t ood_every = spawn({POLICY_SERVER_BIN, "__ns:=ood_every", "__name:=policy_server",
                                 "_model_path:=" + model_path, "_ood_max_rate:=0"});
  // real time: the echo with every thread SCHED_FIFO, the server with the option
  const std::string fifo = std::to_string(priority);
  const pid_t echo_fifo = with_realtime
                              ? spawn({"/usr/bin/chrt", "-f", fifo, RESPONDER_BIN,
                                       "__ns:=echo_fifo", "__name:=echo", "_action_dim:=3"})
                              : -1;
  std::vector<std::string> realtime_command = {
      POLICY_SERVER_BIN, "__ns:=realtime", "__name:=policy_server", "_model_path:=" + model_path,
      "_realtime_priority:=" + fifo};
  realtime_command.insert(realtime_command.end(), realtime_args.begin(), realtime_args.end());
  const pid_t realtime = with_realtime ? spawn(realtime_command) : -1;
  ros::AsyncSpinner spinner(1);
  spinner.start();
  {
    RoundTripClient e_echo("echo", 11, echo), e_defaults("defaults", 11, defaults),
        e_off("ood_off", 11, ood_off), e_every("ood_every", 11, ood_every),
        e_echo_fifo("echo_fifo", 11, echo_fifo), e_realtime("realtime", 11, realtime);
    std::vector<RoundTripClient*> endpoints = {&e_echo, &e_defaults, &e_off, &e_every};
    std::vector<RoundTripClient*> realtime_endpoints = {&e_echo_fifo, &e_realtime, &e_defaults};
    // this client's threads (main, spinner, roscpp's): SCHED_FIFO for the real-time phases
    const std::vector<pid_t> client_threads = bench::thread_ids();
    if (with_realtime && !bench::set_thread_scheduling(client_threads, 0)) {
      std::printf("cannot set this process's scheduling: no real-time phases\n");
      with_realtime = false;
    }
    if (with_realtime && (!bench::set_thread_scheduling(client_threads, priority) ||
                          !bench::set_thread_scheduling(client_threads, 0))) {
      std::printf("SCHED_FIFO %d not permitted (CAP_SYS_NICE or rtprio): no real-time phases\n",
                  priority);
      with_realtime = false;
    }
    if (!bench::wait_connected(endpoints) ||
        (with_realtime && !bench::wait_connected(realtime_endpoints))) {
      std::printf("an answerer did not connect\n");
    } else {
      const Eigen::VectorXd state = model.normalizer.state_mean;
      std::printf("policy 11-256-256-3, VAEs 256-256, OOD 16 samples, %u hardware threads\n",
                  std::thread::hardware_concurrency());
      const PhaseResult quiet = run_phase("quiet machine", endpoints, observations, state);
      print_phase(quiet, observations, false);
      // each real-time phase with the client's threads SCHED_FIFO, back to normal after it
      auto run_realtime_phase = [&](const std::string& phase, bool loaded) {
        bench::set_thread_scheduling(client_threads, priority);
        const PhaseResult r = run_phase(phase.c_str(), realtime_endpoints, observations, state);
        bench::set_thread_scheduling(client_threads, 0);
        print_realtime_phase(r, observations, loaded, priority, loaded ? 0.0 : quiet.p50[1]);
      };
      if (with_realtime)
        run_realtime_phase("quiet machine, real time", false);
      if (with_load) {
        const std::string cores = std::to_string(std::thread::hardware_concurrency());
        const pid_t stress = spawn({"/usr/bin/stress-ng", "--cpu", cores, "--quiet"});
        std::this_thread::sleep_for(std::chrono::seconds(1));
        if (waitpid(stress, nullptr, WNOHANG) != 0) {
          std::printf("\nstress-ng did not start (scripts/install_deps.sh --bench installs it)\n");
        } else {
          const std::string load = "stress-ng --cpu " + cores;
          const PhaseResult loaded = run_phase(load.c_str(), endpoints, observations, state);
          print_phase(loaded, observations, true);
          if (with_realtime)
            run_realtime_phase(load + ", real time", true);
        }
        stop_group(stress);
      }
    }
    spinner.stop();
  }
  ros::shutdown();
  stop_group(realtime);
  stop_group(echo_fifo);
  stop_group(ood_every);
  stop_group(ood_off);
  stop_group(defaults);
  stop_group(echo);
  stop_group(roscore);
  std::remove(model_path.c_str());
  rmdir(dir.c_str());
  return 0;
}
