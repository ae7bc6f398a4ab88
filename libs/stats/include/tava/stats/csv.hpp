// A small RFC 4180 CSV reader: one header row, comma separator, fields optionally enclosed in double quotes
// (a quoted field may hold commas, newlines and doubled quotes ""), records ended by LF or CRLF, UTF-8
// text (a leading byte-order mark is skipped; invalid UTF-8 is an error), '.' as decimal separator.
// Blank lines between records are skipped. Every record must have as many fields as the header.
//
// Row numbers in messages count records as a spreadsheet shows them: the header is row 1, the first data
// record row 2. When a quoted field spans lines, the message also gives the line the record starts on.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tava::stats {

class CsvTable {
 public:
  CsvTable() = default;
  CsvTable(std::string source, std::vector<std::string> header);

  // The file name (or another label) used in messages.
  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] const std::vector<std::string>& header() const noexcept { return header_; }
  [[nodiscard]] std::size_t num_rows() const noexcept { return rows_.size(); }
  [[nodiscard]] std::size_t num_columns() const noexcept { return header_.size(); }

  // Index of a column; throws DataError "<file>: no column '<name>' (columns: a, b, c)".
  [[nodiscard]] std::size_t column(std::string_view name) const;
  [[nodiscard]] std::optional<std::size_t> find_column(std::string_view name) const;

  // The raw text of a field; `row` counts data records from 0.
  [[nodiscard]] const std::string& at(std::size_t row, std::size_t col) const { return rows_[row][col]; }

  // A field as a finite number ('.' decimals, surrounding spaces allowed). Throws DataError naming file,
  // row and column when the field is not a number (empty and "NA" included).
  [[nodiscard]] double number(std::size_t row, std::size_t col) const;
  // Like number(), but an empty field or "NA" (R's missing value) is std::nullopt.
  [[nodiscard]] std::optional<double> optional_number(std::size_t row, std::size_t col) const;
  // True when the field is empty or "NA".
  [[nodiscard]] bool is_missing(std::size_t row, std::size_t col) const;

  // "<file> row <r>" (and " (line <l>)" when the record does not start on line r), for messages.
  [[nodiscard]] std::string where(std::size_t row) const;
  // "<file> row <r>, column '<name>'".
  [[nodiscard]] std::string where(std::size_t row, std::size_t col) const;
  // The spreadsheet row number of data record `row` (header = 1).
  [[nodiscard]] std::size_t row_number(std::size_t row) const { return row_numbers_[row]; }

  // The rows for which keep(row) is true, with their original row numbers (for messages).
  [[nodiscard]] CsvTable filter(const std::function<bool(std::size_t row)>& keep) const;

  // Appends a record; `row_number` and `line` are the positions in the source (for messages).
  void add_row(std::vector<std::string> fields, std::size_t row_number, std::size_t line);

 private:
  std::string source_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<std::size_t> row_numbers_;
  std::vector<std::size_t> lines_;
};

// Parses CSV text; `source` names it in error messages. Throws DataError on malformed input.
CsvTable parse_csv(std::string_view text, const std::string& source);
// Reads and parses a file. Throws DataError when it cannot be read or is malformed.
CsvTable read_csv(const std::filesystem::path& path);

// A field as every CSV of tava writes it: quoted when it holds a comma, quote, CR or LF (RFC 4180), and with a
// leading ' when formula_guarded (OWASP "CSV injection": a spreadsheet would run it as a formula). parse_csv
// takes that ' off again (a leading ' before ', = + - @ TAB or CR).
std::string csv_field(std::string_view text);
// A text that starts with = + - @ TAB or CR and is not a number (parse_double), or that starts with ' (so that
// stripping one leading ' always gives the text back).
bool formula_guarded(std::string_view text);
// Parses a finite number ('.' decimals, optional leading '+', surrounding spaces); nullopt otherwise.
std::optional<double> parse_double(std::string_view text);

}  // namespace tava::stats
