// Ingestion and training at scale (prints figures):
//   - ingestion throughput (messages/s) on bags with >= 1M messages (observation + action);
//   - peak memory (max RSS) after ingestion and after a training run on the 1M transitions;
//   - wall time of every training phase.
//   adr_ingest_benchmark [--transitions N (1000000)] [--dir DIR (/tmp)] [--set key=value ...]
// The bags (about 150 bytes per message) are written to DIR and removed at the end.
#include <adr_imitation/Action.h>
#include <adr_imitation/EpisodeResult.h>
#include <adr_imitation/Observation.h>
#include <rosbag/bag.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "adr_imitation/core/trainer.h"
#include "adr_imitation/ingest/bag_ingest.h"
#include "adr_imitation/ingest/training_job.h"

namespace {

using namespace adr_imitation;

double peak_rss_mb() {
  struct rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // kilobytes on Linux
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// a sim-like bag: 11-dim observations, 3-dim actions at 50 Hz, an EpisodeResult every 500 steps
void write_bag(const std::string& path, long transitions, double quality, unsigned seed) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  adr_imitation::Observation observation;
  adr_imitation::Action action;
  observation.data.resize(11);
  action.data.resize(3);
  std::srand(seed);
  double episode_return = 0.0;
  const int episode_length = 500;
  for (long k = 0; k < transitions; ++k) {
    const ros::Time t(1.0 + 0.02 * static_cast<double>(k));
    const double phase = 0.01 * static_cast<double>(k % episode_length);
    for (int i = 0; i < 11; ++i)
      observation.data[i] = std::sin(phase * (i + 1)) + 0.01 * (std::rand() % 100);
    for (int i = 0; i < 3; ++i) {
      const double expert = std::tanh(observation.data[i] - observation.data[i + 3]);
      const double noise = (std::rand() % 2001 - 1000) / 1000.0;
      action.data[i] = quality * expert + (1 - quality) * noise;
    }
    episode_return +=
        -std::abs(action.data[0] - std::tanh(observation.data[0] - observation.data[3]));
    observation.header.stamp = t;
    action.header.stamp = t;
    action.observation_stamp = t;
    bag.write("/adr/observation", t, observation);
    bag.write("/adr/action", t, action);
    if ((k + 1) % episode_length == 0) {
      adr_imitation::EpisodeResult result;
      result.header.stamp = t + ros::Duration(0.01);
      result.episode_return = episode_return;
      result.length = episode_length;
      bag.write("/adr/episode_result", result.header.stamp, result);
      episode_return = 0.0;
    }
  }
  bag.close();
}

}  // namespace

int main(int argc, char** argv) {
  long transitions = 1000000;
  std::string dir = "/tmp";
  std::vector<std::string> overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--transitions" && i + 1 < argc) {
      transitions = std::atol(argv[++i]);
    } else if (arg == "--dir" && i + 1 < argc) {
      dir = argv[++i];
    } else if (arg == "--set" && i + 1 < argc) {
      overrides.push_back(argv[++i]);
    } else {
      const bool help = arg == "--help";
      std::fprintf(help ? stdout : stderr,
                   "usage: adr_ingest_benchmark [--transitions N] [--dir DIR] [--set k=v ...]\n");
      return help ? 0 : 2;
    }
  }
  const long demo_transitions = std::max(1000L, transitions / 20);
  const long suboptimal_transitions = transitions - demo_transitions;
  const std::string prefix = dir + "/adr_ingest_benchmark_" + std::to_string(::getpid());
  const std::string demo_bag = prefix + "_demo.bag", suboptimal_bag = prefix + "_sub.bag";

  auto start = std::chrono::steady_clock::now();
  write_bag(demo_bag, demo_transitions, 0.95, 1);
  write_bag(suboptimal_bag, suboptimal_transitions, 0.4, 2);
  const double write_seconds = seconds_since(start);
  const double bag_mb =
      (std::filesystem::file_size(demo_bag) + std::filesystem::file_size(suboptimal_bag)) / 1e6;
  std::printf("bags: %ld transitions (%ld demonstration), %.0f MB, written in %.1f s\n",
              transitions, demo_transitions, bag_mb, write_seconds);
  const double rss_before = peak_rss_mb();

  // ingestion
  start = std::chrono::steady_clock::now();
  ingest::IngestionResult ingested =
      ingest::ingest_bags(ingest::default_data_spec(), {demo_bag}, {suboptimal_bag});
  const double ingest_seconds = seconds_since(start);
  if (!ingested.ok) {
    std::fprintf(stderr, "ingestion failed: %s\n", ingested.error.c_str());
    return 1;
  }
  const double messages = static_cast<double>(ingested.report.messages());
  std::printf(
      "ingestion: %.0f messages, %lld pairs in %.2f s = %.0f messages/s "
      "(%.0f pairs/s)\n",
      messages, static_cast<long long>(ingested.report.pairs()), ingest_seconds,
      messages / ingest_seconds, ingested.report.pairs() / ingest_seconds);
  std::printf("peak RSS: %.0f MB before ingestion, %.0f MB after ingestion\n", rss_before,
              peak_rss_mb());

  // training on all transitions (quick preset unless overridden)
  core::TrainerConfig config = core::TrainerConfig::quick();
  config.vae_steps = 500;
  config.policy_steps = 500;
  config.stable_weight_samples = 8;
  const std::string error = ingest::apply_overrides(overrides, &config);
  if (!error.empty()) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  std::printf(
      "training %s on %lld transitions (vae_steps %lld, policy_steps %lld, hidden %d, "
      "stable_weight_samples %d, threads %d)\n",
      core::algorithm_name(config.algorithm), static_cast<long long>(ingested.dataset.size()),
      static_cast<long long>(config.vae_steps), static_cast<long long>(config.policy_steps),
      config.vae_hidden[0], config.stable_weight_samples, config.threads);
  start = std::chrono::steady_clock::now();
  const core::TrainingResult result = core::train(ingested.dataset, config);
  const double train_seconds = seconds_since(start);
  if (!result.ok()) {
    std::fprintf(stderr, "training failed: %s\n", result.message.c_str());
    return 1;
  }
  for (const core::PhaseMetrics& phase : result.phases)
    std::printf("  phase %-15s %8lld steps %8.2f s\n", phase.phase.c_str(),
                static_cast<long long>(phase.steps), phase.seconds);
  std::printf("  total           %17.2f s\n", train_seconds);
  std::printf("peak RSS after training on 1M-scale data: %.0f MB (target < 2048 MB)\n",
              peak_rss_mb());

  std::filesystem::remove(demo_bag);
  std::filesystem::remove(suboptimal_bag);
  return 0;
}
