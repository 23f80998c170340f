// core/ini.h: the one INI reader and writer.
#include "core/ini.h"

#include <gtest/gtest.h>

#include "core/file_error.h"
#include "tests/support/file_error_message.h"

namespace uavarena {
namespace {

TEST(ParseIni, SectionsMakeDottedKeysAndBareKeysComeFirst) {
  const auto entries = parse_ini(
      "# a comment\n"
      "seed = 7\n"
      "\n"
      "[iot]\n"
      "  count =  20  \n"
      "; another comment\n"
      "[ reward ]\n"
      "data = 160  # per bit\n"
      "path = runs/a#b\n"
      "empty =\n",
      "test.ini");
  ASSERT_EQ(entries.size(), 5u);
  EXPECT_EQ(entries[0].key, "seed");
  EXPECT_EQ(entries[0].value, "7");
  EXPECT_EQ(entries[0].line, 2);
  EXPECT_EQ(entries[1].key, "iot.count");
  EXPECT_EQ(entries[1].value, "20");
  EXPECT_EQ(entries[2].key, "reward.data");
  EXPECT_EQ(entries[2].value, "160");       // a '#' after a blank starts a comment
  EXPECT_EQ(entries[3].value, "runs/a#b");  // one inside a word does not
  EXPECT_EQ(entries[4].key, "reward.empty");
  EXPECT_EQ(entries[4].value, "");
  EXPECT_EQ(entries[4].line, 10);
}

TEST(ParseIni, MalformedLinesNameTheSourceAndTheLine) {
  auto message = [](const std::string& text) {
    return file_error_message([&] { parse_ini(text, "bad.ini"); });
  };
  EXPECT_EQ(message("[iot]\ncount 20\n"),
            "bad.ini: line 2: expected 'key = value' (got 'count 20')");
  EXPECT_EQ(message("[iot\n"),
            "bad.ini: line 1: bad section header, expected '[section]' (got '[iot')");
  EXPECT_EQ(message("[]\n"),
            "bad.ini: line 1: bad section header, expected '[section]' (got '[]')");
  EXPECT_EQ(message("a = 1\n = 2\n"), "bad.ini: line 2: no key before '=' (got '= 2')");
}

TEST(FormatIni, WritesBareKeysFirstThenOneSectionPerGroup) {
  const IniPairs pairs = {{"iot.count", "20"},
                          {"seed", "5"},
                          {"reward.data", "160"},
                          {"iot.bits", "1e6"},
                          {"reward.path", "a b"}};
  const std::string text = format_ini(pairs);
  EXPECT_EQ(text,
            "seed = 5\n"
            "\n[iot]\n"
            "count = 20\n"
            "bits = 1e6\n"
            "\n[reward]\n"
            "data = 160\n"
            "path = a b\n");
  // It reads back to the same pairs, grouped.
  const auto back = parse_ini(text, "round trip");
  const IniPairs grouped = {{"seed", "5"},
                            {"iot.count", "20"},
                            {"iot.bits", "1e6"},
                            {"reward.data", "160"},
                            {"reward.path", "a b"}};
  ASSERT_EQ(back.size(), grouped.size());
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].key, grouped[i].first);
    EXPECT_EQ(back[i].value, grouped[i].second);
  }
  EXPECT_EQ(format_ini({}), "");
}

TEST(FormatIni, TheSeedOfARunComesBeforeEverySection) {
  // A saved run config is a valid --config: a seed after a section would read as one of its
  // keys ("d3qn.seed").
  const std::string text =
      format_ini(with_seed(11, {{{"train.worlds", "8"}}, {{"d3qn.gamma", "0.99"}}}));
  EXPECT_EQ(text, "seed = 11\n\n[train]\nworlds = 8\n\n[d3qn]\ngamma = 0.99\n");
  const auto back = parse_ini(text, "config.ini");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].key, "seed");
  EXPECT_EQ(back[2].key, "d3qn.gamma");
}

}  // namespace
}  // namespace uavarena
