// The one CSV reader and field writer (io/csv.h): RFC 4180 fields, line endings, the byte-order
// mark, blank lines, the line each record starts on, and the unterminated quote.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bbq/io/csv.h"
#include "bbq/io/errors.h"

namespace bbq {
namespace {

using Cells = std::vector<std::string>;

std::vector<Cells> CellsOf(const std::vector<CsvRecord>& records) {
  std::vector<Cells> out;
  for (const CsvRecord& r : records) out.push_back(r.cells);
  return out;
}

std::vector<int> LinesOf(const std::vector<CsvRecord>& records) {
  std::vector<int> out;
  for (const CsvRecord& r : records) out.push_back(r.line);
  return out;
}

TEST(Csv, PlainRecordsWithEmptyCells) {
  const auto r = ParseCsv("a,b,c\n1,,3\n,,\n", "t.csv");
  EXPECT_EQ(CellsOf(r), (std::vector<Cells>{{"a", "b", "c"}, {"1", "", "3"}, {"", "", ""}}));
  EXPECT_EQ(LinesOf(r), (std::vector<int>{1, 2, 3}));
  // No final line break: the last record is still read.
  EXPECT_EQ(CellsOf(ParseCsv("a,b\n1,2", "t.csv")), (std::vector<Cells>{{"a", "b"}, {"1", "2"}}));
  // Cells are kept as they are (no trimming).
  EXPECT_EQ(CellsOf(ParseCsv(" a , b\n", "t.csv")), (std::vector<Cells>{{" a ", " b"}}));
}

TEST(Csv, QuotedFieldsHoldCommasQuotesAndLineBreaks) {
  const auto r = ParseCsv("id,msg,x\n1,\"a, \"\"b\"\"\nc\",2\n3,\"\",4\n", "t.csv");
  EXPECT_EQ(CellsOf(r),
            (std::vector<Cells>{{"id", "msg", "x"}, {"1", "a, \"b\"\nc", "2"}, {"3", "", "4"}}));
  // The record after a field with a line break starts one line further down.
  EXPECT_EQ(LinesOf(r), (std::vector<int>{1, 2, 4}));
  // A quote inside an unquoted field is an ordinary character.
  EXPECT_EQ(CellsOf(ParseCsv("ab\"c,d\n", "t.csv")), (std::vector<Cells>{{"ab\"c", "d"}}));
  // A line holding only "" is a record of one empty cell, not a blank line.
  EXPECT_EQ(CellsOf(ParseCsv("a\n\"\"\nb\n", "t.csv")), (std::vector<Cells>{{"a"}, {""}, {"b"}}));
}

TEST(Csv, CrlfByteOrderMarkAndBlankLines) {
  const auto r = ParseCsv("\xEF\xBB\xBFid,x\r\n\r\na,\"1\r\n2\"\r\n\r\nb,3\r\n\r\n", "t.csv");
  EXPECT_EQ(CellsOf(r), (std::vector<Cells>{{"id", "x"}, {"a", "1\r\n2"}, {"b", "3"}}));
  EXPECT_EQ(LinesOf(r), (std::vector<int>{1, 3, 6}));
  // A lone CR ends a record too.
  EXPECT_EQ(CellsOf(ParseCsv("a\rb\r", "t.csv")), (std::vector<Cells>{{"a"}, {"b"}}));
  EXPECT_TRUE(ParseCsv("", "t.csv").empty());
  EXPECT_TRUE(ParseCsv("\xEF\xBB\xBF\n\r\n", "t.csv").empty());
}

TEST(Csv, UnterminatedQuoteNamesTheFileAndLine) {
  try {
    ParseCsv("id,x\na,1\nb,\"open\nmore\n", "r.csv");
    FAIL() << "no error";
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()),
              "r.csv:3: a quoted field is not closed before the end of the file");
  }
  // The reader that does not throw keeps the records before it.
  const CsvRead read = ReadCsv("id,x\na,1\nb,\"open\n", "r.csv");
  EXPECT_EQ(read.problem, "r.csv:3: a quoted field is not closed before the end of the file");
  EXPECT_EQ(CellsOf(read.records), (std::vector<Cells>{{"id", "x"}, {"a", "1"}}));
  EXPECT_FALSE(read.truncated);
}

TEST(Csv, AtMostMaxRecordsAreRead) {
  const CsvRead read = ReadCsv("a\nb\n\nc\nd\n", "t.csv", 2);
  EXPECT_EQ(CellsOf(read.records), (std::vector<Cells>{{"a"}, {"b"}}));
  EXPECT_TRUE(read.truncated);
  EXPECT_FALSE(ReadCsv("a\nb\n\n", "t.csv", 2).truncated);
}

TEST(Csv, FieldsWrittenReadBackTheSame) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField(""), "");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  const Cells cells = {"", "a,b", "q\"uote", "line\nbreak", "cr\rlf\r\n", "\"", " x "};
  std::string text;
  for (size_t i = 0; i < cells.size(); ++i) text += (i ? "," : "") + CsvField(cells[i]);
  text += "\n";
  EXPECT_EQ(CellsOf(ParseCsv(text, "t.csv")), std::vector<Cells>{cells});
}

}  // namespace
}  // namespace bbq
