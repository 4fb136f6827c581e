#include "adr_imitation/eval/sweep.h"

#include <link.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "adr_imitation/core/atomic_file.h"
#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/statistics.h"
#include "adr_imitation/core/trainer.h"
#include "adr_imitation/core/weighting.h"
#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/sim/builtin_tasks.h"

namespace adr_imitation::eval {

namespace {

constexpr const char* kRecordHeader = "adr_imitation sweep record 1";

std::string hex32(std::uint32_t value) {
  char text[9];
  std::snprintf(text, sizeof(text), "%08x", value);
  return text;
}

std::string exact(double value) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", value);
  return text;
}

std::string comma_list(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& name : names)
    list += (list.empty() ? "" : ", ") + name;
  return list;
}

// "algorithm[:weight_mode]" -> config; "default" is the product's default algorithm and weight
// mode, whatever they are in this build; "" or the problem
std::string apply_variant(const std::string& variant, core::TrainerConfig& config) {
  if (variant == "default") {
    const core::TrainerConfig product = core::TrainerConfig::product_default();
    config.algorithm = product.algorithm;
    config.weight_mode = product.weight_mode;
    return "";
  }
  const std::size_t colon = variant.find(':');
  const std::string algorithm = variant.substr(0, colon);
  if (!core::parse_algorithm(algorithm, &config.algorithm))
    return "unknown algorithm '" + algorithm + "'";
  if (colon != std::string::npos &&
      !core::parse_weight_mode(variant.substr(colon + 1), &config.weight_mode))
    return "unknown weight mode '" + variant.substr(colon + 1) + "'";
  return "";
}

bool read_file(const std::string& path, std::string& bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return false;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  bytes = buffer.str();
  return static_cast<bool>(in) || in.eof();
}

bool file_exists(const std::string& path) {
  std::error_code error;
  return std::filesystem::exists(path, error);
}

// the shared objects whose code decides a result: the package's libraries and MuJoCo
int collect_object(struct dl_phdr_info* info, std::size_t, void* data) {
  const std::string name = info->dlpi_name ? info->dlpi_name : "";
  if (name.find("libadr_") != std::string::npos || name.find("libmujoco") != std::string::npos)
    static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

bool same_cell(const SweepCell& a, const SweepCell& b) {
  return a.task == b.task && a.regime == b.regime && a.demos == b.demos &&
         a.algorithm == b.algorithm && a.seed == b.seed;
}

const char* state_name(RecordState state) {
  switch (state) {
    case RecordState::kMissing:
      return "missing";
    case RecordState::kCorrupt:
      return "corrupt";
    case RecordState::kForeign:
      return "other_sweep";
    case RecordState::kComplete:
      return "complete";
  }
  return "?";
}

}  // namespace

std::string SweepCell::id() const {
  std::string variant = algorithm;
  for (char& c : variant) {
    if (c == ':')
      c = '-';
  }
  return task + "." + regime + ".LfD" + std::to_string(demos) + "." + variant + ".seed" +
         std::to_string(seed);
}

std::vector<SweepCell> enumerate_cells(const SweepSpec& spec) {
  std::vector<SweepCell> cells;
  for (const std::string& task : spec.tasks) {
    for (const std::string& regime : spec.regimes) {
      for (int demos : spec.demos) {
        for (int seed = 0; seed < spec.seeds; ++seed) {
          for (const std::string& algorithm : spec.algorithms) {
            SweepCell cell;
            cell.index = static_cast<int>(cells.size());
            cell.task = task;
            cell.regime = regime;
            cell.demos = demos;
            cell.algorithm = algorithm;
            cell.seed = seed;
            cells.push_back(cell);
          }
        }
      }
    }
  }
  return cells;
}

