#include "tava/study/questionnaire.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include "questionnaire_toml.hpp"
#include "tava/core/error.hpp"
#include "tava/core/rng.hpp"
#include "tava/study/dataset.hpp"
#include "tava/study/json_input.hpp"

namespace tava::study {

using toml_io::names_text;

namespace {

constexpr std::array<std::string_view, 4> kPlacements{"pre-experiment", "pre-mission", "post-mission", "end"};
constexpr std::array<std::string_view, 5> kTypes{"likert", "slider", "choice", "number", "text"};
constexpr std::array<std::string_view, 2> kMethods{"mean", "sum"};

bool is_identifier(const std::string& id) {
  if (id.empty() || id.size() > 40 || id[0] < 'a' || id[0] > 'z') return false;
  return std::all_of(id.begin(), id.end(),
                     [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; });
}

std::string number_text(double v) {
  std::string out;
  append_number(out, v);
  return out;
}

// 64-bit FNV-1a: the participant's and the questionnaire's part of the order's seed.
std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t h = 14695981039346656037ULL;
  for (char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

// The reverse-coded value of a numeric item.
double scored(const QuestionnaireItem& item, double x) {
  if (!item.reverse) return x;
  return item.type == ResponseType::likert ? item.points + 1 - x : item.min + item.max - x;
}

bool on_grid(double x, double origin, double step) {
  const double k = (x - origin) / step;
  return std::abs(k - std::round(k)) <= 1e-6;
}

}  // namespace

std::string_view to_string(Placement placement) {
  return kPlacements[static_cast<std::size_t>(placement)];
}
std::optional<Placement> placement_from_string(std::string_view name) {
  for (std::size_t i = 0; i < kPlacements.size(); ++i) {
    if (kPlacements[i] == name) return static_cast<Placement>(i);
  }
  return std::nullopt;
}
std::string_view to_string(ResponseType type) {
  return kTypes[static_cast<std::size_t>(type)];
}
std::optional<ResponseType> response_type_from_string(std::string_view name) {
  for (std::size_t i = 0; i < kTypes.size(); ++i) {
    if (kTypes[i] == name) return static_cast<ResponseType>(i);
  }
  return std::nullopt;
}

const QuestionnaireItem* Questionnaire::item(std::string_view item_id) const {
  const auto it = std::find_if(items.begin(), items.end(), [&](const auto& i) { return i.id == item_id; });
  return it == items.end() ? nullptr : &*it;
}

std::string Questionnaire::column(const QuestionnaireScore& score) const {
  return score.column.empty() ? id + "_" + score.id : score.column;
}

// ---- definitions ---------------------------------------------------------------------------------------

void Questionnaire::validate(const std::string& where) const {
  const auto fail = [&](const std::string& key, const std::string& what) {
    throw InvalidInput(where + (key.empty() ? "" : "." + key) + ": " + what);
  };
  if (!is_identifier(id)) fail("id", "'" + id + "' must be 1-40 of a-z, 0-9, _ starting with a letter");
  if (items.empty()) fail("item", "needs at least one item");
  std::set<std::string> ids;
  for (const auto& it : items) {
    const std::string at = "item." + (it.id.empty() ? std::string("?") : it.id);
    if (!is_identifier(it.id)) fail(at + ".id", "'" + it.id + "' must be 1-40 of a-z, 0-9, _ starting with a letter");
    if (!ids.insert(it.id).second) fail(at + ".id", "'" + it.id + "' appears twice");
    if (it.text.empty()) fail(at + ".text", "must not be empty");
    switch (it.type) {
      case ResponseType::likert:
        if (it.points < 2 || it.points > 11) fail(at + ".points", std::to_string(it.points) + " is outside [2, 11]");
        if (!it.anchors.empty() && it.anchors.size() != 2 && it.anchors.size() != static_cast<std::size_t>(it.points)) {
          fail(at + ".anchors", "has " + std::to_string(it.anchors.size()) + " labels, needs 2 (the ends) or " +
                                    std::to_string(it.points) + " (one per point)");
        }
        break;
      case ResponseType::slider:
        if (!(std::isfinite(it.min) && std::isfinite(it.max) && it.min < it.max)) {
          fail(at + ".max", "the range [" + format_value(it.min) + ", " + format_value(it.max) + "] is empty");
        }
        if (!(it.step > 0) || !on_grid(it.max, it.min, it.step)) {
          fail(at + ".step", format_value(it.step) + " must be positive and divide max − min");
        }
        if (!it.anchors.empty() && it.anchors.size() != 2) fail(at + ".anchors", "needs 2 labels (the ends)");
        break;
      case ResponseType::number:
        if (!(std::isfinite(it.min) && std::isfinite(it.max) && it.min <= it.max)) {
          fail(at + ".max", "the range [" + format_value(it.min) + ", " + format_value(it.max) + "] is empty");
        }
        if (!(it.step >= 0)) fail(at + ".step", format_value(it.step) + " must be 0 (any value) or positive");
        break;
      case ResponseType::choice: {
        if (it.options.size() < 2) fail(at + ".options", "needs at least 2 options");
        std::set<std::string> seen;
        for (const auto& o : it.options) {
          if (o.empty()) fail(at + ".options", "an option is empty");
          if (!seen.insert(o).second) fail(at + ".options", "'" + o + "' appears twice");
        }
        break;
      }
      case ResponseType::text:
        if (it.max_length < 1 || it.max_length > 10000) {
          fail(at + ".max_length", std::to_string(it.max_length) + " is outside [1, 10000]");
        }
        break;
    }
    if (it.reverse && !it.numeric())
      fail(at + ".reverse", "only numeric items (likert, slider, number) are reverse-coded");
  }
  std::set<std::string> score_ids;
  for (const auto& s : scores) {
    const std::string at = "score." + (s.id.empty() ? std::string("?") : s.id);
    if (!is_identifier(s.id)) fail(at + ".id", "'" + s.id + "' must be 1-40 of a-z, 0-9, _ starting with a letter");
    if (!score_ids.insert(s.id).second) fail(at + ".id", "'" + s.id + "' appears twice");
    if (!s.column.empty() && !is_identifier(s.column)) fail(at + ".column", "'" + s.column + "' is not a column name");
    for (const auto& name : s.items) {
      const QuestionnaireItem* it = item(name);
      if (it == nullptr) fail(at + ".items", "'" + name + "' is not an item of the questionnaire");
      if (!it->numeric())
        fail(at + ".items", "'" + name + "' is a " + std::string(to_string(it->type)) + " item, not numeric");
    }
    if (s.items.empty() && std::none_of(items.begin(), items.end(), [](const auto& i) { return i.numeric(); })) {
      fail(at + ".items", "the questionnaire has no numeric item to score");
    }
  }
}

std::vector<int> item_order(const Questionnaire& q, std::string_view participant, int mission) {
  std::vector<int> order(q.items.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  if (!q.randomize) return order;
  Rng rng = Rng::derive(fnv1a(participant), {fnv1a(q.id), static_cast<std::uint64_t>(mission)});
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);  // Fisher-Yates
  return order;
}

// ---- answers -------------------------------------------------------------------------------------------

std::vector<ItemResponse> check_answers(const Questionnaire& q, const nlohmann::json& answers,
                                        const std::vector<int>& order) {
  const std::string where = "questionnaire '" + q.id + "'";
  std::string ids;
  for (const auto& it : q.items) ids += (ids.empty() ? "" : ", ") + it.id;
  if (answers.is_array()) {
    if (answers.size() != q.items.size()) {
      throw InvalidInput(where + ": a list of answers needs one per item (" + std::to_string(q.items.size()) +
                         "), got " + std::to_string(answers.size()));
    }
  } else if (answers.is_object()) {
    for (const auto& [key, value] : answers.items()) {
      if (q.item(key) == nullptr) {
        throw InvalidInput(where + ": unknown item " + brief(nlohmann::json(key)) + " (items: " + ids + ")");
      }
    }
  } else {
    throw InvalidInput(where + ": must be an object {item id: answer} or a list of answers, got " + brief(answers));
  }
  std::vector<int> position(q.items.size(), 0);
  for (std::size_t k = 0; k < order.size() && k < position.size(); ++k) position[order[k]] = static_cast<int>(k) + 1;

  std::vector<ItemResponse> out;
  for (std::size_t i = 0; i < q.items.size(); ++i) {
    const QuestionnaireItem& it = q.items[i];
    const std::string at = where + ", item '" + it.id + "'";
    const nlohmann::json* v = nullptr;
    if (answers.is_array()) {
      v = &answers[i];
    } else if (const auto f = answers.find(it.id); f != answers.end()) {
      v = &*f;
    }
    ItemResponse r{it.id, std::nullopt, std::nullopt, position[i]};
    if (v == nullptr || v->is_null()) {
      if (it.required) throw InvalidInput(at + ": is required, no answer was given");
      out.push_back(std::move(r));
      continue;
    }
    if (it.numeric()) {
      const double lo = it.type == ResponseType::likert ? 1.0 : it.min;
      const double hi = it.type == ResponseType::likert ? static_cast<double>(it.points) : it.max;
      const double x = json_number(at, *v, lo, hi);
      if (it.type == ResponseType::likert && x != std::floor(x)) {
        throw InvalidInput(at + ": " + brief(*v) + " is not one of the points 1.." + std::to_string(it.points));
      }
      if ((it.type == ResponseType::slider || (it.type == ResponseType::number && it.step > 0)) &&
          !on_grid(x, it.min, it.step)) {
        throw InvalidInput(at + ": " + brief(*v) + " is not on the steps of " + format_value(it.step) + " from " +
                           format_value(it.min));
      }
      r.value = x;
      r.response = number_text(x);
    } else {
      if (!v->is_string()) throw InvalidInput(at + ": " + brief(*v) + " is not a string");
      const std::string text = v->get<std::string>();
      if (it.type == ResponseType::choice) {
        if (std::find(it.options.begin(), it.options.end(), text) == it.options.end()) {
          throw InvalidInput(at + ": " + brief(*v) + " is not one of its " + std::to_string(it.options.size()) +
                             " options");
        }
      } else {
        if (static_cast<int>(text.size()) > it.max_length) {
          throw InvalidInput(at + ": is " + std::to_string(text.size()) + " bytes, at most " +
                             std::to_string(it.max_length));
        }
        if (std::any_of(text.begin(), text.end(), [](char c) {
              const auto u = static_cast<unsigned char>(c);
              return (u < 0x20 && c != '\n' && c != '\t') || u == 0x7f;
            })) {
          throw InvalidInput(at + ": holds a control character");
        }
        if (it.required && text.find_first_not_of(" \t\n") == std::string::npos) {
          throw InvalidInput(at + ": is required, the answer is empty");
        }
      }
      r.response = text;
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<ItemResponse> stored_answers(const Questionnaire& q, const std::map<std::string, std::string>& stored) {
  std::vector<ItemResponse> out;
  for (const auto& it : q.items) {
    ItemResponse r{it.id, std::nullopt, std::nullopt, 0};
    if (const auto f = stored.find(it.id); f != stored.end() && !f->second.empty()) {
      r.response = f->second;
      if (it.numeric()) r.value = std::stod(f->second);
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::map<std::string, std::optional<double>> scores(const Questionnaire& q, const std::vector<ItemResponse>& answers) {
  std::map<std::string, std::optional<double>> out;
  for (const auto& s : q.scores) {
    std::optional<double> total = 0.0;
    int n = 0;
    for (const auto& it : q.items) {
      if (!it.numeric()) continue;
      if (!s.items.empty() && std::find(s.items.begin(), s.items.end(), it.id) == s.items.end()) continue;
      const auto a = std::find_if(answers.begin(), answers.end(), [&](const auto& r) { return r.item == it.id; });
      if (a == answers.end() || !a->value) {
        total.reset();
        break;
      }
      *total += scored(it, *a->value);
      ++n;
    }
    if (total && s.method == QuestionnaireScore::Method::mean) *total /= n;
    out[q.column(s)] = total;
  }
  return out;
}

nlohmann::json sample_answers(const Questionnaire& q, Rng& rng) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& it : q.items) {
    switch (it.type) {
      case ResponseType::likert:
        out[it.id] = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(it.points)));
        break;
      case ResponseType::slider: {
        const auto steps = static_cast<std::uint64_t>(std::llround((it.max - it.min) / it.step));
        out[it.id] = it.min + it.step * static_cast<double>(rng.below(steps + 1));
        break;
      }
      case ResponseType::number: {
        const double step = it.step > 0 ? it.step : 1.0;
        const auto steps = static_cast<std::uint64_t>(std::floor((it.max - it.min) / step));
        out[it.id] = it.min + step * static_cast<double>(rng.below(steps + 1));
        break;
      }
      case ResponseType::choice:
        out[it.id] = it.options[rng.below(it.options.size())];
        break;
      case ResponseType::text:
        out[it.id] = std::string("answer ") + std::to_string(rng.below(1000));
        break;
    }
  }
  return out;
}

nlohmann::json to_json(const Questionnaire& q, const std::vector<int>& order) {
  nlohmann::json items = nlohmann::json::array();
  for (int i : order) {
    const QuestionnaireItem& it = q.items[static_cast<std::size_t>(i)];
    nlohmann::json j = {{"id", it.id}, {"text", it.text}, {"type", to_string(it.type)}, {"required", it.required}};
    switch (it.type) {
      case ResponseType::likert:
        j["points"] = it.points;
        j["anchors"] = it.anchors;
        break;
      case ResponseType::slider:
        j["anchors"] = it.anchors;
        [[fallthrough]];
      case ResponseType::number:
        j["min"] = it.min;
        j["max"] = it.max;
        j["step"] = it.step;
        break;
      case ResponseType::choice:
        j["options"] = it.options;
        break;
      case ResponseType::text:
        j["max_length"] = it.max_length;
        break;
    }
    items.push_back(std::move(j));
  }
  return {{"id", q.id},
          {"title", q.title},
          {"intro", q.intro},
          {"placement", to_string(q.placement)},
          {"items", std::move(items)}};
}

// ---- TOML ----------------------------------------------------------------------------------------------

namespace {

template <std::size_t N>
std::size_t read_name(toml_io::TableReader& t, const std::string& key, const std::array<std::string_view, N>& names,
                      std::size_t fallback) {
  const std::string name = t.string(key, std::string(names[fallback]));
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i] == name) return i;
  }
  t.fail(key, "'" + name + "' is not one of " + names_text(names));
}

// The tables of an array-of-tables key ([[questionnaire.item]]), each read by `read`.
template <class F>
void each_table(toml_io::TableReader& t, const std::string& key, F read) {
  const toml::array* list = t.array(key);
  if (list == nullptr) return;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const toml::node& node = *list->get(i);
    if (!node.is_table()) t.fail(key, "must be a list of tables ([[" + t.where(key) + "]])");
    toml_io::TableReader sub(node.as_table(), t.where(key) + "[" + std::to_string(i + 1) + "]", t.source());
    read(sub);
    sub.finish();
  }
}

std::string list_toml(const std::vector<std::string>& items) {
  std::string text = "[";
  for (std::size_t i = 0; i < items.size(); ++i) text += (i ? ", " : "") + toml_io::quoted(items[i]);
  return text + "]";
}

}  // namespace

