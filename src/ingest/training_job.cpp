#include "adr_imitation/ingest/training_job.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "adr_imitation/core/atomic_file.h"
#include "adr_imitation/core/gemm.h"
#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/thread_pool.h"
#include "adr_imitation/ingest/bag_check.h"

namespace adr_imitation::ingest {

namespace {

std::string scalar_text(const YAML::Node& node, const std::string& key, std::string* error) {
  if (node.IsScalar())
    return node.Scalar();
  if (node.IsSequence()) {
    std::string joined;
    for (std::size_t i = 0; i < node.size(); ++i) {
      if (!node[i].IsScalar()) {
        *error = "training config: " + key + ": must be a list of numbers";
        return "";
      }
      joined += (i ? "," : "") + node[i].Scalar();
    }
    return joined;
  }
  *error = "training config: " + key + ": must be a value or a list";
  return "";
}

// writes `text` to `path` atomically (core/atomic_file.h)
bool write_file(const std::string& path, const std::string& text, std::string* error) {
  *error = core::write_file_atomically(path, text);
  return error->empty();
}

std::string format(const char* pattern, double value) {
  char text[64];
  std::snprintf(text, sizeof(text), pattern, value);
  return text;
}

// the loss history of `phase`, each row ending with the CRC-32 of the model it belongs to
std::string csv_of_phase(const core::TrainingResult& result, const std::string& phase,
                         const std::string& model_crc32) {
  // columns: step, then every metric name seen in this phase, in first-seen order
  std::vector<std::string> names;
  std::set<std::string> seen;
  for (const core::LossRecord& record : result.history) {
    if (record.phase != phase)
      continue;
    for (const auto& [name, value] : record.values) {
      if (seen.insert(name).second)
        names.push_back(name);
    }
  }
  std::ostringstream out;
  out.precision(9);
  out << "step";
  for (const std::string& name : names)
    out << "," << name;
  out << ",model_crc32\n";
  for (const core::LossRecord& record : result.history) {
    if (record.phase != phase)
      continue;
    out << record.step;
    for (const std::string& name : names) {
      out << ",";
      for (const auto& [key, value] : record.values) {
        if (key == name) {
          out << value;
          break;
        }
      }
    }
    out << "," << model_crc32 << "\n";
  }
  return out.str();
}

// "bag 'a.bag' episode 3 (t 1.000-5.000, 200 pairs)", as the validation report names episodes
std::string episode_name(const IngestionReport& report, const WeightShare& episode) {
  char span[96];
  std::snprintf(span, sizeof(span), " episode %lld (t %.3f-%.3f, %lld pairs)",
                static_cast<long long>(episode.episode), episode.start, episode.end,
                static_cast<long long>(episode.samples));
  return "bag '" + report.bags[episode.bag].path + "'" + span;
}

// a number in its shortest form that reads back the same ("0.0005", not the model file's
// "0.00050000000000000001"; "1500", not "1.5e+03" unless the text has an exponent); other
// text as it is
std::string shortest(const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value))
    return text;
  const bool exponent = text.find_first_of("eE") != std::string::npos;
  for (int digits = 1; digits <= 17; ++digits) {
    char candidate[64];
    std::snprintf(candidate, sizeof(candidate), "%.*g", digits, value);
    const bool fits = exponent || std::string(candidate).find('e') == std::string::npos;
    if (fits && std::strtod(candidate, nullptr) == value)
      return candidate;
  }
  return text;
}

std::string percent(double fraction) {
  return format("%.1f%%", 100.0 * fraction);
}

