// players/mixture.h: the one text form of a mixture and its loading.
#include "players/mixture.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "core/atomic_file.h"

namespace uavarena {
namespace {

TEST(Mixture, ParsesNamesWeightsAndNone) {
  Mixture m = parse_mixture("greedy:0.25,evade:0.75");
  ASSERT_EQ(m.entries.size(), 2u);
  EXPECT_EQ(m.entries[0].policy, "greedy");
  EXPECT_DOUBLE_EQ(m.entries[0].weight, 0.25);
  EXPECT_EQ(m.text(), "greedy:0.25,evade:0.75");
  EXPECT_EQ(parse_mixture("chase").text(), "chase");
  EXPECT_TRUE(parse_mixture("none").empty());
  EXPECT_EQ(parse_mixture("none").text(), "none");
  // Uniform without weights; a path may hold ':' before the weight.
  Mixture u = parse_mixture("a/b.pt,c:d.pt:2");
  EXPECT_EQ(u.entries[1].policy, "c:d.pt");
  EXPECT_DOUBLE_EQ(u.entries[1].weight, 2.0);
  const std::vector<double> w = u.normalised_weights("test");
  EXPECT_DOUBLE_EQ(w[0], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(w[1], 2.0 / 3.0);
}

TEST(Mixture, RefusesBadEntriesNamingThem) {
  for (const char* bad :
       {"greedy:-1", "greedy:x", "greedy:", ",greedy", "greedy,", "chase:1+", "none:-1", ""}) {
    try {
      parse_mixture(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_FALSE(std::string(e.what()).empty());
    }
  }
  // A list of players: ',' between players, '+' inside a mixture; no empty entry, no ';', no
  // weight outside a mixture.
  const auto list = parse_player_list("greedy,none,chase:0.5+guard:0.5");
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[1].second.entries.size(), 0u);
  EXPECT_EQ(list[2].second.entries.size(), 2u);
  for (const char* bad : {"greedy,", ",greedy", "greedy,,chase", "greedy;chase", "chase:0.5", ""})
    EXPECT_THROW(parse_player_list(bad), std::invalid_argument) << bad;
  EXPECT_THROW(parse_mixture("a:0,b:0").normalised_weights("target"), std::invalid_argument);
  EXPECT_THROW(Mixture{}.normalised_weights("target"), std::invalid_argument);
}

TEST(Mixture, LoadsEveryMemberWithItsSeed) {
  const ScenarioConfig c = *scenario_preset("jammer");
  std::vector<size_t> asked;
  LoadedMixture l =
      load_mixture(parse_mixture("greedy:1,evade:3"), Role::kCollector, c, [&](size_t k) {
        asked.push_back(k);
        return 10 + k;
      });
  ASSERT_EQ(l.side.members.size(), 2u);
  EXPECT_EQ(l.side.members[1]->name(), "evade");
  EXPECT_DOUBLE_EQ(l.side.weights[1], 3.0);
  EXPECT_EQ(asked, (std::vector<size_t>{0, 1}));
  EXPECT_THROW(load_mixture(parse_mixture("chase"), Role::kCollector, c, [](size_t) { return 1; }),
               std::exception);
  EXPECT_THROW(
      load_mixture(parse_mixture("/no/such.pt"), Role::kJammer, c, [](size_t) { return 1; }),
      FileError);
}

// "none" as a weighted member of a jammer mixture: episodes without a jammer (a null member);
// a collector mixture refuses it, naming it.
TEST(Mixture, NoneIsAJammerMemberWithoutAPolicy) {
  const ScenarioConfig c = *scenario_preset("jammer");
  const Mixture m = parse_mixture("chase:0.75,none:0.25");
  ASSERT_EQ(m.entries.size(), 2u);
  EXPECT_TRUE(m.entries[1].absent());
  EXPECT_FALSE(m.entries[0].absent());
  EXPECT_EQ(m.text(), "chase:0.75,none:0.25");
  EXPECT_DOUBLE_EQ(m.normalised_weights("test")[1], 0.25);
  const LoadedMixture l = load_mixture(m, Role::kJammer, c, [](size_t) { return 1; });
  ASSERT_EQ(l.side.members.size(), 2u);
  EXPECT_NE(l.side.members[0], nullptr);
  EXPECT_EQ(l.side.members[1], nullptr);
  EXPECT_DOUBLE_EQ(l.side.weights[1], 0.25);
  try {
    load_mixture(parse_mixture("greedy,none"), Role::kCollector, c, [](size_t) { return 1; });
    ADD_FAILURE() << "a collector mixture accepted 'none'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'none'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uavarena
