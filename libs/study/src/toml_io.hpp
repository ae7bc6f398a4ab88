// The study file's TOML, read and written the same way everywhere (study.cpp, questionnaire.cpp): a reader of
// one table that rejects the keys it did not read, and the writer's quoting and number format.
#pragma once

#include <toml++/toml.h>

#include <cmath>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "tava/core/error.hpp"

namespace tava::study::toml_io {

// Reads the keys of one table and rejects the ones it did not read (typos are errors, not silent defaults).
class TableReader {
 public:
  TableReader(const toml::table* table, std::string path, std::string source)
      : table_(table), path_(std::move(path)), source_(std::move(source)) {}

  [[nodiscard]] bool present() const { return table_ != nullptr; }

  double number(const std::string& key, double fallback, double lo, double hi) {
    const toml::node* node = get(key);
    if (node == nullptr) return fallback;
    std::optional<double> v = node->value<double>();
    if (!node->is_number() || !v) fail(key, "must be a number");
    if (!(*v >= lo && *v <= hi)) {
      fail(key, format_value(*v) + " is outside [" + format_value(lo) + ", " + format_value(hi) + "]");
    }
    return *v;
  }
  long integer(const std::string& key, long fallback, long lo, long hi) {
    const toml::node* node = get(key);
    if (node == nullptr) return fallback;
    if (!node->is_integer()) fail(key, "must be an integer");
    const auto v = node->value<long>().value();
    if (v < lo || v > hi) {
      fail(key, std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v;
  }
  std::string string(const std::string& key, const std::string& fallback) {
    const toml::node* node = get(key);
    if (node == nullptr) return fallback;
    if (!node->is_string()) fail(key, "must be a string");
    return node->value<std::string>().value();
  }
  bool boolean(const std::string& key, bool fallback) {
    const toml::node* node = get(key);
    if (node == nullptr) return fallback;
    if (!node->is_boolean()) fail(key, "must be true or false");
    return node->value<bool>().value();
  }
  // A list of strings; `fallback` when the key is absent.
  std::vector<std::string> strings(const std::string& key, const std::vector<std::string>& fallback) {
    const toml::array* list = array(key);
    if (list == nullptr) return fallback;
    std::vector<std::string> out;
    for (const auto& v : *list) {
      if (!v.is_string()) fail(key, "must be a list of strings");
      out.push_back(v.value<std::string>().value());
    }
    return out;
  }
  const toml::array* array(const std::string& key) {
    const toml::node* node = get(key);
    if (node == nullptr) return nullptr;
    if (!node->is_array()) fail(key, "must be a list");
    return node->as_array();
  }
  TableReader table(const std::string& key) {
    const toml::node* node = get(key);
    if (node != nullptr && !node->is_table()) fail(key, "must be a table");
    return {node == nullptr ? nullptr : node->as_table(), where(key), source_};
  }
  // Throws for keys that were not read.
  void finish() const {
    if (table_ == nullptr) return;
    for (const auto& [key, value] : *table_) {
      if (!seen_.count(std::string(key.str()))) {
        throw InvalidInput(source_ + ": unknown key '" + where(std::string(key.str())) +
                           "' (see `tava simulate --print-study exp2` for the keys)");
      }
    }
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InvalidInput(source_ + ": " + where(key) + ": " + what);
  }
  [[nodiscard]] std::string where(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  const toml::node* get(const std::string& key) {
    seen_.insert(key);
    return table_ == nullptr ? nullptr : table_->get(key);
  }
  const toml::table* table_;
  std::string path_, source_;
  std::set<std::string> seen_;
};

// The accepted names of a choice key, for its error message: "a, b, c".
inline std::string names_text(std::span<const std::string_view> names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) text += (i ? ", " : "") + std::string(names[i]);
  return text;
}

inline std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\n')
      out += "\\n";
    else if (c == '\t')
      out += "\\t";
    else if (c == '\r')
      out += "\\r";
    else {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
  }
  return out + "\"";
}

// A float as TOML writes it: shortest round-trip form, with ".0" when it would read as an integer.
inline std::string number(double v) {
  const std::string text = format_value(v);
  return text.find_first_of(".e") == std::string::npos && std::isfinite(v) ? text + ".0" : text;
}

}  // namespace tava::study::toml_io