std::string make_summary(const TrainingOutcome& outcome, const core::TrainerConfig& config,
                         double total_seconds) {
  std::ostringstream out;
  const core::DatasetSummary& d = outcome.report.summary;
  out << "summary\n";
  out << "  algorithm " << core::algorithm_name(config.algorithm);
  if (core::uses_density_models(config.algorithm))
    out << " (weights " << core::weight_mode_name(config.weight_mode) << ")";
  out << ", seed " << config.seed << "\n";
  out << "  hyperparameters: preset " << outcome.preset << ", ";
  if (outcome.changed.empty())
    out << "none differs from it\n";
  else
    out << outcome.changed.size() << " differ from it:\n";
  for (const auto& [key, value, preset_value] : outcome.changed)
    out << "    " << key << " = " << shortest(value) << " (default " << shortest(preset_value)
        << ")\n";
  out << "  dataset: " << d.samples << " samples (demonstration " << d.demonstration_samples
      << ", suboptimal " << d.suboptimal_samples << "), " << d.episodes << " episodes ("
      << d.demonstration_episodes << " demonstration), observation dim " << d.observation_min.size()
      << ", action dim " << d.action_min.size() << "\n";
  out << "  ingestion: " << outcome.report.messages() << " messages, " << outcome.report.pairs()
      << " pairs, " << outcome.report.dropped() << " dropped, "
      << format("%.2f s", outcome.report.seconds) << "\n";
  const core::TrainingResult& t = outcome.training;
  if (t.has_weight_statistics) {
    const core::WeightStatistics& w = t.weights;
    out << "  weights: mean " << format("%.4g", w.mean) << ", std " << format("%.4g", w.std)
        << ", min " << format("%.4g", w.min) << ", max " << format("%.4g", w.max)
        << ", clipped high " << format("%.1f%%", 100 * w.fraction_clipped_high)
        << ", demonstration mean " << format("%.4g", w.demonstration_mean) << ", suboptimal mean "
        << format("%.4g", w.suboptimal_mean) << ", separation AUC "
        << format("%.3f", w.separation_auc) << "\n";
    if (w.trust_bandwidth > 0.0) {
      out << "  trust region: scale " << format("%.4g", w.trust_scale)
          << (w.held_out_errors.empty() ? " (weight_support_scale)" : " (held out)")
          << ", bandwidth " << format("%.4g", w.trust_bandwidth)
          << " (normalised state units), mean trust of the auxiliary samples "
          << format("%.3f", w.auxiliary_trust) << "\n";
      if (!w.held_out_errors.empty()) {
        out << "  held-out action error by scale:";
        for (const auto& [scale, error] : w.held_out_errors) {
          out << " " << (scale > 0.0 ? format("%g", scale) : std::string("uniform")) << " "
              << format("%.4g", error);
        }
        out << "\n";
      }
    }
    if (w.temperature > 0.0) {
      out << "  weight temperature: " << format("%g", w.temperature)
          << (w.temperature_errors.empty() ? " (weight_temperature)" : " (held out)");
      if (!w.temperature_errors.empty()) {
        out << "; held-out action error by temperature:";
        for (const auto& [temperature, error] : w.temperature_errors) {
          out << " " << (temperature > 0.0 ? format("%g", temperature) : std::string("uniform"))
              << " " << format("%.4g", error);
        }
      }
      out << "\n";
    }
  }
  if (!outcome.shares.empty())
    out << describe_weight_shares(outcome.report, outcome.shares);
  else if (t.has_weight_statistics)
    out << "  weight shares: none (weight mode " << core::weight_mode_name(config.weight_mode)
        << " recomputes the weights on every batch)\n";
  for (const core::PhaseMetrics& phase : t.phases) {
    out << "  phase " << phase.phase << ": " << phase.steps << " steps, "
        << format("%.2f s", phase.seconds);
    for (const auto& [name, value] : phase.final_losses)
      out << ", " << name << " " << format("%.5g", value);
    out << "\n";
  }
  out << "  total time " << format("%.2f s", total_seconds) << " ("
      << core::product_pool().threads() << " threads, products "
      << core::gemm_kernel_name(core::gemm_kernel()) << ")\n";
  if (!outcome.model_path.empty())
    out << "  model " << outcome.model_path << " (crc32 " << outcome.model_crc32 << ")\n  report "
        << outcome.report_path << "\n";
  return out.str();
}

// bc_top ranks every episode by its return: with the returns taken from the markers, every
// role with bags must split at them
std::string check_returns_for_bc_top(const TrainingRequest& request) {
  const DataSpec& spec = request.spec;
  if (request.config.algorithm != core::Algorithm::kBcTop ||
      spec.reward.source != RewardSource::kEpisodeReturn)
    return "";
  for (const core::Source source : {core::Source::kDemonstration, core::Source::kSuboptimal}) {
    const bool demonstrations = source == core::Source::kDemonstration;
    const auto& bags = demonstrations ? request.demonstration_bags : request.suboptimal_bags;
    if (bags.empty() || spec.has_episode_returns(source))
      continue;
    return std::string("bc_top ranks every episode by its return, and the ") +
           (demonstrations ? "demonstration" : "suboptimal") +
           " bags' episodes have none: reward.source episode_return takes the returns from the "
           "markers, and " +
           spec.episodes_key(source) + ".split is " +
           episode_split_name(spec.episodes_of(source).split) +
           " (split them at the marker topic, or take rewards from a topic: reward.source topic)";
  }
  return "";
}

}  // namespace