Questionnaire read_questionnaire(toml_io::TableReader& t) {
  Questionnaire q;
  q.id = t.string("id", "");
  q.title = t.string("title", "");
  q.intro = t.string("intro", "");
  q.placement = static_cast<Placement>(read_name(t, "placement", kPlacements, 2));
  q.randomize = t.boolean("randomize", false);
  q.source = t.string("source", "");
  q.placeholder = t.boolean("placeholder", false);
  each_table(t, "item", [&](toml_io::TableReader& r) {
    QuestionnaireItem it;
    it.id = r.string("id", "");
    it.text = r.string("text", "");
    it.type = static_cast<ResponseType>(read_name(r, "type", kTypes, 0));
    it.points = static_cast<int>(r.integer("points", it.points, 2, 11));
    it.anchors = r.strings("anchors", {});
    it.min = r.number("min", it.min, -1e12, 1e12);
    it.max = r.number("max", it.max, -1e12, 1e12);
    it.step = r.number("step", it.step, 0.0, 1e12);
    it.options = r.strings("options", {});
    it.max_length = static_cast<int>(r.integer("max_length", it.max_length, 1, 10000));
    it.reverse = r.boolean("reverse", false);
    it.required = r.boolean("required", true);
    q.items.push_back(std::move(it));
  });
  each_table(t, "score", [&](toml_io::TableReader& r) {
    QuestionnaireScore s;
    s.id = r.string("id", "");
    s.items = r.strings("items", {});
    s.method = static_cast<QuestionnaireScore::Method>(read_name(r, "method", kMethods, 0));
    s.column = r.string("column", "");
    q.scores.push_back(std::move(s));
  });
  return q;
}

