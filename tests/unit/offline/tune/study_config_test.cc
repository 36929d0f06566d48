// The study config: defaults, the training config inline or by path, and one clear message for
// bounds outside [-1, 0], inverted bounds, unknown keys and an initial design larger than the
// study.
#include "offline/tune/study_config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "offline/json_schema/json_schema.h"
#include "offline/sim/encounter_file.h"
#include "offline/tune/study.h"

namespace acas::offline::tune {
namespace {

using nlohmann::json;

std::string error_of(const json& document) {
  try {
    study_config_from_json(document, "t.json", ".");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(StudyConfigTest, DefaultsAreThePapersStudy) {
  const StudyConfig c = study_config_from_json({{"training", json::object()}}, "t.json", ".");
  EXPECT_EQ(c.space.names, (std::vector<std::string>{"alert", "reversal", "cease_alert"}));
  EXPECT_EQ(c.seeds_per_trial, 3u);
  EXPECT_EQ(c.executor.kind, ExecutorKind::kLocal);
  EXPECT_EQ(c.proposer.pending, optimize::PendingStrategy::kKrigingBeliever);
}

TEST(StudyConfigTest, RoundTripsThroughItsResolvedJson) {
  const json document = {{"training", {{"network", {{"hidden", {16, 16}}}}}},
                         {"parameters", {{{"name", "alert"}, {"lower", -0.5}, {"upper", -0.1}}}},
                         {"trials", 7},
                         {"initial_design", 3},
                         {"executor", {{"kind", "slurm"}, {"slurm", {{"partition", "gpu"}}}}}};
  const StudyConfig c = study_config_from_json(document, "t.json", ".");
  const StudyConfig again = study_config_from_json(to_json(c), "stored", ".");
  EXPECT_EQ(to_json(again), to_json(c));
  EXPECT_EQ(again.space.dimension(), 1);
  EXPECT_EQ(again.executor.slurm.partition, "gpu");
  EXPECT_EQ(again.training.hidden, (std::vector<std::uint16_t>{16, 16}));
}

TEST(StudyConfigTest, ReadsTheTrainingConfigFromAPathBesideIt) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "study_config_test";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "train.json") << R"({"seed": 9, "network": {"hidden": [8]}})";
  const StudyConfig c = study_config_from_json({{"training", "train.json"}}, "t.json", dir);
  EXPECT_EQ(c.training.seed, 9u);
  std::filesystem::remove_all(dir);
}

TEST(StudyConfigTest, RunsGetTheirCostsAndSeeds) {
  StudyConfig c = study_config_from_json({{"training", {{"seed", 100}}}}, "t.json", ".");
  Eigen::VectorXd p(3);
  p << -0.1, -0.2, -0.3;
  const TrainConfig t = run_training_config(c, p, 2);
  EXPECT_EQ(t.seed, 102u);
  EXPECT_DOUBLE_EQ(t.reward.alert, -0.1);
  EXPECT_DOUBLE_EQ(t.reward.reversal, -0.2);
  EXPECT_DOUBLE_EQ(t.reward.cease_alert, -0.3);
}

TEST(StudyConfigTest, TheCombinedOpeningCostIsADimensionOfItsOwn) {
  const json document = {
      {"training", {{"reward", {{"reversal", -0.1}}}}},
      {"parameters",
       {{{"name", "combined_opening"}, {"lower", -0.2}}, {{"name", "alert"}, {"lower", -0.05}}}}};
  const StudyConfig c = study_config_from_json(document, "t.json", ".");
  EXPECT_EQ(c.space.lower(0), -0.2);
  EXPECT_EQ(c.space.upper(0), 0.0);
  Eigen::VectorXd p(2);
  p << -0.07, -0.02;
  const TrainConfig t = run_training_config(c, p, 0);
  EXPECT_DOUBLE_EQ(t.reward.combined_opening, -0.07);
  EXPECT_DOUBLE_EQ(t.reward.alert, -0.02);
  EXPECT_DOUBLE_EQ(t.reward.reversal, -0.1);      // the base's
  EXPECT_DOUBLE_EQ(t.reward.cease_alert, -0.05);  // the default
  EXPECT_EQ(offline::to_json(t)["reward"]["combined_opening"], -0.07);
  EXPECT_NE(error_of({{"training", json::object()},
                      {"parameters", {{{"name", "combined_opening"}, {"upper", 0.5}}}}})
                .find("/parameters/0"),
            std::string::npos);
}

TEST(StudyConfigTest, PresetsLoad) {
  const std::filesystem::path dir = ACAS_CONFIGS_DIR;
  const StudyConfig small = study_config_from_json(
      load_json_config(dir / "tune-small.json", study_config_schema()), "tune-small.json", dir);
  EXPECT_EQ(small.training.hidden, (std::vector<std::uint16_t>{64, 64, 64}));
  const StudyConfig paper = study_config_from_json(
      load_json_config(dir / "tune-paper.json", study_config_schema()), "tune-paper.json", dir);
  EXPECT_EQ(paper.training.hidden.size(), 7u);
  EXPECT_EQ(paper.executor.kind, ExecutorKind::kSlurm);
  EXPECT_EQ(paper.evaluation.count, 50000u);
  // Both tune on LLCEM encounters, half with a nominal NMAC, as the paper did.
  EXPECT_EQ(small.evaluation.source, "llcem");
  EXPECT_EQ(paper.evaluation.source, "llcem");
  EXPECT_EQ(small.evaluation.nominal_nmac_fraction, 0.5);
  EXPECT_NE(
      error_of({{"training", json::object()}, {"evaluation", {{"generate", {{"source", "llcm"}}}}}})
          .find("/evaluation/generate/source"),
      std::string::npos);
}

// A study whose evaluation set is generated from LLCEM: drawn once into the study's directory,
// likelihood-weighted, stratified, naming the bundled model by its project path.
TEST(StudyConfigTest, AnLlcemEvaluationSetIsGeneratedIntoTheStudy) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "acas_study_llcem_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  StudyConfig c = study_config_from_json(
      {{"training", json::object()},
       {"evaluation", {{"generate", {{"source", "llcem"}, {"count", 40}, {"seed", 3}}}}}},
      "t.json", dir);
  const StudyStore store = create_study(dir / "s.db", c);
  const StudyConfig stored = load_study_config(store);
  const EncounterSet set = load_encounter_set(stored.evaluation.encounters);
  EXPECT_EQ(set.source, EncounterSource::kLlcem);
  EXPECT_EQ(set.encounters.size(), 40u);
  std::size_t nominal = 0;
  bool weighted = false;
  for (const Encounter& e : set.encounters) {
    nominal += e.nominal_nmac ? 1 : 0;
    weighted = weighted || e.weight != 1.0;
  }
  EXPECT_EQ(nominal, 20u);
  EXPECT_TRUE(weighted);
  EXPECT_EQ(set.metadata.at("llcem").at("model").at("path"),
            "data/encounter-models/cor_v1.txt (bundled)");
  EXPECT_GT(set.metadata.at("llcem").at("nominal_nmac_probability").get<double>(), 0.0);
  std::filesystem::remove_all(dir);
}