std::string check_spec(const SweepSpec& spec) {
  if (spec.tasks.empty() || spec.regimes.empty() || spec.demos.empty() || spec.algorithms.empty())
    return "the sweep needs at least one task, regime, demonstration count and algorithm";
  const std::vector<std::string>& known_tasks = sim::builtin_task_names();
  for (const std::string& task : spec.tasks) {
    if (std::find(known_tasks.begin(), known_tasks.end(), task) == known_tasks.end())
      return "unknown task '" + task + "' (built-in tasks: " + comma_list(known_tasks) + ")";
  }
  for (const std::string& regime : spec.regimes) {
    const std::string error = regime_error(regime);
    if (!error.empty())
      return error;
  }
  for (int demos : spec.demos) {
    if (demos < 1)
      return "demonstration counts must be >= 1, got " + std::to_string(demos);
  }
  for (const std::string& algorithm : spec.algorithms) {
    core::TrainerConfig scratch = spec.base;
    const std::string error = apply_variant(algorithm, scratch);
    if (!error.empty())
      return error;
    const std::string invalid = scratch.validate();
    if (!invalid.empty())
      return "invalid training config for " + algorithm + ": " + invalid;
  }
  if (spec.seeds < 1)
    return "--seeds must be >= 1, got " + std::to_string(spec.seeds);
  if (spec.suboptimal_episodes < 1)
    return "--suboptimal-episodes must be >= 1, got " + std::to_string(spec.suboptimal_episodes);
  if (spec.eval_episodes < 1)
    return "--eval-episodes must be >= 1, got " + std::to_string(spec.eval_episodes);
  return "";
}

std::string configuration_digest(const SweepSpec& spec) {
  core::TrainerConfig config = spec.base;
  config.seed = 0;  // each cell sets its own
  std::string text;
  for (const auto& [key, value] : config.to_key_values())
    text += key + "=" + value + "\n";
  text += "suboptimal_episodes=" + std::to_string(spec.suboptimal_episodes) + "\n";
  text += "eval_episodes=" + std::to_string(spec.eval_episodes) + "\n";
  return hex32(core::crc32(text.data(), text.size()));
}

std::string build_digest() {
  // once per process, at its first call: a rebuild while the process runs must not change
  // the digest of the code it runs
  static const std::string digest = [] {
    std::vector<std::string> objects = {"/proc/self/exe"};
    dl_iterate_phdr(collect_object, &objects);
    std::string digests;
    for (const std::string& path : objects) {
      std::string bytes;
      if (!read_file(path, bytes))
        bytes = "unreadable " + path;
      digests += hex32(core::crc32(bytes.data(), bytes.size()));
    }
    return hex32(core::crc32(digests.data(), digests.size()));
  }();
  return digest;
}

bool make_cell_dataset(sim::Environment& env, const SweepSpec& spec, const SweepCell& cell,
                       core::Dataset& dataset, std::string& error, SampleOrigins* origins) {
  return make_task_dataset(env, cell.regime, cell.demos, spec.suboptimal_episodes,
                           static_cast<std::uint64_t>(cell.seed) + 1, dataset, error, origins);
}

std::uint64_t evaluation_seed(const SweepCell& cell) {
  return 900000 + 100 * static_cast<std::uint64_t>(cell.seed);
}

CellRecord run_cell(const SweepSpec& spec, const SweepCell& cell, sim::Environment& env,
                    const core::Dataset& dataset, core::Model* model_out,
                    const SampleOrigins* origins) {
  CellRecord record;
  record.cell = cell;
  record.configuration = configuration_digest(spec);
  record.build = build_digest();
  core::TrainerConfig config = spec.base;
  const std::string variant_error = apply_variant(cell.algorithm, config);
  if (!variant_error.empty()) {
    record.message = variant_error;
    return record;
  }
  config.seed = static_cast<std::uint64_t>(cell.seed);
  const core::TrainingResult result = core::train(dataset, config);
  for (const auto& phase : result.phases)
    record.train_seconds += phase.seconds;
  for (const core::LossRecord& loss : result.history) {
    for (const auto& [metric, value] : loss.values)
      record.history.push_back({loss.phase, loss.step, metric, value});
  }
  if (origins != nullptr && result.sample_weights.size() == dataset.size()) {
    for (const auto& [name, share] : weight_shares(result.sample_weights, *origins))
      record.history.push_back({"weight_share", 0, name, share});
  }
  record.weight_auc = result.has_weight_statistics ? result.weights.separation_auc : std::nan("");
  record.trained = result.ok();
  if (!result.ok()) {
    record.message = result.message;
    record.mean_return = record.normalized_score = std::nan("");
    return record;
  }
  const sim::EvaluationSummary summary =
      evaluate_model(env, result.model, spec.eval_episodes, evaluation_seed(cell));
  record.mean_return = summary.mean_return;
  record.normalized_score = summary.mean_score;
  if (model_out)
    *model_out = result.model;
  return record;
}

