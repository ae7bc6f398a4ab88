// The one strict decoder of JSON input (the API's request bodies, the page's events, questionnaire answers):
// the bytes checked before any parsing (nesting depth, NUL), no duplicate keys, nothing after the value; an
// object read key by key with every unread key an error; numbers, integers and strings checked against their
// ranges. Every error is InvalidInput naming the field (`where.key`), the value (briefly) and the accepted range.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

namespace tava::study {

// A value for an error message: at most `max` bytes of its JSON text, or of the text with bytes outside
// printable ASCII as \xNN (a longer one ends in "…"), so a message never echoes an unbounded value.
std::string brief(const nlohmann::json& value, std::size_t max = 40);
std::string brief(const std::string& text, std::size_t max = 40);

// Nesting depth and stray bytes of a JSON text, on the raw bytes, before a parser (which recurses when it
// builds and prints values) sees them: more than `max_depth` levels or a NUL byte is InvalidInput ("body: …").
void check_json_bytes(const std::string& text, int max_depth);

// A JSON text as an object, strictly: at most `max_depth` levels of nesting (checked on the bytes first; -1:
// not checked here), no key given twice, nothing after the value. An empty (or blank) text is the empty object.
nlohmann::json parse_strict_object(const std::string& text, int max_depth);

// The checks of one value; `what` names it in the message.
double json_number(const std::string& what, const nlohmann::json& v, double lo, double hi);
int json_integer(const std::string& what, const nlohmann::json& v, long lo, long hi);  // 3.0 is an integer
// 1 to max_length bytes without control characters.
std::string json_string(const std::string& what, const nlohmann::json& v, std::size_t max_length);

// A JSON object whose keys are read one by one; finish() rejects the keys that were not read. `where` prefixes
// the keys in messages ("" or "body": the key alone).
class JsonObject {
 public:
  JsonObject(nlohmann::json doc, std::string where);

  [[nodiscard]] bool has(const std::string& key) const;  // given and not null
  // The value of `key` (null when absent and not required: nullptr); marks it read.
  const nlohmann::json* get(const std::string& key, bool required);
  double number(const std::string& key, double lo, double hi) { return *optional_number(key, lo, hi, true); }
  std::optional<double> optional_number(const std::string& key, double lo, double hi, bool required = false);
  int integer(const std::string& key, long lo, long hi) { return *optional_integer(key, lo, hi, true); }
  std::optional<int> optional_integer(const std::string& key, long lo, long hi, bool required = false);
  bool boolean(const std::string& key, std::optional<bool> fallback = std::nullopt);
  std::string string(const std::string& key, std::size_t max_length, bool required = true);
  const nlohmann::json& raw(const std::string& key, bool required);  // null when absent
  void finish() const;                                               // InvalidInput for an unread key
  [[nodiscard]] const nlohmann::json& doc() const { return doc_; }
  [[nodiscard]] std::string name(const std::string& key) const;  // the key as messages name it

 private:
  nlohmann::json doc_;
  std::string where_;
  std::set<std::string> seen_;
};

}  // namespace tava::study