// Every run of a study flies its blob with the study's look-ahead; a config without one resolves
// to the JSON (and so the hash) it had before studies had a horizon, so old studies resume.
TEST(StudyConfigTest, TheLookAheadIsWrittenOnlyWhenSet) {
  const StudyConfig none = study_config_from_json({{"training", json::object()}}, "t.json", ".");
  EXPECT_EQ(none.evaluation.lookahead_s, 0);
  EXPECT_FALSE(to_json(none).at("evaluation").contains("lookahead_s"));
  const StudyConfig five = study_config_from_json(
      {{"training", json::object()}, {"evaluation", {{"lookahead_s", 5}}}}, "t.json", ".");
  EXPECT_EQ(five.evaluation.lookahead_s, 5);
  EXPECT_EQ(study_config_from_json(to_json(five), "stored", ".").evaluation.lookahead_s, 5);
  EXPECT_NE(study_config_hash(five), study_config_hash(none));
  for (const json& bad : {json(61), json(-1), json(2.5)}) {
    EXPECT_NE(error_of({{"training", json::object()}, {"evaluation", {{"lookahead_s", bad}}}})
                  .find("/evaluation/lookahead_s"),
              std::string::npos)
        << bad;
  }
}

// The gate-aware proposer is off unless asked for, and then written, so a study made before it
// keeps its hash; a gate at 0 has no logarithm to constrain on.
TEST(StudyConfigTest, GateConstraintsAreAskedFor) {
  const StudyConfig off = study_config_from_json({{"training", json::object()}}, "t.json", ".");
  EXPECT_FALSE(off.gate_constraints);
  EXPECT_FALSE(to_json(off).at("proposer").contains("constraints"));
  const json on_document = {{"training", json::object()}, {"proposer", {{"constraints", "gates"}}}};
  const StudyConfig on = study_config_from_json(on_document, "t.json", ".");
  EXPECT_TRUE(on.gate_constraints);
  EXPECT_TRUE(study_config_from_json(to_json(on), "stored", ".").gate_constraints);
  EXPECT_FALSE(
      study_config_from_json(
          {{"training", json::object()}, {"proposer", {{"constraints", "none"}}}}, "t.json", ".")
          .gate_constraints);
  json zero = on_document;
  zero["gates"] = {{"max_p_reversal", 0}};
  EXPECT_NE(error_of(zero).find("/gates/max_p_reversal: is 0"), std::string::npos)
      << error_of(zero);
  EXPECT_NE(error_of({{"training", json::object()}, {"proposer", {{"constraints", "gate"}}}})
                .find("/proposer/constraints"),
            std::string::npos);
}