std::string encode_record(const CellRecord& record) {
  std::string message = record.message;
  for (char& c : message) {
    if (c == '\n' || c == '\r')
      c = ' ';
  }
  const SweepCell& cell = record.cell;
  std::string text = std::string(kRecordHeader) + "\n";
  text += "cell " + cell.task + " " + cell.regime + " " + std::to_string(cell.demos) + " " +
          cell.algorithm + " " + std::to_string(cell.seed) + "\n";
  text += "configuration " + record.configuration + "\n";
  text += "build " + record.build + "\n";
  text += std::string("trained ") + (record.trained ? "1" : "0") + "\n";
  text += "message " + message + "\n";
  text += "mean_return " + exact(record.mean_return) + "\n";
  text += "normalized_score " + exact(record.normalized_score) + "\n";
  text += "weight_auc " + exact(record.weight_auc) + "\n";
  text += "train_seconds " + exact(record.train_seconds) + "\n";
  for (const CellRecord::Loss& loss : record.history) {
    text += "loss " + loss.phase + " " + std::to_string(loss.step) + " " + loss.metric + " " +
            exact(loss.value) + "\n";
  }
  text += "crc32 " + hex32(core::crc32(text.data(), text.size())) + "\n";
  return text;
}

bool decode_record(const std::string& text, CellRecord& record, std::string& error) {
  // the checksum line closes the record; anything cut before it is truncated
  const std::size_t last = text.rfind("crc32 ");
  if (text.empty() || text.back() != '\n' || last == std::string::npos ||
      (last != 0 && text[last - 1] != '\n')) {
    error = "truncated (no checksum line)";
    return false;
  }
  const std::string stored = text.substr(last + 6, text.size() - last - 7);
  const std::string computed = hex32(core::crc32(text.data(), last));
  if (stored != computed) {
    error = "checksum mismatch (stored " + stored + ", computed " + computed + ")";
    return false;
  }
  record = CellRecord();
  std::istringstream lines(text.substr(0, last));
  std::string line;
  int number = 0;
  auto fail = [&](const std::string& what) {
    error = "line " + std::to_string(number) + ": " + what;
    return false;
  };
  auto number_of = [&](const std::string& word, double& value) {
    char* end = nullptr;
    value = std::strtod(word.c_str(), &end);
    return !word.empty() && end && *end == '\0';
  };
  int fields = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (number == 1) {
      if (line != kRecordHeader)
        return fail("not a sweep record");
      continue;
    }
    const std::size_t space = line.find(' ');
    const std::string key = line.substr(0, space);
    const std::string value = space == std::string::npos ? "" : line.substr(space + 1);
    std::istringstream words(value);
    if (key == "cell") {
      SweepCell& cell = record.cell;
      if (!(words >> cell.task >> cell.regime >> cell.demos >> cell.algorithm >> cell.seed))
        return fail("malformed cell");
      ++fields;
    } else if (key == "configuration") {
      record.configuration = value;
      ++fields;
    } else if (key == "build") {
      record.build = value;
      ++fields;
    } else if (key == "trained") {
      if (value != "0" && value != "1")
        return fail("malformed trained flag");
      record.trained = value == "1";
      ++fields;
    } else if (key == "message") {
      record.message = value;
    } else if (key == "mean_return" || key == "normalized_score" || key == "weight_auc" ||
               key == "train_seconds") {
      double parsed = 0.0;
      if (!number_of(value, parsed))
        return fail("malformed " + key);
      (key == "mean_return"        ? record.mean_return
       : key == "normalized_score" ? record.normalized_score
       : key == "weight_auc"       ? record.weight_auc
                                   : record.train_seconds) = parsed;
      ++fields;
    } else if (key == "loss") {
      CellRecord::Loss loss;
      std::string value_text, extra;
      if (!(words >> loss.phase >> loss.step >> loss.metric >> value_text) || (words >> extra) ||
          !number_of(value_text, loss.value))
        return fail("malformed loss");
      record.history.push_back(loss);
    } else {
      return fail("unknown field '" + key + "'");
    }
  }
  if (fields != 8) {
    error = "incomplete (" + std::to_string(fields) + " of 8 fields)";
    return false;
  }
  return true;
}

std::string record_path(const std::string& output, const SweepCell& cell) {
  return output + "/cells/" + cell.id() + ".record";
}

std::string log_path(const std::string& output, const SweepCell& cell) {
  return output + "/logs/" + cell.id() + ".log";
}

std::string write_record(const std::string& output, const CellRecord& record) {
  std::error_code error;
  std::filesystem::create_directories(output + "/cells", error);
  if (error)
    return "cannot create '" + output + "/cells': " + error.message();
  return core::write_file_atomically(record_path(output, record.cell), encode_record(record));
}

