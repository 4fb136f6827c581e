// The policy server against the transport floor (prints figures; not a test). One invocation
// runs three answerers side by side, each in its own process and namespace on a private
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
// Figures: round-trip p50 / p99 / max and their ratios to the echo of the same phase, answers
// missing after 1 s, and CPU time per observation of each answerer process (all its threads,
// from /proc/<pid>/task/*/schedstat).
//   serve_latency_benchmark [--observations N] [--no-load] [--server-arg _name:=value ...]
// (--server-arg: extra parameters for the "defaults" server, for experiments)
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
  std::vector<double> p50, p99, max, cpu;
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
    out.max.push_back(rt.empty() ? 0.0 : *std::max_element(rt.begin(), rt.end()));
    out.cpu.push_back(e->cpu_per_observation_us());
    out.missed.push_back(e->missed());
  }
  return out;
}

void print_phase(const PhaseResult& r, int observations, bool loaded) {
  std::printf("\n%s (%d observations each, interleaved in blocks of 250):\n", r.phase.c_str(),
              observations);
  std::printf("  %-9s %9s %9s %10s %8s %8s %10s %8s\n", "answerer", "p50 us", "p99 us", "max us",
              "p50/echo", "p99/echo", "cpu us/obs", "missed");
  for (std::size_t i = 0; i < r.names.size(); ++i) {
    std::printf("  %-9s %9.1f %9.1f %10.1f %8.2f %8.2f %10.1f %8d\n", r.names[i].c_str(), r.p50[i],
                r.p99[i], r.max[i], r.p50[i] / r.p50[0], r.p99[i] / r.p99[0], r.cpu[i],
                r.missed[i]);
  }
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
  bool with_load = true;
  std::vector<std::string> extra_args;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--observations") == 0 && i + 1 < argc) {
      observations = std::max(250, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--no-load") == 0) {
      with_load = false;
    } else if (std::strcmp(argv[i], "--server-arg") == 0 && i + 1 < argc) {
      extra_args.push_back(argv[++i]);
    } else if (std::strcmp(argv[i], "--help") == 0) {
      std::printf(
          "usage: serve_latency_benchmark [--observations N (5000)] [--no-load] "
          "[--server-arg _name:=value ...]\n");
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
  ros::AsyncSpinner spinner(1);
  spinner.start();
  {
    RoundTripClient e_echo("echo", 11, echo), e_defaults("defaults", 11, defaults),
        e_off("ood_off", 11, ood_off), e_every("ood_every", 11, ood_every);
    std::vector<RoundTripClient*> endpoints = {&e_echo, &e_defaults, &e_off, &e_every};
    if (!bench::wait_connected(endpoints)) {
      std::printf("an answerer did not connect\n");
    } else {
      const Eigen::VectorXd state = model.normalizer.state_mean;
      std::printf("policy 11-256-256-3, VAEs 256-256, OOD 16 samples, %u hardware threads\n",
                  std::thread::hardware_concurrency());
      const PhaseResult quiet = run_phase("quiet machine", endpoints, observations, state);
      print_phase(quiet, observations, false);
      if (with_load) {
        const std::string cores = std::to_string(std::thread::hardware_concurrency());
        const pid_t stress = spawn({"/usr/bin/stress-ng", "--cpu", cores, "--quiet"});
        std::this_thread::sleep_for(std::chrono::seconds(1));
        if (waitpid(stress, nullptr, WNOHANG) != 0) {
          std::printf("\nstress-ng did not start (scripts/install_deps.sh --bench installs it)\n");
        } else {
          const PhaseResult loaded =
              run_phase(("stress-ng --cpu " + cores).c_str(), endpoints, observations, state);
          print_phase(loaded, observations, true);
        }
        stop_group(stress);
      }
    }
    spinner.stop();
  }
  ros::shutdown();
  stop_group(ood_every);
  stop_group(ood_off);
  stop_group(defaults);
  stop_group(echo);
  stop_group(roscore);
  std::remove(model_path.c_str());
  rmdir(dir.c_str());
  return 0;
}
