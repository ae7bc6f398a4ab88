#include "tava/server/events_log.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <set>

#include "tava/core/rng.hpp"
#include "tava/server/api.hpp"
#include "tava/study/json_input.hpp"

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

Json decode_detail(const ClientEventName& name, const Json& given, const std::string& where) {
  if (!given.is_object()) throw InvalidInput(where + ": must be an object");
  study::JsonObject detail(given, where);
  for (const auto& k : name.keys) detail.get(k.key, false);
  detail.finish();
  Json out = Json::object();
  for (const auto& k : name.keys) {
    const std::string what = where + "." + k.key;
    if (!given.contains(k.key)) throw InvalidInput(what + ": required for a " + name.name + " event");
    const Json& v = given.at(k.key);
    switch (k.kind) {
      case Kind::integer:
        out[k.key] = study::json_integer(what, v, static_cast<long>(k.lo), static_cast<long>(k.hi));
        break;
      case Kind::number:
        out[k.key] = study::json_number(what, v, k.lo, k.hi);
        break;
      case Kind::text: {
        const std::string text = study::json_string(what, v, static_cast<std::size_t>(k.hi));
        for (const unsigned char c : text) {
          const bool ok = std::isalnum(c) != 0 || c == '_' || c == '-' || c == '.';
          if (!ok) throw InvalidInput(what + ": '" + brief(text) + "' is not a screen name (letters, digits, _ - .)");
        }
        out[k.key] = text;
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
  study::JsonObject batch(body, "body");
  const Json* given = batch.get("events", false);
  batch.finish();
  if (given == nullptr) throw InvalidInput("events: required");
  const Json& list = *given;
  if (!list.is_array() || list.empty() || list.size() > kMaxEventsPerRequest) {
    throw InvalidInput("events: must be a list of 1 to " + std::to_string(kMaxEventsPerRequest) + " events, got " +
                       brief(list));
  }
  std::vector<ClientEvent> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = "events[" + std::to_string(i + 1) + "]";
    const Json& e = list[i];
    if (!e.is_object()) throw InvalidInput(where + ": must be an object {event, client_ms, mission, site, detail}");
    study::JsonObject event(e, where);
    const Json* name_given = event.get("event", false);
    const Json* client_ms = event.get("client_ms", false);
    const auto mission = event.optional_integer("mission", 0, 1000);
    const auto site = event.optional_integer("site", 0, 10000);
    const Json* detail_given = event.get("detail", false);
    event.finish();
    ClientEvent ce;
    if (name_given == nullptr || !name_given->is_string())
      throw InvalidInput(where + ".event: required, one of " + names_text());
    ce.event = name_given->get<std::string>();
    const auto& names = client_event_names();
    const auto name = std::find_if(names.begin(), names.end(), [&](const auto& n) { return ce.event == n.name; });
    if (name == names.end())
      throw InvalidInput(where + ".event: '" + brief(ce.event) + "' is not one of " + names_text());
    if (client_ms == nullptr)
      throw InvalidInput(where + ".client_ms: required (ms since the page loaded, performance.now())");
    ce.client_ms = study::json_number(where + ".client_ms", *client_ms, 0, 1e10);
    ce.mission = mission.value_or(0), ce.site = site.value_or(0);
    if (ce.site > 0 && ce.mission == 0) throw InvalidInput(where + ".site: given without its mission");
    const Json detail = detail_given != nullptr ? *detail_given : Json::object();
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
  append(participant, std::string(info(Step::site).event), mission, site, detail);
}

void EventsLog::trust(const std::string& participant, int mission, int site, Json detail) {
  append(participant, std::string(info(Step::trust).event), mission, site, detail);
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
    throw ServiceError(ErrorCode::too_large, "events: this participant has stored the most events the server keeps (" +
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
    if (d.is_object() && d.value("answer", "") == info(Step::instructions).event) ++n;
  }
  return n;
}

}  // namespace tava::server