RecordState read_record(const std::string& output, const SweepCell& cell,
                        const std::string& configuration, const std::string& build,
                        CellRecord& record, std::string& why) {
  const std::string path = record_path(output, cell);
  std::string text;
  if (!file_exists(path) || !read_file(path, text))
    return RecordState::kMissing;
  std::string error;
  if (!decode_record(text, record, error)) {
    why = path + ": " + error;
    return RecordState::kCorrupt;
  }
  if (!same_cell(record.cell, cell)) {
    why = path + " holds another cell (" + record.cell.id() + ")";
    return RecordState::kForeign;
  }
  if (record.configuration != configuration) {
    why = path + " was made under training configuration " + record.configuration +
          ", this sweep's is " + configuration;
    return RecordState::kForeign;
  }
  if (record.build != build) {
    why = path + " was made by build " + record.build + ", this build is " + build;
    return RecordState::kForeign;
  }
  record.cell.index = cell.index;
  return RecordState::kComplete;
}

namespace {

// The weight diagnostic of results.md: per cell and weighting algorithm, the mean over the
// seeds of each share of the regression weight (weight_shares()), in percent; "" without any.
std::string weight_share_table(
    const SweepSpec& spec,
    const std::map<std::vector<std::string>, std::map<std::string, std::vector<double>>>& shares) {
  if (shares.empty())
    return "";
  const std::vector<std::pair<std::string, std::string>> columns = {
      {"demonstration", "demonstrations"}, {"demonstration_q1", "demo q1 (nearest the expert)"},
      {"demonstration_q2", "demo q2"},     {"demonstration_q3", "demo q3"},
      {"demonstration_q4", "demo q4"},     {"noisy_expert", "aux noisy expert"},
      {"degraded", "aux degraded"},        {"random", "aux random"}};
  std::ostringstream table;
  table << "\nWeight shares (% of the total regression weight, mean over the seeds): all "
           "demonstrations, their quarters by the distance of their action to the clean "
           "scripted expert's, and the auxiliary data by the behaviour that produced it.\n\n"
           "| task | regime | demos | algorithm |";
  for (const auto& column : columns)
    table << " " << column.second << " |";
  table << "\n|---|---|---|---|";
  for (std::size_t i = 0; i < columns.size(); ++i)
    table << "---|";
  table << "\n";
  for (const std::string& task : spec.tasks) {
    for (const std::string& regime : spec.regimes) {
      for (int demos : spec.demos) {
        for (const std::string& algorithm : spec.algorithms) {
          const auto found = shares.find({task, regime, std::to_string(demos), algorithm});
          if (found == shares.end())
            continue;
          table << "| " << task << " | " << regime << " | LfD(" << demos << ") | " << algorithm
                << " |";
          for (const auto& column : columns) {
            const auto values = found->second.find(column.first);
            char text[32];
            if (values == found->second.end())
              std::snprintf(text, sizeof(text), " – |");
            else
              std::snprintf(text, sizeof(text), " %.1f |",
                            100.0 * core::mean_and_std(values->second).mean);
            table << text;
          }
          table << "\n";
        }
      }
    }
  }
  return table.str();
}

// The training cost per algorithm: mean and maximum training seconds over its trained cells.
std::string training_time_table(const SweepSpec& spec,
                                const std::map<std::string, std::vector<double>>& seconds) {
  if (seconds.empty())
    return "";
  std::ostringstream table;
  table << "\nTraining time per cell (s, threads " << spec.base.threads
        << "; 0 = the available cores):\n\n| algorithm | mean | max | cells |\n|---|---|---|---|\n";
  for (const std::string& algorithm : spec.algorithms) {
    const auto found = seconds.find(algorithm);
    if (found == seconds.end())
      continue;
    char text[128];
    std::snprintf(text, sizeof(text), "| %s | %.1f | %.1f | %zu |\n", algorithm.c_str(),
                  core::mean_and_std(found->second).mean,
                  *std::max_element(found->second.begin(), found->second.end()),
                  found->second.size());
    table << text;
  }
  return table.str();
}

}  // namespace

