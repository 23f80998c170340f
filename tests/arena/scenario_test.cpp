// arena/scenario.h: the compiled scenario, and jammer.enabled as the one switch for the jammer.
#include "arena/scenario.h"

#include <gtest/gtest.h>

#include "arena/vec_world.h"
#include "arena/world.h"

namespace uavarena {
namespace {

ScenarioConfig preset(const std::string& name) {
  return *scenario_preset(name);
}

TEST(Scenario, WorldsWithOneConfigShareOneCompiledScenario) {
  ScenarioConfig c = preset("single");
  c.iot_count = 5;
  VecWorld v(c, 4, 1, collector_spec(c), jammer_spec(c));
  for (int w = 1; w < 4; ++w) EXPECT_EQ(&v.world(w).scenario(), &v.world(0).scenario());
  EXPECT_EQ(v.world(0).scenario().config.iot_count, 5);
  // Worlds given different scenarios keep their own.
  ScenarioConfig more = c;
  more.iot_count = 9;
  const auto a = compile_scenario(c), b = compile_scenario(more);
  VecWorld mixed({a, b, a}, 1, collector_spec(more), jammer_spec(more));
  EXPECT_EQ(&mixed.world(0).scenario(), a.get());
  EXPECT_EQ(&mixed.world(1).scenario(), b.get());
  EXPECT_EQ(&mixed.world(2).scenario(), a.get());
  EXPECT_EQ(mixed.world(1).devices().size(), 9u);
}

TEST(Scenario, VecWorldRefusesWorldsThatDisagreeOnTheJammer) {
  const ScenarioConfig jam = preset("jammer");
  ScenarioConfig without = jam;
  without.jammer_enabled = false;
  EXPECT_THROW(VecWorld({compile_scenario(jam), compile_scenario(without)}, 1, collector_spec(jam),
                        jammer_spec(jam)),
               std::invalid_argument);
}

TEST(Scenario, TheJammerIsPresentWhenEnabledWhateverThePresetsName) {
  EXPECT_TRUE(preset("jammer").has_jammer());
  EXPECT_FALSE(preset("single").has_jammer());
  EXPECT_FALSE(preset("swarm").has_jammer());

  ScenarioConfig single_with = preset("single");
  ASSERT_FALSE(scenario_keys().set(single_with, "jammer.enabled", "true"));
  ASSERT_FALSE(validate(single_with));
  World w(single_with);
  w.reset(3);
  EXPECT_TRUE(w.has_jammer());
  EXPECT_TRUE(w.jammer_active());

  ScenarioConfig jammer_without = preset("jammer");
  ASSERT_FALSE(scenario_keys().set(jammer_without, "jammer.enabled", "false"));
  World v(jammer_without);
  v.reset(3);
  EXPECT_FALSE(v.has_jammer());
  EXPECT_FALSE(v.jammer_active());
}

TEST(Scenario, TheJammerPlaysAgainstOneCollector) {
  ScenarioConfig c = preset("swarm");
  c.jammer_enabled = true;
  const auto err = validate(c);
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("jammer.enabled"), std::string::npos) << *err;
}

TEST(Scenario, TheKeyIsWrittenWithTheJammersKeys) {
  const std::string ini = scenario_keys().to_ini(preset("jammer"));
  const size_t section = ini.find("[jammer]\n");
  ASSERT_NE(section, std::string::npos);
  EXPECT_EQ(ini.find("enabled = true\n", section), section + 9) << ini;
  EXPECT_NE(scenario_keys().to_ini(preset("single")).find("[jammer]\nenabled = false\n"),
            std::string::npos);
}

}  // namespace
}  // namespace uavarena
