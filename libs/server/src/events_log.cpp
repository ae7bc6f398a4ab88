#include "tava/server/events_log.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <set>

#include "tava/core/rng.hpp"
#include "tava/server/api.hpp"

namespace tava::server {

namespace {

// The page's event names, each with the keys of its detail (all required) and their types.
enum class Kind { integer, number, text, device };
struct DetailKey {
  const char* key;
  Kind kind;
  double lo, hi;  // integer, number: the range; text: the length
};
struct ClientEventName {
  const char* name;
  std::vector<DetailKey> keys;
};

constexpr double kMaxPixels = 100000, kMaxMs = 1e9;

const std::vector<ClientEventName>& client_event_names() {
  static const std::vector<ClientEventName> names{
      {"load",
       {{"device", Kind::device, 0, 0},
        {"width", Kind::integer, 0, kMaxPixels},
        {"height", Kind::integer, 0, kMaxPixels}}},
      {"page", {{"screen", Kind::text, 1, 64}}},
      {"hidden", {}},
      {"visible", {{"hidden_ms", Kind::number, 0, kMaxMs}}},
      {"resize", {{"width", Kind::integer, 0, kMaxPixels}, {"height", Kind::integer, 0, kMaxPixels}}},
      {"too_small", {{"width", Kind::integer, 0, kMaxPixels}, {"height", Kind::integer, 0, kMaxPixels}}},
  };
  return names;
}

constexpr std::array<const char*, 3> kDevices{"desktop", "phone", "tablet"};

std::string names_text() {
  std::string out;
  for (const auto& n : client_event_names()) out += (out.empty() ? "" : ", ") + std::string(n.name);
  return out;
}

void require_keys(const Json& object, const std::string& where, const std::set<std::string>& allowed) {
  for (const auto& [key, value] : object.items()) {
    if (!allowed.count(key)) throw InvalidInput((where == "body" ? "" : where + ".") + brief(key) + ": unknown key");
  }
}

double number_in(const Json& v, const std::string& what, double lo, double hi) {
  if (!v.is_number()) throw InvalidInput(what + ": " + brief(v) + " is not a number");
  const double x = v.get<double>();
  require_in_range(what, x, lo, hi);
  return x;
}

int integer_in(const Json& v, const std::string& what, double lo, double hi) {
  const bool integral =
      v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>());
  if (!integral) throw InvalidInput(what + ": " + brief(v) + " is not an integer");
  return static_cast<int>(number_in(v, what, lo, hi));
}

Json decode_detail(const ClientEventName& name, const Json& given, const std::string& where) {
  if (!given.is_object()) throw InvalidInput(where + ": must be an object");
  std::set<std::string> allowed;
  for (const auto& k : name.keys) allowed.insert(k.key);
  require_keys(given, where, allowed);
  Json out = Json::object();
  for (const auto& k : name.keys) {
    const std::string what = where + "." + k.key;
    if (!given.contains(k.key)) throw InvalidInput(what + ": required for a " + name.name + " event");
    const Json& v = given.at(k.key);
    switch (k.kind) {
      case Kind::integer:
        out[k.key] = integer_in(v, what, k.lo, k.hi);
        break;
      case Kind::number:
        out[k.key] = number_in(v, what, k.lo, k.hi);
        break;
      case Kind::text: {
        if (!v.is_string()) throw InvalidInput(what + ": " + brief(v) + " is not a string");
        const auto s = v.get<std::string>();
        if (s.size() < static_cast<std::size_t>(k.lo) || s.size() > static_cast<std::size_t>(k.hi))
          throw InvalidInput(what + ": must have 1 to " + std::to_string(static_cast<int>(k.hi)) + " characters");
        for (const unsigned char c : s) {
          const bool ok = std::isalnum(c) != 0 || c == '_' || c == '-' || c == '.';
          if (!ok) throw InvalidInput(what + ": '" + brief(s) + "' is not a screen name (letters, digits, _ - .)");
        }
        out[k.key] = s;
        break;
      }
      case Kind::device: {
        const bool known =
            v.is_string() && std::find(kDevices.begin(), kDevices.end(), v.get<std::string>()) != kDevices.end();
        if (!known) throw InvalidInput(what + ": " + brief(v) + " is not desktop, phone or tablet");
        out[k.key] = v;
        break;
      }
    }
  }
  return out;
}

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace

std::vector<ClientEvent> decode_client_events(const Json& body) {
  require_keys(body, "body", {"events"});
  if (!body.contains("events")) throw InvalidInput("events: required");
  const Json& list = body.at("events");
  if (!list.is_array() || list.empty() || list.size() > kMaxEventsPerRequest) {
    throw InvalidInput("events: must be a list of 1 to " + std::to_string(kMaxEventsPerRequest) + " events, got " +
                       brief(list));
  }
  std::vector<ClientEvent> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = "events[" + std::to_string(i + 1) + "]";
    const Json& e = list[i];
    if (!e.is_object()) throw InvalidInput(where + ": must be an object {event, client_ms, mission, site, detail}");
    require_keys(e, where, {"event", "client_ms", "mission", "site", "detail"});
    ClientEvent ce;
    if (!e.contains("event") || !e.at("event").is_string())
      throw InvalidInput(where + ".event: required, one of " + names_text());
    ce.event = e.at("event").get<std::string>();
    const auto& names = client_event_names();
    const auto name = std::find_if(names.begin(), names.end(), [&](const auto& n) { return ce.event == n.name; });
    if (name == names.end())
      throw InvalidInput(where + ".event: '" + brief(ce.event) + "' is not one of " + names_text());
    if (!e.contains("client_ms"))
      throw InvalidInput(where + ".client_ms: required (ms since the page loaded, performance.now())");
    ce.client_ms = number_in(e.at("client_ms"), where + ".client_ms", 0, 1e10);
    if (e.contains("mission")) ce.mission = integer_in(e.at("mission"), where + ".mission", 0, 1000);
    if (e.contains("site")) ce.site = integer_in(e.at("site"), where + ".site", 0, 10000);
    if (ce.site > 0 && ce.mission == 0) throw InvalidInput(where + ".site: given without its mission");
    const Json detail = e.contains("detail") ? e.at("detail") : Json::object();
    if (detail.dump().size() > kMaxEventDetailBytes) {
      throw InvalidInput(where + ".detail: larger than " + std::to_string(kMaxEventDetailBytes) + " bytes as JSON");
    }
    ce.detail = decode_detail(*name, detail, where + ".detail");
    out.push_back(std::move(ce));
  }
  return out;
}