std::string parse_training_config(const std::string& yaml_text, core::TrainerConfig* config,
                                  std::string* preset) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return std::string("training config: invalid YAML: ") + e.what();
  }
  if (!root || root.IsNull())
    return "";
  if (!root.IsMap())
    return "training config: must be a mapping of hyperparameter keys to values";
  if (root["preset"]) {
    const std::string name = root["preset"].IsScalar() ? root["preset"].Scalar() : "";
    if (!core::TrainerConfig::from_preset(name, config))
      return "training config: preset: unknown preset '" + name + "' (default, reference, quick)";
    if (preset != nullptr)
      *preset = name;
  }
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    if (key == "preset")
      continue;
    std::string error;
    const std::string value = scalar_text(item.second, key, &error);
    if (!error.empty())
      return error;
    error = config->set(key, value);
    if (!error.empty())
      return "training config: " + error;
  }
  return "";
}

std::string load_training_config(const std::string& path, core::TrainerConfig* config,
                                 std::string* preset) {
  std::ifstream file(path);
  if (!file)
    return "training config '" + path + "': cannot read the file";
  std::stringstream text;
  text << file.rdbuf();
  const std::string error = parse_training_config(text.str(), config, preset);
  return error.empty() ? "" : "'" + path + "': " + error;
}

std::string apply_overrides(const std::vector<std::string>& overrides, core::TrainerConfig* config,
                            std::string* preset) {
  for (const std::string& item : overrides) {
    const auto equals = item.find('=');
    if (equals == std::string::npos || equals == 0)
      return "override '" + item + "': expected key=value";
    if (item.substr(0, equals) == "preset") {
      if (!core::TrainerConfig::from_preset(item.substr(equals + 1), config))
        return "override '" + item + "': unknown preset (default, reference, quick)";
      if (preset != nullptr)
        *preset = item.substr(equals + 1);
      continue;
    }
    const std::string error = config->set(item.substr(0, equals), item.substr(equals + 1));
    if (!error.empty())
      return "override '" + item + "': " + error;
  }
  return "";
}

std::string closest_preset(const core::TrainerConfig& config) {
  std::string closest;
  std::size_t fewest = 0;
  for (const char* name : {"default", "reference", "quick"}) {
    core::TrainerConfig preset;
    core::TrainerConfig::from_preset(name, &preset);
    const std::size_t count = core::differences_from(config, preset).size();
    if (closest.empty() || count < fewest) {
      closest = name;
      fewest = count;
    }
  }
  return closest;
}

WeightShares weight_shares(const IngestionReport& report,
                           const std::vector<std::int64_t>& episode_ids,
                           const Eigen::VectorXf& weights) {
  WeightShares shares;
  if (static_cast<std::size_t>(weights.size()) != episode_ids.size())
    return {};
  // the dataset's episode ids are the bags' kept episodes, numbered in the report's order
  for (std::size_t b = 0; b < report.bags.size(); ++b) {
    const BagReport& bag = report.bags[b];
    WeightShare whole;
    whole.bag = b;
    shares.bags.push_back(whole);
    for (std::size_t e = 0; e < bag.kept_episodes.size(); ++e) {
      WeightShare episode;
      episode.bag = b;
      episode.episode = bag.kept_episodes[e].episode;
      episode.start = bag.kept_episodes[e].start;
      episode.end = bag.kept_episodes[e].end;
      shares.episodes.push_back(episode);
    }
  }
  double total = 0.0;
  for (std::size_t i = 0; i < episode_ids.size(); ++i) {
    const std::int64_t id = episode_ids[i];
    if (id < 0 || id >= static_cast<std::int64_t>(shares.episodes.size()))
      return {};
    WeightShare& episode = shares.episodes[id];
    const double weight = weights(static_cast<Eigen::Index>(i));
    episode.share += weight;
    ++episode.samples;
    shares.bags[episode.bag].share += weight;
    ++shares.bags[episode.bag].samples;
    total += weight;
  }
  if (!(total > 0.0))
    return {};
  for (auto* list : {&shares.bags, &shares.episodes}) {
    for (WeightShare& share : *list) {
      share.mean_weight = share.samples > 0 ? share.share / share.samples : 0.0;
      share.share /= total;
    }
  }
  return shares;
}

