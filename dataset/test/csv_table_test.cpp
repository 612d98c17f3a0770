// SPDX-License-Identifier: Apache-2.0
#include "tofpilot/dataset/csv_table.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace tofpilot::dataset {
namespace {

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("tofpilot_csv_" + std::to_string(getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

TEST(CsvLineTest, SplitsAtEveryCommaKeepingEmptyFields) {
  EXPECT_EQ(split_csv_line("a,b"), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(split_csv_line("a,,b"), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(split_csv_line("a,"), (std::vector<std::string>{"a", ""}));
  EXPECT_EQ(split_csv_line(","), (std::vector<std::string>{"", ""}));
  EXPECT_TRUE(split_csv_line("").empty());
}

TEST(CsvTableTest, ReadsRowsWithTheirLinesAndNumbers) {
  const auto p = write_temp("ok.csv", "t,x\r\n1,2.5\r\n\r\n3,-4\n");
  const CsvTable t = read_csv_table(p, "rec/ok.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1].first, 4u);  // the blank line 3 is skipped
  EXPECT_EQ(t.column("x"), 1u);
  EXPECT_DOUBLE_EQ(t.number(t.rows[1].first, t.rows[1].second, t.column("x")), -4.0);
  std::filesystem::remove(p);
}

TEST(CsvTableTest, ErrorsNameFileLineAndColumn) {
  const auto p = write_temp("bad.csv", "t,x\n1,2\n3\n4,nan\n");
  try {
    (void)read_csv_table(p, "rec/bad.csv");
    FAIL() << "a short row was accepted";
  } catch (const DatasetError& e) {
    EXPECT_EQ(std::string(e.what()), "rec/bad.csv:3: 1 fields, the header has 2");
  }
  std::filesystem::remove(p);
  const auto q = write_temp("nan.csv", "t,x\n4,nan\n");
  const CsvTable t = read_csv_table(q, "rec/nan.csv");
  EXPECT_THROW((void)t.number(2, t.rows[0].second, t.column("x")), DatasetError);
  EXPECT_THROW((void)t.column("y"), DatasetError);
  std::filesystem::remove(q);
  EXPECT_THROW((void)read_csv_table("/nonexistent/x.csv", "x.csv"), DatasetError);
  const auto e = write_temp("empty.csv", "");
  EXPECT_THROW((void)read_csv_table(e, "empty.csv"), DatasetError);
  std::filesystem::remove(e);
}

}  // namespace
}  // namespace tofpilot::dataset