std::map<std::string, EventSummary> summarise_events(const std::vector<store::EventRecord>& events) {
  std::map<std::string, EventSummary> out;
  for (const auto& e : events) {
    auto& s = out[e.participant];
    if (e.event == "reload" || e.event == "tab_opened") {
      ++s.reloads;
    } else if (e.event == "visible" || (e.event == "load" && s.device.empty())) {
      const Json d = Json::parse(e.detail, nullptr, false);
      if (!d.is_object()) continue;
      if (e.event == "visible") {
        s.hidden_s += d.value("hidden_ms", 0.0) / 1000.0;
      } else {
        s.device = d.value("device", "");
        if (d.contains("width")) s.viewport_width = d.at("width").get<int>();
        if (d.contains("height")) s.viewport_height = d.at("height").get<int>();
      }
    }
  }
  return out;
}

std::map<std::pair<int, int>, SiteEvents> site_events(const std::vector<store::EventRecord>& events) {
  std::map<std::pair<int, int>, SiteEvents> out;
  for (const auto& e : events) {
    if (e.site == 0) continue;
    const bool load = e.event == "reload" || e.event == "tab_opened";
    if (!load && e.event != "tab_taken_over" && e.event != "visible") continue;
    const Json d = Json::parse(e.detail, nullptr, false);
    if (!d.is_object()) continue;
    auto& s = out[{e.mission, e.site}];
    if (e.event == "visible") {
      s.hidden_ms += d.value("hidden_ms", 0.0);
      continue;
    }
    if (load) ++s.reloads;
    if (d.value("wait_ms_left", 0.0) > 0) s.wait_interrupted = true;
  }
  return out;
}