std::string describe_weight_shares(const IngestionReport& report, const WeightShares& shares) {
  if (shares.empty())
    return "";
  std::int64_t samples = 0;
  for (const WeightShare& bag : shares.bags)
    samples += bag.samples;
  std::ostringstream out;
  out << "  weight share by bag (of the total regression weight):\n";
  for (const WeightShare& bag : shares.bags) {
    const BagReport& source = report.bags[bag.bag];
    out << "    "
        << (source.source == core::Source::kDemonstration ? "demonstration" : "suboptimal")
        << " bag '" << source.path << "': " << percent(bag.share) << " of the weight, "
        << percent(samples > 0 ? static_cast<double>(bag.samples) / samples : 0.0)
        << " of the samples (" << bag.samples << "), mean weight "
        << format("%.4g", bag.mean_weight) << "\n";
  }
  // the episodes by mean weight, highest first (ties keep the dataset's order)
  std::vector<const WeightShare*> order;
  for (const WeightShare& episode : shares.episodes)
    order.push_back(&episode);
  std::stable_sort(order.begin(), order.end(), [](const WeightShare* a, const WeightShare* b) {
    return a->mean_weight > b->mean_weight;
  });
  const std::size_t top = std::min<std::size_t>(5, order.size());
  const std::size_t bottom = std::min<std::size_t>(5, order.size() - top);
  const auto line = [&](const WeightShare* episode) {
    out << "    " << episode_name(report, *episode) << ": mean weight "
        << format("%.4g", episode->mean_weight) << ", " << percent(episode->share)
        << " of the weight\n";
  };
  out << "  episodes by mean weight (" << order.size() << " episodes), top " << top << ":\n";
  for (std::size_t k = 0; k < top; ++k)
    line(order[k]);
  if (bottom > 0) {
    out << "  bottom " << bottom << ":\n";
    for (std::size_t k = order.size() - bottom; k < order.size(); ++k)
      line(order[k]);
  }
  return out.str();
}

std::string check_output_path(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty())
    return "no output path given for the model";
  const fs::path output(path);
  std::error_code ec;
  const fs::path directory = output.has_parent_path() ? output.parent_path() : fs::path(".");
  if (!fs::is_directory(directory, ec))
    return "output directory '" + directory.string() + "' does not exist";
  if (::access(directory.c_str(), W_OK) != 0)
    return "output directory '" + directory.string() + "' is not writable";
  if (fs::is_directory(output, ec))
    return "output path '" + path + "' is a directory, not a file";
  return "";
}

std::string check_training_request(const TrainingRequest& request) {
  if (std::string problem = check_output_path(request.output_path); !problem.empty())
    return problem;
  if (std::string problem = request.config.validate(); !problem.empty())
    return "training config: " + problem;
  core::TrainerConfig preset;
  if (!request.preset.empty() && !core::TrainerConfig::from_preset(request.preset, &preset))
    return "training config: unknown preset '" + request.preset + "' (default, reference, quick)";
  if (std::string problem = check_returns_for_bc_top(request); !problem.empty())
    return problem;
  for (const auto* bags : {&request.demonstration_bags, &request.suboptimal_bags}) {
    for (const std::string& bag : *bags) {
      if (std::string problem = check_bag_opens(bag); !problem.empty())
        return problem;
    }
  }
  return "";
}

