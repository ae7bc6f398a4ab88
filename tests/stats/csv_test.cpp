// The RFC 4180 reader: quoting, line endings, UTF-8, and errors that name file, row and column.
#include "tava/stats/csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tava/stats/error.hpp"

namespace {

using tava::stats::DataError;
using tava::stats::parse_csv;

std::string error_of(const std::string& text) {
  try {
    parse_csv(text, "f.csv");
  } catch (const DataError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Csv, QuotedFieldsWithCommasQuotesAndNewlines) {
  const auto t = parse_csv("a,b,c\r\n\"x, y\",\"say \"\"hi\"\"\",\"two\nlines\"\r\n1,,3", "f.csv");
  ASSERT_EQ(t.num_rows(), 2u);
  EXPECT_EQ(t.at(0, 0), "x, y");
  EXPECT_EQ(t.at(0, 1), "say \"hi\"");
  EXPECT_EQ(t.at(0, 2), "two\nlines");
  EXPECT_EQ(t.at(1, 1), "");
  EXPECT_EQ(t.number(1, 2), 3.0);
  // The second record starts on line 4 because the first spans two lines.
  EXPECT_EQ(t.where(1, 0), "f.csv row 3 (line 4), column 'a'");
}

TEST(Csv, HeaderOnlyBomBlankLinesAndEmptyQuoted) {
  const auto t = parse_csv("\xEF\xBB\xBFid,v\n\n1,\"\"\n\n", "f.csv");
  EXPECT_EQ(t.header(), (std::vector<std::string>{"id", "v"}));
  ASSERT_EQ(t.num_rows(), 1u);
  EXPECT_TRUE(t.is_missing(0, 1));
  EXPECT_EQ(t.row_number(0), 2u);  // rows count records; blank lines are skipped but shown as the line
  EXPECT_EQ(t.where(0), "f.csv row 2 (line 3)");
  EXPECT_EQ(parse_csv("x\n", "f.csv").num_rows(), 0u);
}

TEST(Csv, Utf8Kept) {
  const auto t = parse_csv("name,v\n\"Zoë, Ångström\",1\n", "f.csv");
  EXPECT_EQ(t.at(0, 0), "Zoë, Ångström");
}

TEST(Csv, Numbers) {
  const auto t = parse_csv("v\n 0.5 \n-1e-3\n+2\nNA\n", "f.csv");
  EXPECT_EQ(t.number(0, 0), 0.5);
  EXPECT_EQ(t.number(1, 0), -1e-3);
  EXPECT_EQ(t.number(2, 0), 2.0);
  EXPECT_FALSE(t.optional_number(3, 0).has_value());
  EXPECT_THROW((void)t.number(3, 0), DataError);
  EXPECT_FALSE(tava::stats::parse_double("nan").has_value());
  EXPECT_FALSE(tava::stats::parse_double("inf").has_value());
  EXPECT_FALSE(tava::stats::parse_double("0x10").has_value());
  EXPECT_FALSE(tava::stats::parse_double("1.5.2").has_value());
  EXPECT_FALSE(tava::stats::parse_double("+-1").has_value());
}

TEST(Csv, Errors) {
  EXPECT_EQ(error_of(""), "f.csv: empty file; expected a header row");
  EXPECT_EQ(error_of("a,b\n1,2\n3\n"), "f.csv row 3: 1 fields, but the header has 2");
  EXPECT_EQ(error_of("a,b\n1,\"2\n"), "f.csv line 2: unterminated quoted field (a '\"' opened here is never closed)");
  EXPECT_EQ(error_of("a,b\n1,\"2\"x\n"),
            "f.csv line 2: unexpected character after the closing quote of field 2 (a quote inside a quoted field "
            "must be doubled: \"\")");
  EXPECT_EQ(error_of("a,b\n1,2\"3\n"),
            "f.csv line 2: quote inside unquoted field 2 (enclose the field in quotes and double the quote: \"\")");
  EXPECT_EQ(error_of("a,a\n"), "f.csv line 1: duplicate column name 'a' in the header");
  EXPECT_EQ(error_of("a,\n"), "f.csv line 1: header column 2 has no name");
  EXPECT_EQ(error_of("a\n\xff\n"), "f.csv line 2: invalid UTF-8 byte sequence");
  EXPECT_EQ(error_of("a\n\xC0\xAF\n"), "f.csv line 2: invalid UTF-8 byte sequence");  // overlong '/'
}

TEST(Csv, MissingColumnListsColumns) {
  const auto t = parse_csv("a,b\n", "f.csv");
  try {
    (void)t.column("c");
    FAIL() << "no error";
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(), "f.csv: no column 'c' (columns: a, b)");
  }
}

TEST(Csv, FieldWriterRoundTrips) {
  const std::vector<std::string> fields = {"plain", "a,b", "say \"x\"", "two\nlines", ""};
  std::string text = "h1,h2,h3,h4,h5\n";
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) text += ',';
    text += tava::stats::csv_field(fields[i]);
  }
  const auto t = parse_csv(text + "\n", "f.csv");
  ASSERT_EQ(t.num_rows(), 1u);
  for (std::size_t i = 0; i < fields.size(); ++i) EXPECT_EQ(t.at(0, i), fields[i]);
}

TEST(Csv, ReadFileAndFilterKeepRowNumbers) {
  const auto path = std::filesystem::temp_directory_path() / "tava_stats_csv_test.csv";
  {
    std::ofstream out(path, std::ios::binary);
    out << "s,v\nA,1\nB,2\nA,3\n";
  }
  const auto t = tava::stats::read_csv(path);
  const auto a = t.filter([&](std::size_t r) { return t.at(r, 0) == "A"; });
  ASSERT_EQ(a.num_rows(), 2u);
  EXPECT_EQ(a.where(1), path.string() + " row 4");
  std::filesystem::remove(path);
  EXPECT_THROW(tava::stats::read_csv(path), DataError);
}

}  // namespace