bool flag_hidden(const study::Testbed& testbed, double hidden_s) {
  return testbed.flag_hidden_s > 0 && hidden_s > testbed.flag_hidden_s;
}

std::vector<std::string> comprehension_options(const study::Study& study, const std::string& participant_id,
                                               std::size_t index) {
  std::vector<std::string> options = study.testbed.comprehension.at(index).options;
  Rng rng = Rng::derive(fnv1a(study.name + "\n" + participant_id), {index});
  for (std::size_t i = options.size(); i > 1; --i) std::swap(options[i - 1], options[rng.below(i)]);
  return options;
}

Json comprehension_orders(const study::Study& study, const std::string& participant_id) {
  Json out = Json::object();
  for (std::size_t i = 0; i < study.testbed.comprehension.size(); ++i)
    out[study.testbed.comprehension[i].id] = comprehension_options(study, participant_id, i);
  return out;
}

void EventsLog::append(const std::string& participant, const std::string& event, int mission, int site,
                       const Json& detail) {
  store::EventRecord e;
  e.participant = participant, e.event = event, e.mission = mission, e.site = site, e.detail = detail.dump();
  store_.append_events(participant, {e});
}

void EventsLog::shown(const std::string& participant, int mission, int site, Json detail) {
  store::EventRecord e;
  e.participant = participant, e.event = "shown", e.mission = mission, e.site = site, e.detail = detail.dump();
  store_.append_event_once(e);
}

void EventsLog::choice(const std::string& participant, int mission, int site, Json detail) {
  append(participant, "choice", mission, site, detail);
}

void EventsLog::trust(const std::string& participant, int mission, int site, Json detail) {
  append(participant, "trust", mission, site, detail);
}

void EventsLog::answer(const std::string& participant, const std::string& answer, int mission, Json detail) {
  detail["answer"] = answer;
  append(participant, "answer", mission, 0, detail);
}

void EventsLog::attempt(const std::string& participant, const std::string& answer, Json detail) {
  detail["answer"] = answer;
  store::EventRecord e;
  e.participant = participant, e.event = "answer", e.detail = detail.dump();
  store_.append_events(participant, {e}, kMaxEventsPerParticipant, kMaxEventBytesPerParticipant);
}

void EventsLog::tab(const std::string& participant, const std::string& event, int mission, int site, Json detail) {
  store::EventRecord e;
  e.participant = participant, e.event = event, e.mission = mission, e.site = site, e.detail = detail.dump();
  store_.append_events(participant, {e}, kMaxEventsPerParticipant, kMaxEventBytesPerParticipant);
}

EventsResult EventsLog::client(const std::string& participant, const std::vector<ClientEvent>& events) {
  std::vector<store::EventRecord> records;
  for (const auto& ce : events) {
    store::EventRecord e;
    e.participant = participant, e.event = ce.event, e.client_ms = ce.client_ms;
    e.mission = ce.mission, e.site = ce.site, e.detail = ce.detail.dump();
    records.push_back(std::move(e));
  }
  if (!store_.append_events(participant, records, kMaxEventsPerParticipant, kMaxEventBytesPerParticipant)) {
    throw ServiceError(Problem::too_large, "events: this participant has stored the most events the server keeps (" +
                                               std::to_string(kMaxEventsPerParticipant) + " events, " +
                                               std::to_string(kMaxEventBytesPerParticipant) +
                                               " bytes of details); none of these " + std::to_string(events.size()) +
                                               " were stored");
  }
  return {events.size()};
}

int EventsLog::comprehension_attempts(const std::string& participant) {
  int n = 0;
  for (const auto& e : store_.events(participant)) {
    if (e.event != "answer") continue;
    const Json d = Json::parse(e.detail, nullptr, false);
    if (d.is_object() && d.value("answer", "") == "instructions") ++n;
  }
  return n;
}

}  // namespace tava::server
