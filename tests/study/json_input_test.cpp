// The one strict JSON decoder (json_input.hpp) on its own: what it refuses, each error naming the field, the
// value and the range, and what it reads.
#include "tava/study/json_input.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "tava/core/error.hpp"

namespace {

using namespace tava::study;
using Json = nlohmann::json;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const tava::InvalidInput& e) {
    return e.what();
  }
  return "";
}

TEST(JsonInput, TheBytesAreCheckedBeforeParsing) {
  EXPECT_EQ(error_of([] { parse_strict_object("[[[[1]]]]", 3); }), "body: JSON nested deeper than 3 levels");
  EXPECT_TRUE(error_of([] { parse_strict_object("[[[1]]]", 3); }).find("must be a JSON object") != std::string::npos);
  // Brackets inside strings are no nesting.
  EXPECT_EQ(parse_strict_object(R"({"a":"[[[[["})", 1).at("a"), "[[[[[");
  EXPECT_EQ(error_of([] { parse_strict_object(std::string("{}\0", 3), 5); }), "body: contains a NUL byte");
}

TEST(JsonInput, DuplicateKeysTrailingBytesAndNonObjectsAreRefused) {
  EXPECT_EQ(error_of([] { parse_strict_object(R"({"a":1,"b":{"c":1,"c":2}})", 8); }),
            "body: the key 'c' is given twice");
  EXPECT_TRUE(error_of([] { parse_strict_object(R"({"a":1} x)", 8); }).find("body: not valid JSON") == 0);
  EXPECT_TRUE(error_of([] { parse_strict_object(R"({"a":1e400})", 8); }).find("body: not valid JSON") == 0);
  EXPECT_EQ(error_of([] { parse_strict_object("5", 8); }), "body: must be a JSON object, got number");
  EXPECT_EQ(parse_strict_object(" \n", 8), Json::object());
}

TEST(JsonInput, AnObjectIsReadKeyByKeyAndAnUnreadKeyIsAnError) {
  JsonObject o(Json{{"n", 0.5}, {"i", 3.0}, {"s", "ok"}, {"b", true}, {"typo", 1}}, "body");
  EXPECT_EQ(o.number("n", 0, 1), 0.5);
  EXPECT_EQ(o.integer("i", 1, 5), 3);
  EXPECT_EQ(o.string("s", 10), "ok");
  EXPECT_TRUE(o.boolean("b"));
  EXPECT_FALSE(o.optional_number("missing", 0, 1).has_value());
  EXPECT_EQ(error_of([&] { o.finish(); }), "typo: unknown key");
  JsonObject nested(Json{{"x", 1}}, "recruitment");
  EXPECT_EQ(error_of([&] { nested.finish(); }), "recruitment.x: unknown key");
  EXPECT_EQ(error_of([&] { nested.number("y", 0, 1); }), "recruitment.y: required");
}

TEST(JsonInput, ValueChecksNameTheFieldTheValueAndTheRange) {
  EXPECT_EQ(error_of([] { json_number("w", Json("1"), 0, 1); }), "w: \"1\" is not a number");
  EXPECT_EQ(error_of([] { json_number("w", Json(1.5), 0, 1); }), "w: 1.5 is outside [0, 1]");
  EXPECT_EQ(error_of([] { json_integer("m", Json(1.5), 0, 9); }), "m: 1.5 is not an integer");
  EXPECT_EQ(error_of([] { json_integer("m", Json(10), 0, 9); }), "m: 10 is outside [0, 9]");
  EXPECT_EQ(json_integer("m", Json(2.0), 0, 9), 2);
  EXPECT_EQ(error_of([] { json_string("s", Json(""), 4); }), "s: must have 1 to 4 characters");
  EXPECT_EQ(error_of([] { json_string("s", Json("a\tb"), 4); }), "s: contains a control character");
  EXPECT_EQ(error_of([] { json_string("s", Json::array({1}), 4); }), "s: a list of 1 is not a string");
  // Long or binary values are quoted briefly.
  EXPECT_EQ(brief(std::string(50, 'x'), 5), "xxxxx…");
  EXPECT_EQ(brief(std::string("a\x01") + "b"), "a\\x01b");
}

}  // namespace