MergeSummary merge_sweep(const std::string& output, const SweepSpec& spec) {
  MergeSummary summary;
  const std::string configuration = configuration_digest(spec);
  const std::string build = build_digest();
  std::ostringstream csv, metrics, failures;
  csv << "task,regime,demos,algorithm,seed,mean_return,normalized_score,weight_auc,"
         "train_seconds,status,log\n";
  metrics << "task,regime,demos,algorithm,seed,phase,step,metric,value\n";
  metrics.precision(7);
  // (task, regime, demos, algorithm) -> scores of the trained seeds
  std::map<std::vector<std::string>, std::vector<double>> scores;
  // the same key -> weight diagnostic metric -> its values over the seeds
  std::map<std::vector<std::string>, std::map<std::string, std::vector<double>>> shares;
  std::map<std::string, std::vector<double>> train_seconds;  // algorithm -> per trained cell
  for (const SweepCell& cell : enumerate_cells(spec)) {
    CellRecord record;
    std::string why;
    const RecordState state = read_record(output, cell, configuration, build, record, why);
    const std::string log = log_path(output, cell);
    const std::string shown_log = file_exists(log) ? log : "";
    csv << cell.task << "," << cell.regime << "," << cell.demos << "," << cell.algorithm << ","
        << cell.seed << ",";
    if (state != RecordState::kComplete) {
      csv << "nan,nan,nan,nan," << state_name(state) << "," << shown_log << "\n";
      std::string line = cell.id() + ": " + state_name(state);
      if (!why.empty())
        line += " (" + why + ")";
      line += shown_log.empty() ? " (no log)" : " (log: " + shown_log + ")";
      summary.incomplete.push_back(line);
      failures << "| " << cell.id() << " | " << state_name(state) << " | " << why << " | "
               << shown_log << " |\n";
      continue;
    }
    ++summary.complete;
    csv << record.mean_return << "," << record.normalized_score << "," << record.weight_auc << ","
        << record.train_seconds << "," << (record.trained ? "ok" : "training_failed") << ","
        << (record.trained ? "" : shown_log) << "\n";
    const std::vector<std::string> key = {cell.task, cell.regime, std::to_string(cell.demos),
                                          cell.algorithm};
    if (record.trained) {
      scores[key].push_back(record.normalized_score);
      train_seconds[cell.algorithm].push_back(record.train_seconds);
      for (const CellRecord::Loss& loss : record.history) {
        if (loss.phase == "weight_share")
          shares[key][loss.metric].push_back(loss.value);
      }
    } else {
      ++summary.training_failed;
      failures << "| " << cell.id() << " | training_failed | " << record.message << " | "
               << shown_log << " |\n";
    }
    for (const CellRecord::Loss& loss : record.history) {
      metrics << cell.task << "," << cell.regime << "," << cell.demos << "," << cell.algorithm
              << "," << cell.seed << "," << loss.phase << "," << loss.step << "," << loss.metric
              << "," << loss.value << "\n";
    }
  }

  // the Markdown table: one row per (task, regime, demos), one column per algorithm
  std::ostringstream table;
  table << "| task | regime | demos |";
  for (const std::string& algorithm : spec.algorithms)
    table << " " << algorithm << " |";
  table << "\n|---|---|---|";
  for (std::size_t i = 0; i < spec.algorithms.size(); ++i)
    table << "---|";
  table << "\n";
  for (const std::string& task : spec.tasks) {
    for (const std::string& regime : spec.regimes) {
      for (int demos : spec.demos) {
        table << "| " << task << " | " << regime << " | LfD(" << demos << ") |";
        for (const std::string& algorithm : spec.algorithms) {
          const auto& trained = scores[{task, regime, std::to_string(demos), algorithm}];
          char text[96];
          if (trained.empty()) {
            std::snprintf(text, sizeof(text), " n/a |");
          } else {
            const core::MeanStd mean = core::mean_and_std(trained);
            const int count = static_cast<int>(trained.size());
            if (count == spec.seeds)
              std::snprintf(text, sizeof(text), " %.1f ± %.1f |", mean.mean, mean.std);
            else
              std::snprintf(text, sizeof(text), " %.1f ± %.1f (%d of %d seeds) |", mean.mean,
                            mean.std, count, spec.seeds);
          }
          table << text;
        }
        table << "\n";
      }
    }
  }
  table << weight_share_table(spec, shares) << training_time_table(spec, train_seconds);
  if (!failures.str().empty()) {
    table << "\nCells without a score (they run again when the sweep is resumed, except failed "
             "trainings, which are results):\n\n| cell | status | detail | log |\n|---|---|---|"
             "---|\n"
          << failures.str();
  }
  summary.table = table.str();
  for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"results.csv", csv.str()},
                                    {"metrics.csv", metrics.str()},
                                    {"results.md", summary.table}}) {
    const std::string error = core::write_file_atomically(output + "/" + name, bytes);
    if (!error.empty() && summary.error.empty())
      summary.error = error;
  }
  return summary;
}

}  // namespace adr_imitation::eval
