#include "tava/study/json_input.hpp"

#include <cmath>
#include <vector>

#include "tava/core/error.hpp"

namespace tava::study {

using Json = nlohmann::json;

std::string brief(const std::string& text, std::size_t max) {
  std::string out;
  for (const unsigned char c : text) {
    if (out.size() >= max) return out + "…";
    if (c < 0x20 || c == 0x7f || c >= 0x80) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string brief(const Json& value, std::size_t max) {
  if (value.is_array()) return "a list of " + std::to_string(value.size());
  if (value.is_object()) return "an object of " + std::to_string(value.size()) + " keys";
  std::string text = value.dump(-1, ' ', true, Json::error_handler_t::replace);
  if (text.size() > max) text = text.substr(0, max) + "…";
  return text;
}

void check_json_bytes(const std::string& text, int max_depth) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (const char ch : text) {
    if (ch == '\0') throw InvalidInput("body: contains a NUL byte");
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (ch == '\\')
        escaped = true;
      else if (ch == '"')
        in_string = false;
      continue;
    }
    if (ch == '"')
      in_string = true;
    else if (ch == '[' || ch == '{') {
      if (++depth > max_depth) {
        throw InvalidInput("body: JSON nested deeper than " + std::to_string(max_depth) + " levels");
      }
    } else if (ch == ']' || ch == '}') {
      --depth;
    }
  }
}

Json parse_strict_object(const std::string& text, int max_depth) {
  if (max_depth >= 0) check_json_bytes(text, max_depth);
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) return Json::object();
  // Keys seen per open object, to refuse a key given twice (a parser would keep one of them silently).
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  const Json::parser_callback_t strict = [&](int, Json::parse_event_t event, Json& parsed) {
    if (event == Json::parse_event_t::object_start)
      keys.emplace_back();
    else if (event == Json::parse_event_t::object_end)
      keys.pop_back();
    else if (event == Json::parse_event_t::key && !keys.empty() &&
             !keys.back().insert(parsed.get<std::string>()).second) {
      if (duplicate.empty()) duplicate = parsed.get<std::string>();
    }
    return true;
  };
  Json doc;
  try {
    doc = Json::parse(text, strict);
  } catch (const Json::exception& e) {  // parse errors, trailing bytes, numbers out of double's range (1e400)
    throw InvalidInput("body: not valid JSON (" + brief(std::string(e.what()), 200) + ")");
  }
  if (!duplicate.empty()) throw InvalidInput("body: the key '" + brief(duplicate) + "' is given twice");
  if (!doc.is_object()) throw InvalidInput("body: must be a JSON object, got " + std::string(doc.type_name()));
  return doc;
}

double json_number(const std::string& what, const Json& v, double lo, double hi) {
  if (!v.is_number()) throw InvalidInput(what + ": " + brief(v) + " is not a number");
  const double x = v.get<double>();
  require_in_range(what, x, lo, hi);
  return x;
}

int json_integer(const std::string& what, const Json& v, long lo, long hi) {
  const bool integral =
      v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
  if (!integral) throw InvalidInput(what + ": " + brief(v) + " is not an integer");
  const double x = v.get<double>();
  if (x < static_cast<double>(lo) || x > static_cast<double>(hi)) {
    throw InvalidInput(what + ": " + brief(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<int>(x);
}

std::string json_string(const std::string& what, const Json& v, std::size_t max_length) {
  if (!v.is_string()) throw InvalidInput(what + ": " + brief(v) + " is not a string");
  const auto s = v.get<std::string>();
  if (s.empty() || s.size() > max_length) {
    throw InvalidInput(what + ": must have 1 to " + std::to_string(max_length) + " characters");
  }
  for (unsigned char c : s) {
    if (c < 0x20 || c == 0x7f) throw InvalidInput(what + ": contains a control character");
  }
  return s;
}

JsonObject::JsonObject(Json doc, std::string where) : doc_(std::move(doc)), where_(std::move(where)) {}

bool JsonObject::has(const std::string& key) const {
  return doc_.contains(key) && !doc_.at(key).is_null();
}

const Json* JsonObject::get(const std::string& key, bool required) {
  seen_.insert(key);
  if (!has(key)) {
    if (required) throw InvalidInput(name(key) + ": required");
    return nullptr;
  }
  return &doc_.at(key);
}

std::optional<double> JsonObject::optional_number(const std::string& key, double lo, double hi, bool required) {
  const Json* v = get(key, required);
  if (v == nullptr) return std::nullopt;
  return json_number(name(key), *v, lo, hi);
}

std::optional<int> JsonObject::optional_integer(const std::string& key, long lo, long hi, bool required) {
  const Json* v = get(key, required);
  if (v == nullptr) return std::nullopt;
  return json_integer(name(key), *v, lo, hi);
}

bool JsonObject::boolean(const std::string& key, std::optional<bool> fallback) {
  const Json* v = get(key, !fallback.has_value());
  if (v == nullptr) return *fallback;
  if (!v->is_boolean()) throw InvalidInput(name(key) + ": " + brief(*v) + " is not true or false");
  return v->get<bool>();
}

std::string JsonObject::string(const std::string& key, std::size_t max_length, bool required) {
  const Json* v = get(key, required);
  if (v == nullptr) return "";
  return json_string(name(key), *v, max_length);
}

const Json& JsonObject::raw(const std::string& key, bool required) {
  static const Json null;
  const Json* v = get(key, required);
  return v == nullptr ? null : *v;
}

void JsonObject::finish() const {
  for (const auto& [key, value] : doc_.items()) {
    if (!seen_.count(key)) throw InvalidInput(brief(name(key)) + ": unknown key");
  }
}

std::string JsonObject::name(const std::string& key) const {
  return where_.empty() || where_ == "body" ? key : where_ + "." + key;
}

}  // namespace tava::study
