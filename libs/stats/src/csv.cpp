#include "tava/stats/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_set>

#include "tava/stats/error.hpp"

namespace tava::stats {

namespace {

std::string quoted_list(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// Length of the valid UTF-8 sequence starting at s[i], or 0 when it is invalid.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  if (b0 < 0x80) return 1;
  std::size_t len = 0;
  std::uint32_t cp = 0;
  if ((b0 & 0xE0) == 0xC0) {
    len = 2;
    cp = b0 & 0x1Fu;
  } else if ((b0 & 0xF0) == 0xE0) {
    len = 3;
    cp = b0 & 0x0Fu;
  } else if ((b0 & 0xF8) == 0xF0) {
    len = 4;
    cp = b0 & 0x07u;
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    const auto b = static_cast<unsigned char>(s[i + k]);
    if ((b & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b & 0x3Fu);
  }
  const bool overlong = (len == 2 && cp < 0x80) || (len == 3 && cp < 0x800) || (len == 4 && cp < 0x10000);
  if (overlong || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return len;
}

}  // namespace

CsvTable::CsvTable(std::string source, std::vector<std::string> header)
    : source_(std::move(source)), header_(std::move(header)) {}

std::optional<std::size_t> CsvTable::find_column(std::string_view name) const {
  for (std::size_t c = 0; c < header_.size(); ++c) {
    if (header_[c] == name) return c;
  }
  return std::nullopt;
}

std::size_t CsvTable::column(std::string_view name) const {
  if (auto c = find_column(name)) return *c;
  throw DataError(source_ + ": no column '" + std::string(name) + "' (columns: " + quoted_list(header_) + ")");
}

std::string CsvTable::where(std::size_t row) const {
  std::string out = source_ + " row " + std::to_string(row_numbers_[row]);
  if (lines_[row] != row_numbers_[row]) out += " (line " + std::to_string(lines_[row]) + ")";
  return out;
}

std::string CsvTable::where(std::size_t row, std::size_t col) const {
  return where(row) + ", column '" + header_[col] + "'";
}

bool CsvTable::is_missing(std::size_t row, std::size_t col) const {
  const std::string& f = rows_[row][col];
  return f.find_first_not_of(" \t") == std::string::npos || f == "NA";
}

double CsvTable::number(std::size_t row, std::size_t col) const {
  const std::string& f = rows_[row][col];
  if (auto v = parse_double(f)) return *v;
  if (is_missing(row, col)) throw DataError(where(row, col) + ": missing value; expected a number");
  throw DataError(where(row, col) + ": '" + f +
                  "' is not a finite number (expected e.g. 0.75, '.' as decimal separator)");
}

std::optional<double> CsvTable::optional_number(std::size_t row, std::size_t col) const {
  if (is_missing(row, col)) return std::nullopt;
  return number(row, col);
}

CsvTable CsvTable::filter(const std::function<bool(std::size_t)>& keep) const {
  CsvTable out(source_, header_);
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    if (keep(r)) out.add_row(rows_[r], row_numbers_[r], lines_[r]);
  }
  return out;
}

void CsvTable::add_row(std::vector<std::string> fields, std::size_t row_number, std::size_t line) {
  rows_.push_back(std::move(fields));
  row_numbers_.push_back(row_number);
  lines_.push_back(line);
}

namespace {
bool formula_start(char c) {
  return c == '=' || c == '+' || c == '-' || c == '@' || c == '\t' || c == '\r';
}
}  // namespace

CsvTable parse_csv(std::string_view text, const std::string& source) {
  std::size_t i = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") i = 3;  // byte-order mark

  std::vector<std::vector<std::string>> records;
  std::vector<std::size_t> record_lines;
  std::size_t line = 1;
  const auto fail = [&](std::size_t at_line, const std::string& what) {
    throw DataError(source + " line " + std::to_string(at_line) + ": " + what);
  };

  while (i < text.size()) {
    // Skip blank lines between records.
    if (text[i] == '\n') {
      ++line;
      ++i;
      continue;
    }
    if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') {
      ++line;
      i += 2;
      continue;
    }
    const std::size_t record_line = line;
    std::vector<std::string> fields;
    std::string field;
    bool end_of_record = false;
    while (!end_of_record) {
      field.clear();
      if (i < text.size() && text[i] == '"') {
        const std::size_t quote_line = line;
        ++i;
        for (;;) {
          if (i >= text.size()) fail(quote_line, "unterminated quoted field (a '\"' opened here is never closed)");
          const char c = text[i];
          if (c == '"') {
            if (i + 1 < text.size() && text[i + 1] == '"') {
              field += '"';
              i += 2;
              continue;
            }
            ++i;
            break;
          }
          if (c == '\n') ++line;
          const std::size_t len = utf8_length(text, i);
          if (len == 0) fail(line, "invalid UTF-8 byte sequence");
          field.append(text.substr(i, len));
          i += len;
        }
        if (i < text.size() && text[i] != ',' && text[i] != '\n' &&
            !(text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n')) {
          fail(line, "unexpected character after the closing quote of field " + std::to_string(fields.size() + 1) +
                         " (a quote inside a quoted field must be doubled: \"\")");
        }
      } else {
        while (i < text.size() && text[i] != ',' && text[i] != '\n' &&
               !(text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n')) {
          if (text[i] == '"') {
            fail(line, "quote inside unquoted field " + std::to_string(fields.size() + 1) +
                           " (enclose the field in quotes and double the quote: \"\")");
          }
          const std::size_t len = utf8_length(text, i);
          if (len == 0) fail(line, "invalid UTF-8 byte sequence");
          field.append(text.substr(i, len));
          i += len;
        }
      }
      // csv_field's formula guard comes off: a leading ' before ', = + - @ TAB or CR.
      if (field.size() > 1 && field[0] == '\'' && (field[1] == '\'' || formula_start(field[1]))) field.erase(0, 1);
      fields.push_back(field);
      if (i >= text.size()) {
        end_of_record = true;
      } else if (text[i] == ',') {
        ++i;
      } else {
        i += text[i] == '\r' ? 2 : 1;
        ++line;
        end_of_record = true;
      }
    }
    records.push_back(std::move(fields));
    record_lines.push_back(record_line);
  }

  if (records.empty()) throw DataError(source + ": empty file; expected a header row");
  std::vector<std::string> header = records.front();
  std::unordered_set<std::string> seen;
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (header[c].empty()) fail(record_lines[0], "header column " + std::to_string(c + 1) + " has no name");
    if (!seen.insert(header[c]).second)
      fail(record_lines[0], "duplicate column name '" + header[c] + "' in the header");
  }
  CsvTable table(source, header);
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != header.size()) {
      std::string where = source + " row " + std::to_string(r + 1);
      if (record_lines[r] != r + 1) where += " (line " + std::to_string(record_lines[r]) + ")";
      throw DataError(where + ": " + std::to_string(records[r].size()) + " fields, but the header has " +
                      std::to_string(header.size()));
    }
    table.add_row(std::move(records[r]), r + 1, record_lines[r]);
  }
  return table;
}

CsvTable read_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError(path.string() + ": cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw DataError(path.string() + ": read error");
  return parse_csv(buffer.str(), path.string());
}

bool formula_guarded(std::string_view text) {
  if (text.empty()) return false;
  return text.front() == '\'' || (formula_start(text.front()) && !parse_double(text));
}

std::string csv_field(std::string_view text) {
  const std::string guard = formula_guarded(text) ? "'" : "";
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return guard + std::string(text);
  std::string out = "\"" + guard;
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

std::optional<double> parse_double(std::string_view text) {
  const auto first_char = text.find_first_not_of(" \t");
  if (first_char == std::string_view::npos) return std::nullopt;
  const auto last_char = text.find_last_not_of(" \t");
  text = text.substr(first_char, last_char - first_char + 1);
  if (text.front() == '+') {
    text.remove_prefix(1);
    if (text.empty() || text.front() == '-') return std::nullopt;
  }
  double value = 0.0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

}  // namespace tava::stats
