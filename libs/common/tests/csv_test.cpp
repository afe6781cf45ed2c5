#include "amdtdc/common/csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "amdtdc/common/error.hpp"

namespace amdtdc {
namespace {

std::filesystem::path WriteTemp(const std::string& name, const std::string& text) {
  auto path = std::filesystem::temp_directory_path() / ("amdtdc_csv_" + name);
  std::ofstream(path) << text;
  return path;
}

std::string MessageOf(const std::filesystem::path& path) {
  try {
    ReadNumericCsv(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ReadNumericCsv, ReadsHeaderAndRows) {
  auto path = WriteTemp("ok.csv", "t_s,f_n\n# comment\n0,1.5\n0.001,-2e3\n");
  NumericTable t = ReadNumericCsv(path);
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.columns[1], "f_n");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_DOUBLE_EQ(t.at(1, 1), -2000.0);
  EXPECT_EQ(t.line_of_row[1], 4);
}

TEST(ReadNumericCsv, NamesLineAndColumnOfBadValue) {
  auto path = WriteTemp("bad.csv", "t_s,f_n\n0,1\n0.001,abc\n");
  EXPECT_EQ(MessageOf(path), path.string() + ":3: column f_n = 'abc': expected a number");
}

TEST(ReadNumericCsv, RejectsNan) {
  auto path = WriteTemp("nan.csv", "t_s,f_n\n0,nan\n");
  EXPECT_EQ(MessageOf(path), path.string() + ":2: column f_n = nan: expected a finite number");
}

TEST(ReadNumericCsv, RejectsWrongFieldCount) {
  auto path = WriteTemp("count.csv", "t_s,f_n\n0,1,2\n");
  EXPECT_EQ(MessageOf(path),
            path.string() + ":2: row has 3 fields: expected 2 (one per header column)");
}

TEST(ReadNumericCsv, NamesMissingFile) {
  EXPECT_EQ(MessageOf("/nonexistent/x.csv"), "/nonexistent/x.csv: cannot open file for reading");
}

TEST(CsvWriter, WritesOnlyOnClose) {
  auto path = std::filesystem::temp_directory_path() / "amdtdc_csv_out.csv";
  std::filesystem::remove(path);
  {
    CsvWriter w(path, {"a", "b"});
    w.Row({1.0, 0.1});
    EXPECT_FALSE(std::filesystem::exists(path));
    w.Close();
  }
  NumericTable t = ReadNumericCsv(path);
  ASSERT_EQ(t.rows(), 1u);
  EXPECT_DOUBLE_EQ(t.at(0, 1), 0.1);
}

TEST(CsvWriter, AbandonedWriterLeavesNoFile) {
  auto path = std::filesystem::temp_directory_path() / "amdtdc_csv_abandoned.csv";
  std::filesystem::remove(path);
  { CsvWriter w(path, {"a"}); w.Row({1.0}); }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
}

TEST(CsvField, PlainTextIsLeftAsIs) {
  EXPECT_EQ(CsvField("plant:command_missing"), "plant:command_missing");
  EXPECT_EQ(CsvField(""), "");
}

TEST(CsvField, CommaIsQuoted) {
  EXPECT_EQ(CsvField("not SAFE; force step, 5 %"), R"("not SAFE; force step, 5 %")");
}

TEST(CsvField, QuoteIsDoubledInsideQuotes) {
  EXPECT_EQ(CsvField(R"(mode "SAFE")"), R"("mode ""SAFE""")");
  EXPECT_EQ(CsvField(R"(")"), R"("""")");
}

TEST(CsvField, NewlineAndCarriageReturnAreQuoted) {
  EXPECT_EQ(CsvField("the run failed:\nline 2"), "\"the run failed:\nline 2\"");
  EXPECT_EQ(CsvField("a\r\nb"), "\"a\r\nb\"");
}

}  // namespace
}  // namespace amdtdc
