// core/text.h
#include "core/text.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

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

TEST(Text, FixedTextHasTheDigitsAskedAndADashForWhatIsNotFinite) {
  EXPECT_EQ(fixed_text(0.42104, 4), "0.4210");
  EXPECT_EQ(fixed_text(-1.5, 1), "-1.5");
  EXPECT_EQ(fixed_text(2, 0), "2");
  EXPECT_EQ(fixed_text(std::nan(""), 3), "—");
  EXPECT_EQ(fixed_text(-std::numeric_limits<double>::infinity(), 3), "—");
}

TEST(Text, RoundTripTextIsTheShortestThatReadsBackAsTheSameDouble) {
  EXPECT_EQ(round_trip_text(0.05), "0.05");
  EXPECT_EQ(round_trip_text(20000000.0), "20000000");
  EXPECT_EQ(round_trip_text(-3.0), "-3");
  EXPECT_EQ(round_trip_text(1.0 / 3.0), "0.3333333333333333");
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int i = 0; i < 1000; ++i) {
    const double v = u(rng) * std::pow(10.0, static_cast<int>(rng() % 30) - 15);
    const std::string text = round_trip_text(v);
    EXPECT_EQ(std::strtod(text.c_str(), nullptr), v) << text;
  }
  EXPECT_EQ(round_trip_text(std::nan("")), "nan");
}

TEST(Text, CsvFieldsReadBackThroughSplitCsvLine) {
  EXPECT_EQ(csv_field("chase"), "chase");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  const std::vector<std::string> fields = {"models/j.pt", "chase:0.5,guard:0.5", "", "q\"", "x"};
  std::string line;
  for (const std::string& f : fields) line += (line.empty() ? "" : ",") + csv_field(f);
  EXPECT_EQ(split_csv_line(line), fields);
  EXPECT_EQ(split_csv_line("1,,2"), (std::vector<std::string>{"1", "", "2"}));
  EXPECT_EQ(split_csv_line(""), (std::vector<std::string>{""}));
  EXPECT_THROW(split_csv_line("a,\"b"), std::invalid_argument);
}

}  // namespace
}  // namespace uavarena
