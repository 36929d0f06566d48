// Certification gates: defaults from a study config, overrides, PASS and FAIL, and the gates that
// cannot be checked without a study refused rather than passed.
#include "offline/tune/gates.h"

#include <gtest/gtest.h>

#include "offline/tune/study_config.h"

namespace acas::offline::tune {
namespace {

Metrics metrics_with(double nmac, double alert, double reversal) {
  Metrics m;
  m.encounters = 1000;
  m.p[kNmac].value = nmac;
  m.p[kAlert].value = alert;
  m.p[kReversal].value = reversal;
  return m;
}

TEST(GatesTest, StudyConfigDefaultsAndOverridesRoundTrip) {
  const StudyConfig defaults =
      study_config_from_json({{"training", nlohmann::json::object()}}, "t.json", ".");
  EXPECT_EQ(defaults.gates.min_action_agreement, 0.999);
  EXPECT_TRUE(defaults.gates.require_stable);
  EXPECT_FALSE(defaults.gates.max_p_reversal);
  const StudyConfig c = study_config_from_json(
      {{"training", nlohmann::json::object()},
       {"gates", {{"max_p_nmac", 0.01}, {"max_p_reversal", 0.05}, {"require_stable", false}}}},
      "t.json", ".");
  EXPECT_EQ(c.gates.max_p_nmac, 0.01);
  EXPECT_EQ(c.gates.max_p_reversal, 0.05);
  EXPECT_EQ(c.gates.max_p_alert, 0.6);
  EXPECT_FALSE(c.gates.require_stable);
  const StudyConfig again = study_config_from_json(to_json(c), "stored", ".");
  EXPECT_EQ(to_json(again.gates), to_json(c.gates));
}

TEST(GatesTest, ALimitOutsideZeroOneIsRefusedWithItsPointer) {
  try {
    study_config_from_json(
        {{"training", nlohmann::json::object()}, {"gates", {{"max_p_alert", 1.5}}}}, "t.json", ".");
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/gates/max_p_alert"), std::string::npos) << e.what();
  }
}

TEST(GatesTest, EachGatePassesOrFailsOnItsMeasurement) {
  ExportGates g;
  g.max_p_nmac = 0.002;
  g.max_p_reversal = 0.01;
  const std::vector<GateResult> pass =
      check_gates(g, {metrics_with(0.001, 0.2, 0.005), 0.999, false});
  ASSERT_EQ(pass.size(), 5u);
  EXPECT_TRUE(all_passed(pass));
  const std::vector<GateResult> fail =
      check_gates(g, {metrics_with(0.003, 0.2, 0.005), 0.99, true});
  EXPECT_FALSE(all_passed(fail));
  EXPECT_EQ(failed_gate_names(fail), "max_p_nmac, min_action_agreement, require_stable");
  const std::string table = gate_table(fail);
  EXPECT_NE(table.find("max_p_nmac"), std::string::npos);
  EXPECT_NE(table.find("FAIL"), std::string::npos);
  EXPECT_EQ(to_json(fail)[0]["result"], "FAIL");
}

TEST(GatesTest, OverridesNameTheGateAndCheckTheValue) {
  ExportGates g = no_gates();
  EXPECT_TRUE(check_gates(g, {std::nullopt, 0.5, std::nullopt}).empty());
  apply_gate_override(g, "min_action_agreement=0.9");
  EXPECT_EQ(g.min_action_agreement, 0.9);
  apply_gate_override(g, "require_stable=true");
  EXPECT_TRUE(g.require_stable);
  EXPECT_THROW(apply_gate_override(g, "max_p_foo=1"), std::invalid_argument);
  EXPECT_THROW(apply_gate_override(g, "max_p_nmac=2"), std::invalid_argument);
  EXPECT_THROW(apply_gate_override(g, "max_p_nmac"), std::invalid_argument);
  EXPECT_THROW(apply_gate_override(g, "require_stable=maybe"), std::invalid_argument);
}

TEST(GatesTest, AGateWithoutItsMeasurementIsRefusedNotPassed) {
  ExportGates g = no_gates();
  g.max_p_nmac = 0.5;
  EXPECT_THROW(check_gates(g, {std::nullopt, 1.0, std::nullopt}), std::invalid_argument);
  g = no_gates();
  g.require_stable = true;
  EXPECT_THROW(check_gates(g, {std::nullopt, 1.0, std::nullopt}), std::invalid_argument);
}

}  // namespace
}  // namespace acas::offline::tune