std::string questionnaire_toml(const Questionnaire& q) {
  using toml_io::number;
  using toml_io::quoted;
  std::string o = "\n[[questionnaire]]\nid = " + quoted(q.id) + "\n";
  if (!q.title.empty()) o += "title = " + quoted(q.title) + "\n";
  if (!q.intro.empty()) o += "intro = " + quoted(q.intro) + "\n";
  o += "placement = " + quoted(std::string(to_string(q.placement))) + "   # " + names_text(kPlacements) + "\n";
  if (q.randomize) o += "randomize = true           # item order drawn per participant (stored)\n";
  if (!q.source.empty()) o += "source = " + quoted(q.source) + "\n";
  if (q.placeholder) o += "placeholder = true         # not the published wording: replace before a real study\n";
  for (const auto& it : q.items) {
    o += "[[questionnaire.item]]\nid = " + quoted(it.id) + "\ntext = " + quoted(it.text) +
         "\ntype = " + quoted(std::string(to_string(it.type))) + "\n";
    switch (it.type) {
      case ResponseType::likert:
        o += "points = " + std::to_string(it.points) + "\n";
        if (!it.anchors.empty()) o += "anchors = " + list_toml(it.anchors) + "\n";
        break;
      case ResponseType::slider:
        if (!it.anchors.empty()) o += "anchors = " + list_toml(it.anchors) + "\n";
        [[fallthrough]];
      case ResponseType::number:
        o += "min = " + number(it.min) + "\nmax = " + number(it.max) + "\nstep = " + number(it.step) + "\n";
        break;
      case ResponseType::choice:
        o += "options = " + list_toml(it.options) + "\n";
        break;
      case ResponseType::text:
        o += "max_length = " + std::to_string(it.max_length) + "\n";
        break;
    }
    if (it.reverse) o += "reverse = true\n";
    if (!it.required) o += "required = false\n";
  }
  for (const auto& s : q.scores) {
    o += "[[questionnaire.score]]\nid = " + quoted(s.id) + "\n";
    if (!s.items.empty()) o += "items = " + list_toml(s.items) + "\n";
    o += "method = " + quoted(std::string(kMethods[static_cast<std::size_t>(s.method)])) + "\n";
    if (!s.column.empty()) o += "column = " + quoted(s.column) + "\n";
  }
  return o;
}

}  // namespace tava::study
