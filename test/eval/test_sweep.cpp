// The benchmark sweep's cells: enumeration, spec checks, the record format (exact round trip,
// checksum, truncation), the record states a resume relies on, the merge's report of missing
// cells, and that a cell's result does not depend on what ran before it in the process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "adr_imitation/core/atomic_file.h"
#include "adr_imitation/eval/experiment.h"
#include "adr_imitation/eval/sweep.h"
#include "adr_imitation/sim/builtin_tasks.h"

namespace adr_imitation::eval {
namespace {

SweepSpec tiny_spec() {
  SweepSpec spec;
  spec.tasks = {"pendulum"};
  spec.regimes = {"medium"};
  spec.demos = {2};
  spec.algorithms = {"bc_all", "adr:stable_clipped"};
  spec.seeds = 2;
  spec.suboptimal_episodes = 3;
  spec.eval_episodes = 1;
  spec.base = core::TrainerConfig::quick();
  spec.base.vae_hidden = {16, 16};
  spec.base.policy_hidden = {16, 16};
  spec.base.vae_steps = 40;
  spec.base.policy_steps = 60;
  spec.base.vae_batch_size = 32;
  spec.base.policy_batch_size = 32;
  spec.base.progress_interval = 20;
  return spec;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string temporary_directory() {
  char name[] = "/tmp/adr_sweep_test.XXXXXX";
  const char* made = ::mkdtemp(name);
  EXPECT_NE(made, nullptr);
  return made ? made : "";
}

CellRecord example_record() {
  CellRecord record;
  record.cell.task = "pendulum";
  record.cell.regime = "imperfect_medium_expert";
  record.cell.demos = 5;
  record.cell.algorithm = "adr:stable_clipped";
  record.cell.seed = 2;
  record.configuration = "0a1b2c3d";
  record.build = "deadbeef";
  record.trained = true;
  record.message = "";
  record.mean_return = -123.456789012345678;
  record.normalized_score = 87.654321098765432;
  record.weight_auc = std::nan("");
  record.train_seconds = 1.0 / 3.0;
  record.history = {{"vae_expert", 20, "elbo", 0.1 + 0.2}, {"policy", 60, "loss", 1e-300}};
  return record;
}

TEST(SweepCells, EnumeratedInTableOrderWithUniqueIds) {
  SweepSpec spec = tiny_spec();
  spec.regimes = {"medium", "imperfect_replay"};
  spec.demos = {1, 5};
  const std::vector<SweepCell> cells = enumerate_cells(spec);
  ASSERT_EQ(cells.size(), 1u * 2 * 2 * 2 * 2);
  std::set<std::string> ids;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(cells[i].index, static_cast<int>(i));
    ids.insert(cells[i].id());
  }
  EXPECT_EQ(ids.size(), cells.size());
  // the algorithm is the innermost loop, then the seed
  EXPECT_EQ(cells[0].id(), "pendulum.medium.LfD1.bc_all.seed0");
  EXPECT_EQ(cells[1].id(), "pendulum.medium.LfD1.adr-stable_clipped.seed0");
  EXPECT_EQ(cells[2].id(), "pendulum.medium.LfD1.bc_all.seed1");
  EXPECT_EQ(cells[15].id(), "pendulum.imperfect_replay.LfD5.adr-stable_clipped.seed1");
}

TEST(SweepCells, SpecProblemsAreNamed) {
  SweepSpec spec = tiny_spec();
  EXPECT_EQ(check_spec(spec), "");
  spec.tasks = {"pendulum", "humanoid"};
  EXPECT_EQ(check_spec(spec),
            "unknown task 'humanoid' (built-in tasks: pendulum, cartpole, reacher, mobile_base, "
            "arm)");
  spec = tiny_spec();
  spec.regimes = {"expert"};
  EXPECT_EQ(check_spec(spec),
            "unknown data regime 'expert' (medium, replay, medium_expert, imperfect_medium, "
            "imperfect_replay, imperfect_medium_expert, failing_medium, failing_replay, "
            "failing_medium_expert)");
  spec = tiny_spec();
  spec.algorithms = {"bc_all", "adr:sharp"};
  EXPECT_EQ(check_spec(spec), "unknown weight mode 'sharp'");
  spec = tiny_spec();
  spec.seeds = 0;
  EXPECT_EQ(check_spec(spec), "--seeds must be >= 1, got 0");
  spec = tiny_spec();
  spec.base.dwbc_eta = 2.0;
  spec.algorithms = {"dwbc"};
  EXPECT_EQ(check_spec(spec),
            "invalid training config for dwbc: dwbc_eta must be in (0, 1) (the demonstrations' "
            "share of the data; got 2)");
}

TEST(SweepRecord, RoundTripIsExact) {
  const CellRecord record = example_record();
  CellRecord decoded;
  std::string error;
  ASSERT_TRUE(decode_record(encode_record(record), decoded, error)) << error;
  EXPECT_EQ(decoded.cell.id(), record.cell.id());
  EXPECT_EQ(decoded.configuration, record.configuration);
  EXPECT_EQ(decoded.build, record.build);
  EXPECT_TRUE(decoded.trained);
  EXPECT_EQ(decoded.mean_return, record.mean_return);
  EXPECT_EQ(decoded.normalized_score, record.normalized_score);
  EXPECT_TRUE(std::isnan(decoded.weight_auc));
  EXPECT_EQ(decoded.train_seconds, record.train_seconds);
  ASSERT_EQ(decoded.history.size(), 2u);
  EXPECT_EQ(decoded.history[0].phase, "vae_expert");
  EXPECT_EQ(decoded.history[0].step, 20);
  EXPECT_EQ(decoded.history[0].value, 0.1 + 0.2);
  EXPECT_EQ(decoded.history[1].value, 1e-300);
  // a failed training keeps its message (on one line)
  CellRecord failed = record;
  failed.trained = false;
  failed.message = "dataset rejected:\nno demonstrations";
  ASSERT_TRUE(decode_record(encode_record(failed), decoded, error)) << error;
  EXPECT_FALSE(decoded.trained);
  EXPECT_EQ(decoded.message, "dataset rejected: no demonstrations");
}

TEST(SweepRecord, DamageIsDetected) {
  const std::string text = encode_record(example_record());
  CellRecord decoded;
  std::string error;
  // cut anywhere before the end: truncated or no valid checksum
  for (std::size_t size : {std::size_t{0}, text.size() / 2, text.size() - 1}) {
    EXPECT_FALSE(decode_record(text.substr(0, size), decoded, error)) << size;
  }
  EXPECT_FALSE(decode_record(text.substr(0, text.size() / 2), decoded, error));
  EXPECT_EQ(error, "truncated (no checksum line)");
  // one changed digit of the score
  std::string damaged = text;
  const std::size_t digit = damaged.find("normalized_score 8") + 17;
  damaged[digit] = '9';
  EXPECT_FALSE(decode_record(damaged, decoded, error));
  EXPECT_EQ(error.rfind("checksum mismatch (stored ", 0), 0u) << error;
}

TEST(SweepRecord, DigestsFollowTheConfigurationNotTheSeed) {
  SweepSpec spec = tiny_spec();
  const std::string digest = configuration_digest(spec);
  EXPECT_EQ(digest.size(), 8u);
  spec.base.seed = 42;
  EXPECT_EQ(configuration_digest(spec), digest);
  spec.base.policy_steps += 1;
  EXPECT_NE(configuration_digest(spec), digest);
  spec = tiny_spec();
  spec.eval_episodes += 1;
  EXPECT_NE(configuration_digest(spec), digest);
  EXPECT_EQ(build_digest(), build_digest());
  EXPECT_EQ(build_digest().size(), 8u);
}

TEST(SweepRecord, StatesOfAResume) {
  const std::string root = temporary_directory();
  const std::string output = root + "/a/new/folder";  // created by the first write
  const SweepSpec spec = tiny_spec();
  const std::vector<SweepCell> cells = enumerate_cells(spec);
  const std::string configuration = configuration_digest(spec), build = build_digest();
  CellRecord record = example_record();
  record.cell = cells[1];
  record.configuration = configuration;
  record.build = build;
  CellRecord read;
  std::string why;
  EXPECT_EQ(read_record(output, cells[1], configuration, build, read, why), RecordState::kMissing);
  ASSERT_EQ(write_record(output, record), "");
  EXPECT_EQ(read_record(output, cells[1], configuration, build, read, why), RecordState::kComplete);
  EXPECT_EQ(read.normalized_score, record.normalized_score);
  EXPECT_EQ(read_record(output, cells[1], "ffffffff", build, read, why), RecordState::kForeign);
  EXPECT_EQ(why, record_path(output, cells[1]) + " was made under training configuration " +
                     configuration + ", this sweep's is ffffffff");
  EXPECT_EQ(read_record(output, cells[1], configuration, "ffffffff", read, why),
            RecordState::kForeign);
  // a record cut short (a copy interrupted on a shared file system) runs again
  const std::string text = encode_record(record);
  ASSERT_EQ(
      core::write_file_atomically(record_path(output, cells[1]), text.substr(0, text.size() - 5)),
      "");
  EXPECT_EQ(read_record(output, cells[1], configuration, build, read, why), RecordState::kCorrupt);
  EXPECT_EQ(why, record_path(output, cells[1]) + ": truncated (no checksum line)");
  std::filesystem::remove_all(root);
}

TEST(SweepMerge, MissingCellsAreReportedWithTheirLogs) {
  const std::string output = temporary_directory();
  const SweepSpec spec = tiny_spec();
  const std::vector<SweepCell> cells = enumerate_cells(spec);
  ASSERT_EQ(cells.size(), 4u);
  // cells 0, 1 and 3 finished (3 with a failed training); cell 2 died and left only its log
  for (int index : {0, 1, 3}) {
    CellRecord record = example_record();
    record.cell = cells[index];
    record.configuration = configuration_digest(spec);
    record.build = build_digest();
    record.normalized_score = 10.0 * (index + 1);
    if (index == 3) {
      record.trained = false;
      record.message = "policy loss is not finite at step 12";
    }
    ASSERT_EQ(write_record(output, record), "");
  }
  ASSERT_TRUE(std::filesystem::create_directory(output + "/logs"));
  std::ofstream(log_path(output, cells[2])) << "killed\n";
  std::ofstream(log_path(output, cells[3])) << "failed\n";
  const MergeSummary summary = merge_sweep(output, spec);
  EXPECT_EQ(summary.error, "");
  EXPECT_EQ(summary.complete, 3);
  EXPECT_EQ(summary.training_failed, 1);
  ASSERT_EQ(summary.incomplete.size(), 1u);
  EXPECT_EQ(summary.incomplete[0],
            "pendulum.medium.LfD2.bc_all.seed1: missing (log: " + log_path(output, cells[2]) + ")");
  const std::string csv = read_text(output + "/results.csv");
  EXPECT_NE(csv.find("\npendulum,medium,2,bc_all,1,nan,nan,nan,nan,missing," +
                     log_path(output, cells[2]) + "\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("\npendulum,medium,2,bc_all,0,-123.457,10,nan,0.333333,ok,\n"),
            std::string::npos)
      << csv;
  // a failed training is a result: its row says so and names its log
  EXPECT_NE(csv.find("\npendulum,medium,2,adr:stable_clipped,1,-123.457,40,nan,0.333333,"
                     "training_failed," +
                     log_path(output, cells[3]) + "\n"),
            std::string::npos)
      << csv;
  const std::string table = read_text(output + "/results.md");
  EXPECT_EQ(summary.table, table);
  // one of two seeds of each algorithm has a score: bc_all 10, ADR 20
  EXPECT_NE(table.find("| pendulum | medium | LfD(2) | 10.0 ± 0.0 (1 of 2 seeds) | 20.0 ± 0.0 (1 "
                       "of 2 seeds) |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| pendulum.medium.LfD2.adr-stable_clipped.seed1 | training_failed | "
                       "policy loss is not finite at step 12 | " +
                       log_path(output, cells[3]) + " |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| pendulum.medium.LfD2.bc_all.seed1 | missing |  | " +
                       log_path(output, cells[2]) + " |"),
            std::string::npos)
      << table;
  std::filesystem::remove_all(output);
}

TEST(SweepCell, ResultDoesNotDependOnWhatRanBefore) {
  const SweepSpec spec = tiny_spec();
  const std::vector<SweepCell> cells = enumerate_cells(spec);
  auto loaded = sim::Environment::load(sim::builtin_task_path("pendulum"));
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  auto dataset_of = [&](const SweepCell& cell) {
    core::Dataset dataset;
    std::string error;
    EXPECT_TRUE(make_cell_dataset(*loaded.env, spec, cell, dataset, error)) << error;
    return dataset;
  };
  // cell 3 alone, then after cells 0..2 in the same process and environment
  CellRecord alone = run_cell(spec, cells[3], *loaded.env, dataset_of(cells[3]));
  ASSERT_TRUE(alone.trained) << alone.message;
  for (int index : {0, 1, 2})
    run_cell(spec, cells[index], *loaded.env, dataset_of(cells[index]));
  CellRecord after = run_cell(spec, cells[3], *loaded.env, dataset_of(cells[3]));
  alone.train_seconds = after.train_seconds = 0.0;  // the only field that may differ
  EXPECT_EQ(encode_record(after), encode_record(alone));
  EXPECT_TRUE(std::isfinite(alone.normalized_score));
  EXPECT_FALSE(std::isnan(alone.weight_auc));  // ADR reports its weight separation
}

}  // namespace
}  // namespace adr_imitation::eval
