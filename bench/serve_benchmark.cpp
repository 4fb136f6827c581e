// Benchmark of the policy server (prints figures):
//   1. in-process: PolicyRuntime::act() and ServingCore::on_observation() (guards, clamp, and
//      with the OOD monitor) for a 17-256-256-6 policy (target act() <= 3 us median);
//   2. over ROS: the policy_server_node in another process on a private roscore, this process
//      publishing adr_imitation/Observation and receiving adr_imitation/Action:
//      observation -> action round trip p50/p99/max over 10000 ping-pong observations
//      (targets p50 <= 150 us, p99 <= 500 us), and a 5000 obs/s stream (sustained rate,
//      answered share, latency).
//   serve_benchmark [--no-ros]
#include <adr_imitation/Action.h>
#include <adr_imitation/LoadPolicy.h>
#include <adr_imitation/Observation.h>
#include <fcntl.h>
#include <ros/ros.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"
#include "adr_imitation/serve/serving_core.h"
#include "private_master.h"
#include "process_group.h"
#include "timing.h"

namespace {

using namespace adr_imitation;
using Clock = std::chrono::steady_clock;

using bench::now_seconds;
using bench::percentile;

core::Model train_model(const std::vector<int>& vae_hidden) {
  return bench::train_sized_model(17, 6, vae_hidden, {256, 256}, 100);
}

// median over batches of `per_batch` calls of the time per call (us)
template <typename Body>
double median_call_us(Body&& body, int batches = 200, int per_batch = 500) {
  std::vector<double> per_call;
  for (int b = 0; b < batches; ++b) {
    const auto start = Clock::now();
    for (int i = 0; i < per_batch; ++i)
      body(i);
    per_call.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count() /
                       per_batch);
  }
  return percentile(per_call, 0.5);
}

void bench_in_process(const core::Model& model, const core::Model& model_big_vae) {
  std::printf("in-process (17-256-256-6 policy):\n");
  const core::PolicyRuntime runtime(model);
  Eigen::VectorXd observation = model.normalizer.state_mean, action(6);
  const double act_us = median_call_us([&](int i) {
    observation(0) = 1e-4 * i;
    runtime.act(observation.data(), action.data());
  });
  std::printf("  PolicyRuntime::act()                         median %6.2f us %s\n", act_us,
              act_us <= 3.0 ? "(<= 3 us ok)" : "(> 3 us !)");
  auto bench_core = [&](const char* label, const core::Model& m, serve::SafetyConfig config) {
    serve::ServingCore core(config);
    serve::LoadResult loaded = serve::make_served_policy(m, "bench", 0, config, {});
    core.slot().publish(std::move(loaded.policy));
    Eigen::VectorXd obs = m.normalizer.state_mean;
    const double us = median_call_us(
        [&](int i) {
          obs(0) = 1e-4 * i;
          core.on_observation(obs.data(), obs.size(), 1e-3 * i);
        },
        100, 200);
    std::printf("  ServingCore::on_observation %-17s median %6.2f us\n", label, us);
  };
  serve::SafetyConfig guards;
  guards.ood_enabled = false;
  bench_core("(guards, clamp)", model, guards);
  serve::SafetyConfig ood;
  ood.max_change = {0.1};
  bench_core("+ OOD 64-64 VAE", model, ood);
  bench_core("+ OOD 256-256 VAE", model_big_vae, ood);
  ood.ood_samples = 4;
  bench_core("+ OOD 256, L=4", model_big_vae, ood);
}

using adr_imitation::bench::spawn;
using adr_imitation::bench::stop_group;

// the client side: publishes observations, records when each answer arrives
class Client {
 public:
  Client() {
    pub_ = node_.advertise<adr_imitation::Observation>("adr/observation", 20000);
    sub_ = node_.subscribe("adr/action", 20000, &Client::on_action, this,
                           ros::TransportHints().tcpNoDelay());
    spinner_.start();
    msg_.data.resize(17, 0.0);
  }
  // joins the spinner before the members its callback writes are destroyed
  ~Client() { spinner_.stop(); }
  bool connected() const { return pub_.getNumSubscribers() > 0 && sub_.getNumPublishers() > 0; }

  void send(std::uint32_t id, const Eigen::VectorXd& observation) {
    msg_.header.seq = id;
    msg_.header.stamp = ros::Time(1.0 + 1e-6 * id);
    std::copy(observation.data(), observation.data() + observation.size(), msg_.data.begin());
    pub_.publish(msg_);
  }
  // blocks until the answer of `id` arrived (false after `timeout` s)
  bool wait(std::uint32_t id, double timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, std::chrono::duration<double>(timeout),
                        [&] { return last_answered_ >= static_cast<long>(id); });
  }
  std::vector<double> arrivals() {
    std::lock_guard<std::mutex> lock(mutex_);
    return arrival_;
  }
  void reset(std::size_t count) {
    std::lock_guard<std::mutex> lock(mutex_);
    arrival_.assign(count, -1.0);
    last_answered_ = -1;
  }

 private:
  void on_action(const adr_imitation::Action::ConstPtr& msg) {
    const double t = now_seconds();
    const auto id = static_cast<long>(std::llround((msg->observation_stamp.toSec() - 1.0) * 1e6));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (id >= 0 && id < static_cast<long>(arrival_.size()) && arrival_[id] < 0) {
        arrival_[id] = t;
      }
      last_answered_ = std::max(last_answered_, id);
    }
    cv_.notify_one();
  }

  ros::NodeHandle node_;
  ros::Publisher pub_;
  ros::Subscriber sub_;
  ros::AsyncSpinner spinner_{1};
  adr_imitation::Observation msg_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<double> arrival_;
  long last_answered_ = -1;
};

