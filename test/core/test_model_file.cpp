// Model file round trip, atomic writes and every corruption case.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "adr_imitation/core/model_file.h"
#include "adr_imitation/core/policy_runtime.h"
#include "adr_imitation/core/synthetic.h"
#include "adr_imitation/core/trainer.h"

namespace adr_imitation::core {
namespace {

const Model& trained_model() {
  static const Model model = [] {
    SyntheticProblemConfig problem_config;
    problem_config.suboptimal_episodes = 10;
    const SyntheticProblem problem = make_synthetic_problem(problem_config);
    TrainerConfig config = TrainerConfig::quick();
    config.vae_steps = 20;
    config.policy_steps = 20;
    TrainingResult result = train(problem.dataset, config);
    EXPECT_TRUE(result.ok()) << result.message;
    result.model.data_spec = "observation: [joint_states]\n";
    return result.model;
  }();
  return model;
}

class TempDir : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/adr_model_test_XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  static std::string read(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    std::ostringstream s;
    s << file.rdbuf();
    return s.str();
  }
  static void write(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
  }
  std::string dir_;
};

using ModelFile = TempDir;

TEST_F(ModelFile, RoundTripPreservesEverything) {
  const Model& model = trained_model();
  ASSERT_TRUE(save_model(path("m.adr"), model).ok);
  Model loaded;
  const FileStatus status = load_model(path("m.adr"), &loaded);
  ASSERT_TRUE(status.ok) << status.message;
  EXPECT_EQ(serialize_model(loaded), serialize_model(model));
  EXPECT_EQ(loaded.policy_parameters, model.policy_parameters);
  EXPECT_EQ(loaded.expert_vae_parameters, model.expert_vae_parameters);
  EXPECT_EQ(loaded.training_config, model.training_config);
  EXPECT_EQ(loaded.data_spec, model.data_spec);
  EXPECT_EQ(loaded.dataset_summary.samples, model.dataset_summary.samples);
  EXPECT_EQ(loaded.metrics.size(), model.metrics.size());
  // the loaded policy acts exactly like the original
  const PolicyRuntime a(model), b(loaded);
  Eigen::VectorXd s = Eigen::VectorXd::LinSpaced(model.observation_dim, -1, 1);
  Eigen::VectorXd out_a(model.action_dim), out_b(model.action_dim);
  a.act(s, out_a);
  b.act(s, out_b);
  EXPECT_EQ(out_a, out_b);
  // no temporary file is left behind
  EXPECT_EQ(std::system(("test -z \"$(ls '" + dir_ + "' | grep tmp)\"").c_str()), 0);
}

TEST_F(ModelFile, EveryTruncationIsRejected) {
  const std::string bytes = serialize_model(trained_model());
  for (std::size_t length :
       {std::size_t(0), std::size_t(5), std::size_t(8), std::size_t(20), std::size_t(24),
        std::size_t(100), bytes.size() / 2, bytes.size() - 1}) {
    Model model;
    const FileStatus status = deserialize_model(bytes.substr(0, length), "m.adr", &model);
    EXPECT_FALSE(status.ok) << length;
    if (length == 0) {
      EXPECT_EQ(status.message, "model file 'm.adr': file is empty");
    } else if (length < 8) {
      EXPECT_EQ(status.message, "model file 'm.adr': not an adr_imitation model file (bad magic)");
    } else if (length < 24) {
      EXPECT_EQ(status.message, "model file 'm.adr': truncated: " + std::to_string(length) +
                                    " bytes, the header alone needs 24");
    } else {
      EXPECT_EQ(status.message, "model file 'm.adr': truncated: header announces " +
                                    std::to_string(bytes.size() - 24) +
                                    " payload bytes, file holds " + std::to_string(length - 24));
    }
  }
}

TEST_F(ModelFile, CorruptedBytesFailTheChecksum) {
  const std::string bytes = serialize_model(trained_model());
  for (std::size_t offset :
       {std::size_t(24), std::size_t(40), bytes.size() / 3, bytes.size() - 1}) {
    std::string corrupted = bytes;
    corrupted[offset] = static_cast<char>(corrupted[offset] ^ 0x5A);
    Model model;
    const FileStatus status = deserialize_model(corrupted, "m.adr", &model);
    EXPECT_FALSE(status.ok);
    EXPECT_EQ(status.message, "model file 'm.adr': checksum mismatch: the file is corrupted");
  }
}

TEST_F(ModelFile, WrongMagicVersionAndTrailingBytes) {
  const std::string bytes = serialize_model(trained_model());
  Model model;
  std::string other = bytes;
  other[0] = 'X';
  EXPECT_EQ(deserialize_model(other, "m", &model).message,
            "model file 'm': not an adr_imitation model file (bad magic)");
  std::string version = bytes;
  const std::uint32_t future = 7;
  std::memcpy(&version[8], &future, 4);
  EXPECT_EQ(deserialize_model(version, "m", &model).message,
            "model file 'm': unsupported format version 7 (this build reads version 1)");
  EXPECT_EQ(deserialize_model(bytes + "xyz", "m", &model).message,
            "model file 'm': 3 unexpected bytes after the payload");
}

// re-frames a payload with a valid header and checksum, as a buggy writer would
std::string frame(const std::string& payload) {
  std::string bytes = "ADRMODEL";
  const std::uint32_t version = kModelFormatVersion;
  const std::uint64_t size = payload.size();
  const std::uint32_t crc = crc32(payload.data(), payload.size());
  bytes.append(reinterpret_cast<const char*>(&version), 4);
  bytes.append(reinterpret_cast<const char*>(&size), 8);
  bytes.append(reinterpret_cast<const char*>(&crc), 4);
  return bytes + payload;
}

TEST_F(ModelFile, MalformedPayloadWithAValidChecksumIsRejectedWithoutCrashing) {
  const std::string payload = serialize_model(trained_model()).substr(24);
  Model model;
  // a huge element count must not allocate: it is checked against the bytes left
  std::string huge = payload;
  const std::uint64_t count = std::uint64_t(1) << 40;
  std::memcpy(&huge[8], &count, 8);  // the state mean's length
  EXPECT_EQ(deserialize_model(frame(huge), "m", &model).message,
            "model file 'm': malformed normaliser at byte 40: length exceeds the file");
  // a payload cut short inside a section
  EXPECT_EQ(deserialize_model(frame(payload.substr(0, 30)), "m", &model).message,
            "model file 'm': malformed normaliser at byte 40: length exceeds the file");
  // wrong dimensions: the header says 9 observations while the networks have 8
  std::string dims = payload;
  const std::uint32_t nine = 9;
  std::memcpy(&dims[0], &nine, 4);
  EXPECT_EQ(deserialize_model(frame(dims), "m", &model).message,
            "model file 'm': inconsistent dimensions: normaliser has 8 observation dimensions, "
            "model 9");
}

TEST_F(ModelFile, CheckDimensionsNamesBothShapes) {
  EXPECT_EQ(trained_model().check_dimensions(8, 2), "");
  EXPECT_EQ(trained_model().check_dimensions(11, 2),
            "wrong dimensions: the model maps 8 observations to 2 actions, but 11 observations "
            "and 2 actions are expected");
}

TEST_F(ModelFile, MissingFileAndFailedSaveLeaveTheGoodFileAlone) {
  Model model;
  EXPECT_EQ(load_model(path("absent.adr"), &model).message,
            "cannot open model file '" + path("absent.adr") + "': No such file or directory");
  ASSERT_TRUE(save_model(path("good.adr"), trained_model()).ok);
  const std::string before = read(path("good.adr"));
  // an inconsistent model is refused and the good file is untouched
  Model broken = trained_model();
  broken.policy_parameters.resize(3);
  const FileStatus refused = save_model(path("good.adr"), broken);
  EXPECT_FALSE(refused.ok);
  EXPECT_EQ(refused.message,
            "refusing to write an inconsistent model: policy has 3 parameters, its shape needs " +
                std::to_string(trained_model().policy_shape.parameter_count()));
  EXPECT_EQ(read(path("good.adr")), before);
  // an unwritable destination fails cleanly
  const FileStatus unwritable = save_model(path("no/such/dir/m.adr"), trained_model());
  EXPECT_FALSE(unwritable.ok);
  EXPECT_NE(unwritable.message.find("cannot create"), std::string::npos);
}

TEST_F(ModelFile, NonFiniteParametersHaveTheirOwnMessage) {
  Model model = trained_model();
  model.policy_parameters(7) = std::numeric_limits<float>::quiet_NaN();
  // written the way a file from elsewhere would be: a valid checksum around NaN parameters
  write(path("nan.adr"), serialize_model(model));
  Model loaded;
  EXPECT_EQ(load_model(path("nan.adr"), &loaded).message,
            "model file '" + path("nan.adr") +
                "': non-finite values: the policy parameters hold NaN or Inf (first at index 7; "
                "a diverged training?)");
  model = trained_model();
  model.normalizer.state_scale(1) = std::numeric_limits<double>::infinity();
  write(path("inf.adr"), serialize_model(model));
  EXPECT_NE(load_model(path("inf.adr"), &loaded)
                .message.find("non-finite values: the normaliser's observation scales hold NaN "
                              "or Inf (first at index 1"),
            std::string::npos);
}

TEST_F(ModelFile, TheNextWriteRemovesTemporariesOfDeadWriters) {
  // a writer killed between its write and its rename left MODEL.tmp.<pid> behind
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0)
    _exit(0);
  ASSERT_EQ(waitpid(child, nullptr, 0), child);  // its pid is free now
  const std::string dead = path("m.adr.tmp." + std::to_string(child));
  const std::string live = path("m.adr.tmp.1");  // init: alive, writing, left alone
  const std::string other = path("other.adr.tmp." + std::to_string(child));
  for (const auto& file : {dead, live, other})
    write(file, "partial");
  ASSERT_TRUE(save_model(path("m.adr"), trained_model()).ok);
  EXPECT_FALSE(std::ifstream(dead).good()) << "the dead writer's temporary is still there";
  EXPECT_TRUE(std::ifstream(live).good());
  EXPECT_TRUE(std::ifstream(other).good());  // another model's: not this write's business
  Model loaded;
  EXPECT_TRUE(load_model(path("m.adr"), &loaded).ok);
}

}  // namespace
}  // namespace adr_imitation::core
