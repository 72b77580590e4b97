// The experiment's metrics and verdict rule (docs/algorithms.md, "How a result is
// judged"), and the exact Student t quantiles they rest on.
#include "cdemo/experiment/tables.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "cdemo/util/statistics.hpp"

namespace cdemo::experiment {
namespace {

Cell make_cell(const std::string& mode, const std::vector<double>& times, int failures,
               int fouls_each = 0) {
  Cell c;
  c.scenario = "case";
  c.mode = mode;
  int i = 0;
  for (double t : times) c.trials.push_back({i++, "goal", t, 600.0, fouls_each, 0, "shoot", ""});
  for (int f = 0; f < failures; ++f) {
    c.trials.push_back({i++, "missed", 40.0, 600.0, fouls_each, 0, "slot 3", ""});
  }
  return c;
}

std::vector<double> repeat(std::initializer_list<double> pattern, int times) {
  std::vector<double> out;
  for (int i = 0; i < times; ++i) out.insert(out.end(), pattern);
  return out;
}

TEST(StudentT, ExactQuantilesMatchPublishedTables) {
  EXPECT_NEAR(util::student_t_quantile(0.975, 1), 12.7062, 1e-4);
  EXPECT_NEAR(util::student_t_quantile(0.975, 4), 2.7764, 1e-4);
  EXPECT_NEAR(util::student_t_quantile(0.975, 45), 2.0141, 1e-4);  // the old table said 2.000
  EXPECT_NEAR(util::student_t_quantile(0.975, 99), 1.9842, 1e-4);  // and 1.980
  EXPECT_NEAR(util::student_t_quantile(0.95, 159), 1.6545, 1e-4);
  EXPECT_THROW((void)util::student_t_quantile(1.0, 5), std::domain_error);
  EXPECT_THROW((void)util::student_t_quantile(0.9, 0), std::domain_error);
}

TEST(CellStats, FailuresCountAtTheTrialsLimit) {
  const auto s = cell_stats(make_cell("HA", {60, 80}, 2));
  EXPECT_EQ(s.n, 4);
  EXPECT_EQ(s.goals, 2);
  EXPECT_DOUBLE_EQ(s.goal_time_s.mean, 70.0);                    // the paper's measure, goals only
  EXPECT_DOUBLE_EQ(s.time_s.mean, (60 + 80 + 600 + 600) / 4.0);  // failures at 600 s
  EXPECT_DOUBLE_EQ(s.success.rate, 0.5);
  EXPECT_EQ(s.first.at("shoot"), 2);
  EXPECT_EQ(s.first.at("right"), 2);
}

TEST(Verdict, MoreGoalsOnHardTrialsAreNotSlower) {
  // HA+CD scores more often, on trials that take longer: its mean goal time rises,
  // but the time counting failures falls a lot, so the verdict is "better".
  const auto ha = cell_stats(make_cell("HA", repeat({100, 110, 120}, 10), 20));
  const auto cd = cell_stats(make_cell("HA+CD", repeat({110, 130, 150}, 16), 2));
  EXPECT_GT(cd.goal_time_s.mean, ha.goal_time_s.mean);
  const auto c = compare(ha, cd);
  EXPECT_EQ(c.verdict, Verdict::kBetter) << c.text;
  EXPECT_TRUE(c.time_intervals_apart);
}

TEST(Verdict, FoulsCountAgainstAFasterConfiguration) {
  const auto ha = cell_stats(make_cell("HA", repeat({100, 120, 140}, 10), 0, 0));
  const auto cd = cell_stats(make_cell("HA+CD", repeat({30, 40, 50}, 10), 0, 2));
  const auto c = compare(ha, cd);
  EXPECT_TRUE(c.fouls_significantly_higher);
  EXPECT_EQ(c.verdict, Verdict::kWorse) << c.text;
}

TEST(Verdict, SlowerIsWorseAndOverlapIsNoDifference) {
  const auto ha = cell_stats(make_cell("HA", repeat({100, 120, 140}, 10), 0));
  const auto slow = cell_stats(make_cell("HA+CD", repeat({150, 170, 190}, 10), 0));
  EXPECT_EQ(compare(ha, slow).verdict, Verdict::kWorse);
  const auto same = cell_stats(make_cell("HA+CD", repeat({95, 125, 140}, 10), 0));
  EXPECT_EQ(compare(ha, same).verdict, Verdict::kNoDifference);
  EXPECT_EQ(compare(ha, cell_stats(make_cell("HA+CD", {100}, 0))).verdict, Verdict::kUndecided);
}

// Issue 27: the results table wrapped at 80 columns ("time, fail" / "= limit"); its lines
// now fit, with the longest case names and intervals the experiment prints.
TEST(Intervals, EveryLineFitsEightyColumns) {
  std::vector<Cell> cells;
  for (const char* mode : {"ha", "ha+cd"}) {
    Cell c = make_cell(mode, repeat({61.5, 83.0, 599.0}, 10), 5, 1);
    c.scenario = "case3_three_defenders";
    cells.push_back(c);
  }
  const std::string table = format_intervals(cells);
  std::istringstream lines(table);
  int count = 0;
  for (std::string line; std::getline(lines, line); ++count) {
    EXPECT_LE(line.size(), 80U) << line << "\n" << table;
  }
  EXPECT_GE(count, 6) << table;
  EXPECT_NE(table.find("time, fail = limit"), std::string::npos) << table;
  EXPECT_NE(table.find("ha+cd vs ha:"), std::string::npos) << table;
}

TEST(FirstDirection, SlotZeroIsTheRightmost) {
  EXPECT_EQ(first_direction("slot 0"), "right");
  EXPECT_EQ(first_direction("slot 7"), "ahead");
  EXPECT_EQ(first_direction("slot 11"), "left");
  EXPECT_EQ(first_direction("shoot"), "shoot");
  EXPECT_EQ(first_direction(""), "");
}

}  // namespace
}  // namespace cdemo::experiment