void print_latency(const char* label, const std::vector<double>& latency_us) {
  std::printf("  %s: p50 %6.1f us  p99 %6.1f us  max %7.1f us  (%zu observations)\n", label,
              percentile(latency_us, 0.5), percentile(latency_us, 0.99),
              latency_us.empty() ? 0.0 : *std::max_element(latency_us.begin(), latency_us.end()),
              latency_us.size());
}

void bench_ros(const core::Model& model) {
  Client client;
  for (int i = 0; i < 200 && !client.connected(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (!client.connected()) {
    std::printf("  the server did not connect\n");
    return;
  }
  Eigen::VectorXd observation = model.normalizer.state_mean;

  // ping-pong: one observation in flight
  const int warmup = 500, count = 10000;
  client.reset(warmup + count);
  std::vector<double> sent(warmup + count), latency;
  int lost = 0;
  for (int i = 0; i < warmup + count; ++i) {
    observation(0) = model.normalizer.state_mean(0) + 1e-4 * (i % 100);
    sent[i] = now_seconds();
    client.send(static_cast<std::uint32_t>(i), observation);
    if (!client.wait(static_cast<std::uint32_t>(i), 0.5))
      ++lost;
  }
  std::vector<double> arrival = client.arrivals();
  for (int i = warmup; i < warmup + count; ++i) {
    if (arrival[i] > 0)
      latency.push_back((arrival[i] - sent[i]) * 1e6);
  }
  std::printf("over ROS (policy_server_node in another process, TCPROS, tcpNoDelay):\n");
  print_latency("ping-pong observation -> action round trip", latency);
  const double p50 = percentile(latency, 0.5), p99 = percentile(latency, 0.99);
  std::printf("    targets p50 <= 150 us %s, p99 <= 500 us %s; %d unanswered\n",
              p50 <= 150 ? "ok" : "MISSED", p99 <= 500 ? "ok" : "MISSED", lost);

  // a stream at 5000 obs/s for 3 s
  const int stream = 15000;
  const double period = 1.0 / 5000.0;
  client.reset(stream);
  sent.assign(stream, 0.0);
  const double start = now_seconds();
  for (int i = 0; i < stream; ++i) {
    const double due = start + i * period;
    while (now_seconds() < due) {
      const double left = due - now_seconds();
      if (left > 200e-6)
        std::this_thread::sleep_for(std::chrono::duration<double>(left - 100e-6));
    }
    sent[i] = now_seconds();
    client.send(static_cast<std::uint32_t>(i), observation);
  }
  const double send_end = now_seconds();
  client.wait(static_cast<std::uint32_t>(stream - 1), 2.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  arrival = client.arrivals();
  latency.clear();
  double last_arrival = start;
  for (int i = 0; i < stream; ++i) {
    if (arrival[i] > 0) {
      latency.push_back((arrival[i] - sent[i]) * 1e6);
      last_arrival = std::max(last_arrival, arrival[i]);
    }
  }
  const double rate = static_cast<double>(latency.size()) / (last_arrival - start);
  std::printf("  stream at 5000 obs/s: sent %.0f obs/s, answered %zu of %d at %.0f obs/s %s\n",
              stream / (send_end - start), latency.size(), stream, rate,
              rate >= 5000 * 0.98 && latency.size() == static_cast<std::size_t>(stream)
                  ? "(>= 5000 ok)"
                  : "(MISSED)");
  print_latency("stream observation -> action latency", latency);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--help") == 0) {
    std::printf(
        "usage: serve_benchmark [--no-ros]\nThe policy server's throughput and latency, in-process "
        "and through ROS (a private roscore;\n"
        "--no-ros: in-process only).\n");
    return 0;
  }
  const bool with_ros = !(argc > 1 && std::strcmp(argv[1], "--no-ros") == 0);
  const core::Model model = train_model({64, 64});
  const core::Model model_big_vae = train_model({256, 256});
  bench_in_process(model, model_big_vae);
  if (!with_ros)
    return 0;

  char pattern[] = "/tmp/serve_benchmark_XXXXXX";
  const std::string dir = mkdtemp(pattern);
  const std::string model_path = dir + "/bench.adrmodel";
  if (!core::save_model(model_path, model).ok)
    return 1;
  const pid_t roscore = adr_imitation::bench::start_private_master(argc, argv, "serve_benchmark");
  if (roscore < 0)
    return 1;
  // the server with its defaults (clamp, guards, OOD monitor with the 64-64 VAE, 16 samples)
  // except: no Float64MultiArray, no stale watchdog, a queue for the stream
  const pid_t server =
      spawn({POLICY_SERVER_BIN, "__name:=policy_server", "_model_path:=" + model_path,
             "_publish_command:=false", "_stale_timeout:=0", "_queue_size:=20000"});
  bench_ros(model);
  ros::shutdown();
  stop_group(server);
  stop_group(roscore);
  std::remove(model_path.c_str());
  rmdir(dir.c_str());
  return 0;
}