const char* job_status_name(JobStatus status) {
  switch (status) {
    case JobStatus::kSucceeded:
      return "succeeded";
    case JobStatus::kBadInput:
      return "bad input";
    case JobStatus::kTrainingFailed:
      return "training failed";
    case JobStatus::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

TrainingOutcome run_training_job(const TrainingRequest& request,
                                 const core::ProgressCallback& progress,
                                 const std::atomic<bool>* cancel, const LogCallback& log) {
  const auto start = std::chrono::steady_clock::now();
  TrainingOutcome outcome;
  const auto fail = [&](JobStatus status, const std::string& message) {
    outcome.status = status;
    outcome.message = message;
    return outcome;
  };
  const auto say = [&](const std::string& line) {
    if (log)
      log(line);
  };

  // the output path and the bags first: a typo there must not cost a training run
  if (const std::string problem = check_training_request(request); !problem.empty())
    return fail(JobStatus::kBadInput, problem);
  // every path in the answer absolute: a relative one says nothing to a caller elsewhere
  std::error_code ec;
  const std::string output_path =
      std::filesystem::absolute(request.output_path, ec).lexically_normal().string();

  say("ingesting " + std::to_string(request.demonstration_bags.size()) + " demonstration and " +
      std::to_string(request.suboptimal_bags.size()) + " suboptimal bags");
  IngestionResult ingested =
      ingest_bags(request.spec, request.demonstration_bags, request.suboptimal_bags, cancel);
  outcome.report = ingested.report;
  if (!ingested.ok) {
    if (cancel != nullptr && cancel->load())
      return fail(JobStatus::kCancelled, "cancelled during ingestion");
    return fail(JobStatus::kBadInput, ingested.error);
  }
  say(ingested.report.to_text());

  say("training " + std::string(core::algorithm_name(request.config.algorithm)) + " on " +
      std::to_string(ingested.dataset.size()) + " samples");
  core::TrainingResult result = core::train(ingested.dataset, request.config, progress, cancel);
  for (const std::string& warning : result.warnings)
    say("warning: " + warning);
  switch (result.status) {
    case core::TrainingStatus::kSucceeded:
      break;
    case core::TrainingStatus::kInvalidConfig:
    case core::TrainingStatus::kInvalidData:
      outcome.training = std::move(result);
      return fail(JobStatus::kBadInput, outcome.training.message);
    case core::TrainingStatus::kCancelled:
      outcome.training = std::move(result);
      return fail(JobStatus::kCancelled, outcome.training.message);
    case core::TrainingStatus::kDiverged:
      outcome.training = std::move(result);
      return fail(JobStatus::kTrainingFailed,
                  outcome.training.message + " (the existing model, if any, is untouched)");
  }

  // the settings against the preset, and where the regression weight went
  outcome.preset = request.preset.empty() ? closest_preset(request.config) : request.preset;
  core::TrainerConfig defaults;
  core::TrainerConfig::from_preset(outcome.preset, &defaults);
  outcome.changed = core::differences_from(request.config, defaults);
  if (result.sample_weights.size() > 0)
    outcome.shares =
        weight_shares(ingested.report, ingested.dataset.episode_ids, result.sample_weights);

  core::Model model = std::move(result.model);
  model.data_spec = to_yaml(ingested.resolved_spec);
  model.training_config.emplace_back("preset", outcome.preset);
  // wall times stay out of the model file: same seed, data and build give the same bytes
  outcome.metrics = model.metrics;
  for (const auto& metric : ingested.report.metrics()) {
    outcome.metrics.push_back(metric);
    const std::string& name = metric.first;
    const bool wall_time = name.size() >= 8 && name.compare(name.size() - 8, 8, "_seconds") == 0;
    if (!wall_time)
      model.metrics.push_back(metric);
  }
  outcome.training = std::move(result);
  if (cancel != nullptr && cancel->load())
    return fail(JobStatus::kCancelled, "cancelled before saving");

  say("saving " + output_path);
  std::uint32_t crc = 0;
  const core::FileStatus saved = core::save_model(output_path, model, &crc);
  if (!saved.ok)
    return fail(JobStatus::kTrainingFailed, "cannot write the model: " + saved.message);
  outcome.model_path = output_path;
  outcome.model_crc32 = core::format_crc32(crc);

  // The report and the metrics beside the model, each naming the model by its CRC-32: a kill
  // after the model's rename leaves the previous model's files, and they must not pass for the
  // new model's.
  std::string error;
  outcome.report_path = output_path + ".report.txt";
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome.summary = make_summary(outcome, request.config, seconds);
  const std::string report = "model crc32 " + outcome.model_crc32 + " " + output_path + "\n" +
                             ingested.report.to_text() + outcome.summary;
  if (!write_file(outcome.report_path, report, &error))
    say("warning: " + error);
  for (const core::PhaseMetrics& phase : outcome.training.phases) {
    const std::string path = output_path + "." + phase.phase + ".csv";
    if (write_file(path, csv_of_phase(outcome.training, phase.phase, outcome.model_crc32), &error))
      outcome.csv_paths.push_back(path);
    else
      say("warning: " + error);
  }
  outcome.message = "wrote " + output_path;
  return outcome;
}

}  // namespace adr_imitation::ingest
