// league/manifest.h and league/league_config.cpp, directly: the settings' INI form, member
// ids, and manifest.json's reader and writer on the committed sample manifests.
#include "league/manifest.h"

#include <gtest/gtest.h>

#include <string>

#include "core/atomic_file.h"
#include "core/ini.h"
#include "tests/support/file_error_message.h"

namespace uavarena {
namespace {

const auto kAnyFileExists = [](const std::string&) { return true; };

std::string sample(const std::string& name) {
  return std::string(UAVARENA_TEST_DATA) + "/fuzz/manifest/" + name;
}

TEST(Manifest, MemberIdsNameTheRoleTheGenerationAndTheInitialMember) {
  EXPECT_EQ(member_id(Role::kCollector, 3), "c3");
  EXPECT_EQ(member_id(Role::kJammer, 0), "j0");
  EXPECT_EQ(member_id(Role::kJammer, 0, 2), "j0c");
  EXPECT_EQ(manifest_path("runs/l"), "runs/l/manifest.json");
  LeagueConfig c;
  c.initial_collector = "greedy, models/collector_single.pt";
  c.initial_jammer = "chase";
  EXPECT_EQ(initial_members(c, Role::kCollector),
            (std::vector<std::string>{"greedy", "models/collector_single.pt"}));
  EXPECT_EQ(initial_members(c, Role::kJammer), (std::vector<std::string>{"chase"}));
}

TEST(Manifest, EverySampleReadsBackToTheSameJson) {
  for (const char* name : {"complete.json", "in_progress.json", "complete_v2_initial.json",
                           "complete_v2_quick.json"}) {
    const std::string path = sample(name);
    const LeagueState once = parse_manifest(read_file(path), path, "/nowhere", kAnyFileExists);
    const std::string written = to_json(once).dump(1);
    const LeagueState twice = parse_manifest(written, "written", "/nowhere", kAnyFileExists);
    EXPECT_EQ(to_json(twice).dump(1), written) << name;
    EXPECT_EQ(twice.complete(), once.complete()) << name;
    EXPECT_EQ(twice.collectors.size(), once.collectors.size()) << name;
  }
}

TEST(Manifest, AMissingCheckpointIsNamed) {
  const std::string path = sample("complete.json");
  try {
    parse_manifest(read_file(path), path, "/nowhere",
                   [](const std::string& f) { return f.find("c1") == std::string::npos; });
    ADD_FAILURE() << "a manifest whose member c1 has no checkpoint file was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("c1's checkpoint file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(LeagueSettingsIni, SeedFirstThenEverySectionOnceAndItReadsBack) {
  LeagueSettings s;
  s.scenario = *scenario_preset("jammer");
  s.seed = 42;
  s.league.generations = 5;
  const std::string ini = to_ini(s);
  EXPECT_EQ(ini.rfind("seed = 42\n\n[scenario]\n", 0), 0u) << ini.substr(0, 80);
  const LeagueSettings back = settings_from_ini(ini, "test");
  EXPECT_EQ(back.seed, 42u);
  EXPECT_EQ(back.league.generations, 5);
  EXPECT_TRUE(back.scenario.has_jammer());
  EXPECT_EQ(to_ini(back), ini);
  // Each section appears once.
  for (const IniEntry& e : parse_ini(ini, "test"))
    EXPECT_EQ(ini.find("\n" + e.key.substr(0, e.key.find('.')) + "]"),
              ini.rfind("\n" + e.key.substr(0, e.key.find('.')) + "]"))
        << e.key;
}

TEST(LeagueSettingsIni, ALeagueWrittenBeforeJammerEnabledStillHasItsJammer) {
  LeagueSettings s;
  s.scenario = *scenario_preset("jammer");
  std::string ini = to_ini(s);
  const size_t line = ini.find("enabled = true\n");
  ASSERT_NE(line, std::string::npos);
  ini.erase(line, 15);  // as older manifests were written
  EXPECT_TRUE(settings_from_ini(ini, "old").scenario.has_jammer());
  // And the committed sample manifests, all from before it.
  const std::string path = sample("complete_v2_quick.json");
  EXPECT_TRUE(parse_manifest(read_file(path), path, "/nowhere", kAnyFileExists)
                  .settings.scenario.has_jammer());
}

TEST(LeagueSettingsIni, BadTextNamesTheSourceAndTheKeyOrLine) {
  auto message = [](const std::string& text) {
    return file_error_message([&] { settings_from_ini(text, "m.json (config_ini)"); });
  };
  EXPECT_EQ(message("[league]\nno_such_key = 1\n"),
            "m.json (config_ini): unknown config key 'league.no_such_key'");
  EXPECT_NE(message("[league]\ngenerations\n").find("m.json (config_ini): line 2"),
            std::string::npos);
  EXPECT_NE(message("seed = -3\n").find("config key 'seed'"), std::string::npos);
  EXPECT_NE(message("[scenario]\nname = nosuch\n").find("unknown scenario 'nosuch'"),
            std::string::npos);
}

}  // namespace
}  // namespace uavarena
