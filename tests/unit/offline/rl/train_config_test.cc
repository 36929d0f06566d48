// Config files: the schema names unknown keys and out-of-range values with their JSON pointer.
#include "offline/rl/train_config.h"

#include <gtest/gtest.h>

#include <fstream>

#include "offline/json_schema/json_schema.h"

namespace acas::offline {
namespace {

std::string error_of(const std::string& text) {
  try {
    train_config_from_json(nlohmann::json::parse(text), "train.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TrainConfig, EmptyConfigIsTheDefaults) {
  const TrainConfig c = train_config_from_json(nlohmann::json::object(), "x");
  EXPECT_EQ(c.hidden, (std::vector<std::uint16_t>{64, 64, 64}));
  EXPECT_EQ(c.reward.alert, -0.01);
  EXPECT_EQ(c.reward.reversal, -0.05);
  EXPECT_EQ(c.reward.cease_alert, -0.05);
  EXPECT_EQ(c.reward.combined_opening, 0.0);
}

TEST(TrainConfig, ReadsTheCombinedOpeningCostAndRefusesOneOutOfRange) {
  const TrainConfig c = train_config_from_json(
      nlohmann::json::parse(R"({"reward": {"combined_opening": -0.05}})"), "x");
  EXPECT_EQ(c.reward.combined_opening, -0.05);
  EXPECT_EQ(to_json(c)["reward"]["combined_opening"], -0.05);
  EXPECT_EQ(train_config_from_json(to_json(c), "x").reward.combined_opening, -0.05);
  EXPECT_NE(config_hash(c), config_hash(TrainConfig{}));
  for (const char* bad :
       {R"({"reward": {"combined_opening": 0.5}})", R"({"reward": {"combined_opening": -2}})"}) {
    const std::string e = error_of(bad);
    EXPECT_NE(e.find("/reward/combined_opening"), std::string::npos) << e;
  }
}

// The hashes that studies, checkpoints and manifests recorded before the combined-opening cost
// existed: off, it is not in the canonical form, so they still match. A preset edited on
// purpose updates its hash here.
TEST(TrainConfig, TheCombinedOpeningCostOffLeavesConfigHashesAsTheyWere) {
  EXPECT_FALSE(to_json(TrainConfig{})["reward"].contains("combined_opening"));
  EXPECT_EQ(config_hash(TrainConfig{}),
            "b1e632bb9f40a00a35984ea57be8625321a72b88c4ca9211e352beaccf129090");
  const std::string path = std::string(ACAS_CONFIGS_DIR) + "/train-paper.json";
  EXPECT_EQ(
      config_hash(train_config_from_json(load_json_config(path, train_config_schema()), path)),
      "df12cb1e7c9e6588981a60b6a4e267a4e06b272473c6fe3baaad63cc44259c8a");
}

TEST(TrainConfig, RoundTripsThroughJson) {
  TrainConfig c;
  c.hidden = {128, 32};
  c.learner.target_update = TargetUpdate::kPolyak;
  c.learner.loss = Loss::kMse;
  c.learner.precision = Precision::kBf16;
  c.encounters.cpa_time_s = {20.0, 30.0};
  const TrainConfig back = train_config_from_json(to_json(c), "x");
  EXPECT_EQ(to_json(back), to_json(c));
  EXPECT_EQ(config_hash(back), config_hash(c));
  c.seed = 2;
  EXPECT_NE(config_hash(back), config_hash(c));
  EXPECT_EQ(back.learner.precision, Precision::kBf16);
  EXPECT_EQ(train_config_from_json(nlohmann::json::object(), "x").learner.precision,
            Precision::kFp32);
}

TEST(TrainConfig, ErrorsNameTheFileAndThePlace) {
  std::string e = error_of(R"({"dqn": {"lerning_rate": 0.001}})");
  EXPECT_NE(e.find("train.json"), std::string::npos) << e;
  EXPECT_NE(e.find("/dqn/lerning_rate"), std::string::npos) << e;
  EXPECT_NE(e.find("learning_rate"), std::string::npos) << e;  // the suggestion
  e = error_of(R"({"reward": {"alert": 0.5}})");
  EXPECT_NE(e.find("/reward/alert"), std::string::npos) << e;
  e = error_of(R"({"network": {"hidden": [64, 1024]}})");
  EXPECT_NE(e.find("/network/hidden/1"), std::string::npos) << e;
  e = error_of(R"({"encounters": {"cpa_time_s": [40, 20]}})");
  EXPECT_NE(e.find("/encounters"), std::string::npos) << e;
  e = error_of(R"({"exploration": {"epsilon_start": 0.1, "epsilon_end": 0.5}})");
  EXPECT_NE(e.find("/exploration"), std::string::npos) << e;
  e = error_of(R"({"dqn": {"precision": "fp16"}})");
  EXPECT_NE(e.find("/dqn/precision"), std::string::npos) << e;
  e = error_of(R"({"total_steps": "many"})");
  EXPECT_NE(e.find("/total_steps"), std::string::npos) << e;
}

TEST(TrainConfig, ShippedPresetsValidate) {
  for (const char* name : {"train-small.json", "train-paper.json"}) {
    const std::string path = std::string(ACAS_CONFIGS_DIR) + "/" + name;
    EXPECT_NO_THROW(train_config_from_json(load_json_config(path, train_config_schema()), path))
        << path;
  }
}

}  // namespace
}  // namespace acas::offline
