// core/text.h
#include "core/text.h"

#include <gtest/gtest.h>

namespace uavarena {
namespace {

TEST(Text, TrimDropsBlanksAndCarriageReturnsAtBothEnds) {
  EXPECT_EQ(trim("  a b\t\r"), "a b");
  EXPECT_EQ(trim(" \t "), "");
  EXPECT_EQ(trim(""), "");
}

TEST(Text, SplitLinesKeepsALastLineWithoutNewline) {
  EXPECT_EQ(split_lines("a\n\nb"), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(split_lines("a\n"), (std::vector<std::string>{"a"}));
  EXPECT_TRUE(split_lines("").empty());
}

TEST(Text, SplitListTrimsEachItem) {
  EXPECT_EQ(split_list("chase, models/j.pt ,none"),
            (std::vector<std::string>{"chase", "models/j.pt", "none"}));
  EXPECT_TRUE(split_list("").empty());
  EXPECT_EQ(split_list("a,,b"), (std::vector<std::string>{"a", "", "b"}));
}

}  // namespace
}  // namespace uavarena