// The campaign again, with the 5 s look-ahead, the gate-aware proposer and ACAS Xu's bars as its
// gates, on a set three times as large; the rest as configs/tune-campaign.json. The set is larger
// so that ACAS Xu's risk ratio can be passed at all: at zero induced NMACs among the 10,000
// encounters without a nominal NMAC of a 20,000 set, the upper limit is already 0.13 (Wilson,
// schemas/metrics.md); among 30,000 it is 0.043.
TEST(StudyConfigTest, TheLookAheadCampaignLoads) {
  const std::filesystem::path dir = ACAS_CONFIGS_DIR;
  const auto load = [&](const char* name) {
    return study_config_from_json(load_json_config(dir / name, study_config_schema()), name, dir);
  };
  const StudyConfig base = load("tune-campaign.json");
  const StudyConfig c = load("tune-campaign-lookahead.json");
  EXPECT_EQ(c.evaluation.lookahead_s, 5);
  EXPECT_EQ(c.evaluation.count, 3 * base.evaluation.count);
  EXPECT_TRUE(c.gate_constraints);
  EXPECT_EQ(c.gates.max_risk_ratio, 0.09);
  EXPECT_EQ(c.gates.max_p_alert, 0.1946);
  EXPECT_EQ(c.gates.max_p_reversal, 0.0029);
  EXPECT_EQ(c.gates.min_action_agreement, 0.999);
  EXPECT_FALSE(c.gates.max_p_nmac);
  EXPECT_TRUE(c.gates.require_stable);
  json same = to_json(c);
  same["evaluation"].erase("lookahead_s");
  same["evaluation"]["generate"]["count"] = base.evaluation.count;
  same["proposer"].erase("constraints");
  same["gates"] = to_json(base.gates);
  EXPECT_EQ(same, to_json(base));
}

TEST(StudyConfigTest, BadConfigsAreOneClearMessage) {
  EXPECT_NE(error_of({{"training", json::object()},
                      {"parameters", {{{"name", "alert"}, {"lower", -1.5}}}}})
                .find("/parameters/0/lower"),
            std::string::npos);
  EXPECT_NE(error_of({{"training", json::object()},
                      {"parameters", {{{"name", "alert"}, {"lower", -0.2}, {"upper", -0.4}}}}})
                .find("must be greater than lower"),
            std::string::npos);
  EXPECT_NE(error_of({{"training", json::object()},
                      {"parameters", {{{"name", "alert"}}, {{"name", "alert"}}}}})
                .find("/parameters"),
            std::string::npos);
  EXPECT_NE(error_of({{"training", json::object()}, {"concurency", 2}}).find("concurency"),
            std::string::npos);
  EXPECT_NE(error_of({{"training", json::object()}, {"trials", 4}, {"initial_design", 5}})
                .find("/initial_design"),
            std::string::npos);
  EXPECT_NE(error_of({{"trials", 4}}).find("training"), std::string::npos);
  EXPECT_NE(error_of({{"training", {{"dqn", {{"learning_rate", 5}}}}}}).find("learning_rate"),
            std::string::npos);
}

}  // namespace
}  // namespace acas::offline::tune
