// The hyperparameters that differ from a preset (core::differences_from()), which the training
// report lists: none against itself, one per changed key with both values as text, in the order
// of to_key_values().
#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <vector>

#include "adr_imitation/core/trainer_config.h"

namespace adr_imitation::core {
namespace {

TEST(TrainerConfigDifferences, NoneAgainstItself) {
  for (const char* preset : {"default", "reference", "quick"}) {
    TrainerConfig config;
    ASSERT_TRUE(TrainerConfig::from_preset(preset, &config)) << preset;
    EXPECT_TRUE(differences_from(config, config).empty()) << preset;
  }
}

TEST(TrainerConfigDifferences, OneChangedKeyWithItsValueAndTheDefault) {
  const TrainerConfig defaults = TrainerConfig::product_default();
  TrainerConfig config = defaults;
  ASSERT_EQ(config.set("weight_temperature", "4"), "");
  EXPECT_EQ(differences_from(config, defaults),
            (std::vector<ConfigDifference>{{"weight_temperature", "4", "1"}}));
  // the other way round the values swap
  EXPECT_EQ(differences_from(defaults, config),
            (std::vector<ConfigDifference>{{"weight_temperature", "1", "4"}}));
}

TEST(TrainerConfigDifferences, InTheOrderOfTheKeysWithListsAndNamesAsText) {
  const TrainerConfig defaults = TrainerConfig::quick();
  TrainerConfig config = defaults;
  ASSERT_EQ(config.set("policy_hidden", "32,16"), "");
  ASSERT_EQ(config.set("algorithm", "dwbc"), "");
  ASSERT_EQ(config.set("weighted_sampling", "false"), "");
  ASSERT_EQ(config.set("seed", "7"), "");
  ASSERT_EQ(config.set("policy_learning_rate", "0.25"), "");
  EXPECT_EQ(differences_from(config, defaults),
            (std::vector<ConfigDifference>{{"algorithm", "dwbc", "adr_no_ade"},
                                           {"seed", "7", "0"},
                                           {"weighted_sampling", "false", "true"},
                                           {"policy_hidden", "32,16", "64,64"},
                                           {"policy_learning_rate", "0.25", "0.001"}}));
  // a key set to the preset's own value is no difference
  ASSERT_EQ(config.set("policy_hidden", "64,64"), "");
  EXPECT_EQ(differences_from(config, defaults).size(), 4u);
}

TEST(TrainerConfigDifferences, BetweenPresetsTheKeysTheQuickPresetChanges) {
  std::vector<std::string> keys;
  for (const auto& [key, value, reference] :
       differences_from(TrainerConfig::quick(), TrainerConfig::product_default()))
    keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"threads", "vae_hidden", "vae_batch_size", "vae_steps",
                                            "stable_weight_samples", "policy_hidden",
                                            "policy_batch_size", "policy_steps"}));
}

}  // namespace
}  // namespace adr_imitation::core
