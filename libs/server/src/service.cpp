#include "tava/server/service.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>

#include "tava/study/dataset.hpp"
#include "tava/study/prior_file.hpp"

namespace tava::server {

namespace fs = std::filesystem;

// ---- events ---------------------------------------------------------------------------------------------

void EventHub::publish(const std::string& name, const std::string& data) {
  {
    std::lock_guard lock(mutex_);
    events_.push_back({next_++, name, data});
    while (events_.size() > 1000) events_.pop_front();
  }
  notify_all();
}

std::optional<std::vector<EventHub::Event>> EventHub::take(std::uint64_t& cursor) {
  std::lock_guard lock(mutex_);
  if (closed_) return std::nullopt;
  std::vector<Event> out;
  for (const auto& e : events_) {
    if (e.id > cursor) out.push_back(e);
  }
  cursor = next_ - 1;
  return out;
}

std::uint64_t EventHub::head() {
  std::lock_guard lock(mutex_);
  return next_ - 1;
}

std::uint64_t EventHub::subscribe(std::function<void()> notify) {
  std::lock_guard lock(mutex_);
  const std::uint64_t id = next_subscriber_++;
  subscribers_.emplace(id, std::make_shared<std::function<void()>>(std::move(notify)));
  return id;
}

void EventHub::unsubscribe(std::uint64_t id) {
  std::lock_guard lock(mutex_);
  subscribers_.erase(id);
}

void EventHub::notify_all() {
  std::vector<std::shared_ptr<std::function<void()>>> subscribers;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, f] : subscribers_) subscribers.push_back(f);
  }
  for (const auto& f : subscribers) (*f)();
}

void EventHub::close() {
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
  }
  notify_all();
}

// ---- helpers --------------------------------------------------------------------------------------------

const std::vector<std::string>& tlx_dimensions() {
  static const std::vector<std::string> dims{"mental", "temporal", "performance", "effort", "frustration"};
  return dims;
}

int least_filled_row(const std::vector<int>& counts) {
  return static_cast<int>(std::min_element(counts.begin(), counts.end()) - counts.begin());
}

std::string random_token() {
  std::random_device device;
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (int i = 0; i < 4; ++i) {
    std::uint32_t word = device();
    for (int k = 0; k < 8; ++k, word >>= 4) out += hex[word & 15u];
  }
  return out;
}

namespace {

using store::Progress;

Progress progress_of(const Position& at) { return {std::string(to_string(at.step)), at.mission, at.site}; }

// The typed position of a stored participant (a step name this build does not know is a damaged database).
Position position_of(const store::ParticipantRecord& p) {
  const auto step = step_from_string(p.progress.step);
  if (!step) throw store::StoreError("participant " + p.id + ": stored at an unknown step '" + p.progress.step + "'");
  return {*step, p.progress.mission, p.progress.site};
}

// The step names of the participants who hold no Latin-square row (the store counts the others).
std::vector<std::string> free_steps() {
  std::vector<std::string> out;
  for (const auto& s : kSteps) {
    if (!s.holds_slot) out.emplace_back(s.name);
  }
  return out;
}

// The protocol's steps for the pages (GET /api/state, the admin list), in protocol order: the pages take the
// step names from here.
Json steps_json() {
  Json out = Json::array();
  for (const auto& s : kSteps) {
    out.push_back({{"step", std::string(s.name)}, {"phase", std::string(to_string(s.phase))}, {"final", s.final}});
  }
  return out;
}

// What a refusal calls an answer: its name, with the mission and site its call names.
std::string answer_text(Answer answer, int mission, int site) {
  const Transition& t = transition(answer);
  std::string out(t.name);
  if (t.scope == Scope::site) out += " " + std::to_string(site) + " of mission";
  if (t.scope != Scope::participant) out += " " + std::to_string(mission);
  return out;
}

std::string number_text(double v) {
  std::string out;
  study::append_number(out, v);
  return out;
}

// Route positions of the town map, in [0, 1]²: a serpentine through a grid, the same for every participant.
Json route_map(int sites, int current) {
  const int cols = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(sites)))));
  const int rows = (sites + cols - 1) / cols;
  Json route = Json::array();
  for (int i = 0; i < sites; ++i) {
    const int r = i / cols, c = (r % 2 == 0) ? i % cols : cols - 1 - i % cols;
    route.push_back({std::round(1000.0 * (c + 0.5) / cols) / 1000.0, std::round(1000.0 * (r + 0.5) / rows) / 1000.0});
  }
  return {{"route", route}, {"current", current}};
}

Json record_json(const Scenario& scenario, const SiteRecord& r) {
  study::MissionRow id;
  const study::TrialRow t = study::trial_row(id, scenario, r);
  return {{"prior_threat", r.prior_threat}, {"success", r.success ? 1 : 0}, {"agreed", r.agreed ? 1 : 0},
          {"trust_estimate", r.trust_estimate}, {"health_weight_estimate", t.health_weight_estimate},
          {"alpha0", t.alpha0}, {"beta0", t.beta0}, {"v_s", t.v_s}, {"v_f", t.v_f}, {"health", t.health},
          {"time_s", t.time_s}, {"trust_fit_converged", t.trust_fit_converged}, {"belief_updated", r.belief_updated}};
}

Json measures_json(const study::MissionRow& row) {
  Json j = {{"sites", row.sites}, {"average_trust", row.average_trust}, {"end_trust", row.end_trust},
            {"agreements", row.agreements}, {"end_health", row.end_health}, {"time_used_s", row.time_used_s},
            {"performance", row.performance}, {"estimated_health_weight", row.estimated_health_weight}};
  return j;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

Json parse_or_empty(const std::string& text) { return text.empty() ? Json::object() : Json::parse(text); }

// The time now in the stores' format: UTC, milliseconds, e.g. 2026-12-13T07:40:12.345Z.
std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[64];
  std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return text;
}

}  // namespace

// ---- live state -----------------------------------------------------------------------------------------

struct Service::Live {
  int mission = 0;
  std::unique_ptr<Session> session;
  std::vector<SiteRecord> records;
};

struct Service::LiveAgent {
  std::unique_ptr<Session> session;
  std::vector<SiteRecord> records;
  std::shared_ptr<const Scenario> scenario;
};

Service::Service(study::Study study, store::TrialStore& store, ServiceOptions options)
    : study_(std::move(study)), store_(store), options_(std::move(options)) {
  study_.layout.sites = study_.sites;
  study_.validate();
  // The stored definition leaves out the operational keys (max_participants, fast_answer_ms): they change no
  // participant's agent, so a running study may change them, and databases made before they existed match.
  definition_ = study::to_toml(study_, false);
  admin_token_ = options_.admin_token.empty() ? random_token() : options_.admin_token;
  scenario_ = std::make_shared<const Scenario>(study_.scenario());
  model_ = study_.model;
  if (model_.trust.estimation == TrustEstimation::maximum_a_posteriori) {
    const auto population = study::load_trust_population(study_.population, model_.trust.bounds);
    model_.trust.prior = fit_population_prior(population.members, model_.trust.bounds);
  }
  auto grid = std::make_shared<const WeightGrid>(scenario_->num_objectives(), model_.grid_step);
  prior_ = std::make_shared<const WeightBelief>(study::make_prior(study_.prior, *scenario_, grid));
  prior_name_ = study_.prior == "uniform" || study_.prior == "informed" ? study_.prior
                                                                        : fs::path(study_.prior).stem().string();
  for (std::uint64_t seed : study_.layout_seeds) layouts_.push_back(generate_layout(seed, study_.layout));
  store_.register_study(study_.name, definition_);
  if (options_.enroll_per_minute < 0 || options_.enroll_per_minute > 1e6) {
    throw InvalidInput("enrolment rate: " + format_value(options_.enroll_per_minute) + " per minute is outside [0, 1000000] (0: no limit)");
  }
  if (options_.enroll_burst < 1 || options_.enroll_burst > 1000000) {
    throw InvalidInput("enrolment burst: " + std::to_string(options_.enroll_burst) + " is outside [1, 1000000]");
  }
  if (options_.enroll_per_minute > 0) {
    enroll_limiter_ = std::make_unique<RateLimiter>(options_.enroll_per_minute, options_.enroll_burst);
  }
  if (options_.agent_max_agents < 1 || options_.agent_max_agents > 1000000) {
    throw InvalidInput("agent key cap: " + std::to_string(options_.agent_max_agents) + " agents is outside [1, 1000000]");
  }
  if (options_.agent_max_sites && (*options_.agent_max_sites < 1 || *options_.agent_max_sites > 10000)) {
    throw InvalidInput("agent key cap: " + std::to_string(*options_.agent_max_sites) + " sites per agent is outside [1, 10000]");
  }
  for (std::size_t i = 0; i < options_.agent_keys.size(); ++i) {
    const std::string& key = options_.agent_keys[i];
    if (key.size() < 16 || key.size() > 200) {
      throw InvalidInput("agent key " + std::to_string(i + 1) + ": has " + std::to_string(key.size()) +
                         " characters, needs 16 to 200 (e.g. 32 random hex digits: openssl rand -hex 16)");
    }
    for (unsigned char c : key) {
      if (c <= 0x20 || c >= 0x7f) throw InvalidInput("agent key " + std::to_string(i + 1) + ": must be printable ASCII without spaces");
    }
    store::CredentialRecord c;
    c.id = "k-" + random_token().substr(0, 12);
    c.kind = "agent_key", c.study = study_.name, c.hash = sha256_hex(key), c.origin = "command_line";
    c.label = "tava serve --agent-key #" + std::to_string(i + 1);
    c.max_agents = options_.agent_max_agents, c.max_sites = options_.agent_max_sites;
    store_.put_credential(c);
    command_line_key_hashes_.push_back(c.hash);
  }
  {
    std::random_device device;
    for (auto& k : token_key_) k = (static_cast<std::uint64_t>(device()) << 32) | device();
  }
  index_new_participants();
}

Service::~Service() { events_.close(); }

const std::string& Service::study_id() const { return study_.name; }

SessionConfig Service::mission_config(Strategy strategy, double preference_health) const {
  SessionConfig config;
  config.scenario = scenario_;
  config.model = model_;
  config.strategy = strategy;
  config.prior = prior_;
  // Humans: the aligned baseline aligns the robot with the participant's stated preference.
  if (strategy == Strategy::aligned) config.robot_weights = Weights{preference_health, 1.0 - preference_health};
  return config;
}

Strategy Service::strategy_of(const store::ParticipantRecord& p, int mission) const {
  const auto& order = study_.latin_square[static_cast<std::size_t>(p.latin_row) % study_.latin_square.size()];
  return study_.strategies[static_cast<std::size_t>(order[static_cast<std::size_t>(mission - 1)])];
}

// ---- tokens and per-participant locks ------------------------------------------------------------------------

bool tokens_equal(std::string_view a, std::string_view b) {
  // Every byte of the longer string is looked at, whatever differs where: the time depends on the lengths only.
  const std::size_t n = std::max(a.size(), b.size());
  volatile unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < n; ++i) {
    const auto x = static_cast<unsigned char>(i < a.size() ? a[i] : 0);
    const auto y = static_cast<unsigned char>(i < b.size() ? b[i] : 0);
    diff = static_cast<unsigned char>(diff | (x ^ y));
  }
  return diff == 0;
}

namespace {
// SipHash-2-4 (Aumasson & Bernstein): a keyed hash, so which stored tokens a guess is compared with does not
// depend on anything the guesser can predict.
std::uint64_t siphash(const std::array<std::uint64_t, 2>& key, std::string_view data) {
  const auto rotl = [](std::uint64_t x, int b) { return (x << b) | (x >> (64 - b)); };
  std::uint64_t v0 = 0x736f6d6570736575ULL ^ key[0], v1 = 0x646f72616e646f6dULL ^ key[1];
  std::uint64_t v2 = 0x6c7967656e657261ULL ^ key[0], v3 = 0x7465646279746573ULL ^ key[1];
  const auto round = [&] {
    v0 += v1, v1 = rotl(v1, 13), v1 ^= v0, v0 = rotl(v0, 32);
    v2 += v3, v3 = rotl(v3, 16), v3 ^= v2;
    v0 += v3, v3 = rotl(v3, 21), v3 ^= v0;
    v2 += v1, v1 = rotl(v1, 17), v1 ^= v2, v2 = rotl(v2, 32);
  };
  const std::size_t n = data.size();
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t m = 0;
    for (int k = 0; k < 8; ++k) m |= static_cast<std::uint64_t>(static_cast<unsigned char>(data[i + k])) << (8 * k);
    v3 ^= m, round(), round(), v0 ^= m;
  }
  std::uint64_t last = static_cast<std::uint64_t>(n & 0xff) << 56;
  for (int k = 0; i + k < n; ++k) last |= static_cast<std::uint64_t>(static_cast<unsigned char>(data[i + k])) << (8 * k);
  v3 ^= last, round(), round(), v0 ^= last;
  v2 ^= 0xff;
  round(), round(), round(), round();
  return v0 ^ v1 ^ v2 ^ v3;
}
}  // namespace

void Service::index_new_participants() {
  std::lock_guard lock(reindex_mutex_);
  for (const auto& p : store_.participants(study_.name, indexed_seq_)) {
    index_token(p.token, p.id);
    indexed_seq_ = std::max(indexed_seq_, p.seq);
  }
}

void Service::index_token(const std::string& token, const std::string& participant) {
  std::unique_lock lock(tokens_mutex_);
  auto& bucket = tokens_[siphash(token_key_, token)];
  for (const auto& [t, id] : bucket) {
    if (id == participant) return;
  }
  bucket.emplace_back(token, participant);
}

// The participant of a token, through the in-memory index (keyed hash, then a constant-time comparison): no
// database lookup by token, so the answer time does not tell a guesser how close a guess came.
std::string Service::participant_of(const std::string& token) {
  if (token.empty()) throw ServiceError(Problem::unauthorized, "Authorization: a participant token (Bearer) is required");
  const auto lookup = [&] {
    std::shared_lock lock(tokens_mutex_);
    const auto it = tokens_.find(siphash(token_key_, token));
    std::string found;
    if (it != tokens_.end()) {
      for (const auto& [t, id] : it->second) {
        if (tokens_equal(t, token)) found = id;
      }
    }
    return found;
  };
  std::string found = lookup();
  if (found.empty()) {
    // Another server process on the same database (PostgreSQL) may have enrolled this participant: index the
    // participants enrolled since the last look (all of them, whatever the token, so the time does not depend
    // on the guess; one indexed read when there are none, so unknown tokens cannot make the server scan).
    index_new_participants();
    found = lookup();
  }
  if (found.empty()) throw ServiceError(Problem::unauthorized, "Authorization: unknown participant token");
  return found;
}

std::shared_ptr<Service::Slot> Service::slot(const std::string& key) {
  std::lock_guard lock(slots_mutex_);
  auto& s = slots_[key];
  if (!s) s = std::make_shared<Slot>();
  return s;
}

// The calls of one participant run one at a time (their slot's lock); different participants in parallel.
// The record, missions and trials are read (one snapshot) after the lock is taken, so they hold every answer
// acknowledged before.
Service::Held Service::hold(const std::string& token) {
  const std::string id = participant_of(token);
  Held h;
  h.slot = slot(id);
  h.lock = std::unique_lock(h.slot->mutex);
  auto snapshot = store_.snapshot(id);
  if (!snapshot) throw ServiceError(Problem::unauthorized, "Authorization: unknown participant token");
  if (snapshot->participant.study != study_.name) throw ServiceError(Problem::forbidden, "the token belongs to another study");
  h.p = std::move(snapshot->participant);
  h.at = position_of(h.p);
  h.missions = std::move(snapshot->missions);
  h.trials = std::move(snapshot->trials);
  return h;
}

Position Service::next_of(const Held& h, Answer answer, int mission, int site) const {
  if (!allowed(h.at, answer, mission, site)) out_of_order(h.p, answer_text(answer, mission, site));
  return next(h.at, answer);
}

void Service::out_of_order(const store::ParticipantRecord& p, const std::string& wanted) const {
  std::string at = "'" + p.progress.step + "'";
  if (p.progress.mission > 0) at += " of mission " + std::to_string(p.progress.mission);
  if (p.progress.site > 0) at += ", site " + std::to_string(p.progress.site);
  throw ServiceError(Problem::out_of_order, wanted + ": the participant is at step " + at);
}

// Rebuilds the mission's agent by replaying the stored inputs when it is not in memory (restart, eviction).
Service::Live& Service::live_mission(Held& h, int mission) {
  auto& slot = h.slot->live;
  const auto& p = h.p;
  const auto& trials = h.trials;
  const auto& missions = h.missions;
  // Other server processes on the same database may have stored answers since: the cached agent is used only
  // while it holds exactly the stored reports of the mission.
  const auto reported = static_cast<std::size_t>(
      std::count_if(trials.begin(), trials.end(), [&](const auto& t) { return t.mission == mission && t.trust_report; }));
  if (slot && slot->mission == mission && slot->records.size() == reported) return *slot;
  slot.reset();
  const auto it = std::find_if(missions.begin(), missions.end(), [&](const auto& m) { return m.position == mission; });
  if (it == missions.end()) throw ServiceError(Problem::not_found, "mission " + std::to_string(mission) + ": not started");
  auto live = std::make_unique<Live>();
  live->mission = mission;
  SessionConfig config = mission_config(strategy_of(p, mission), it->preference_health);
  config.prior_threats = layouts_[static_cast<std::size_t>(mission - 1)].prior_threat;
  live->session = std::make_unique<Session>(std::move(config), it->initial_trust);
  for (const auto& t : trials) {
    if (t.mission != mission) continue;
    live->session->prompt(t.after_scan);
    if (t.trust_report) live->records.push_back(live->session->submit({t.action, t.threat, *t.trust_report}));
  }
  slot = std::move(live);
  return *slot;
}

Json Service::participant_summary(const store::ParticipantRecord& p) {
  Json order = Json::array();
  for (int m = 1; m <= study_.missions(); ++m) order.push_back(std::string(to_string(strategy_of(p, m))));
  return {{"id", p.id},
          {"recruitment", parse_or_empty(p.recruitment)},
          {"pilot", p.pilot},
          {"excluded", p.excluded},
          {"step", p.progress.step},
          {"mission", p.progress.mission},
          {"site", p.progress.site},
          {"latin_row", p.latin_row},
          {"condition_order", order},
          {"started", p.created_at},
          {"updated", p.updated_at}};
}

void Service::publish(const store::ParticipantRecord& p, const Json& extra) {
  Json doc = {{"participant", participant_summary(p)}};
  if (!extra.is_null()) doc["trial"] = extra;
  events_.publish("participant", doc.dump());
}

store::ParticipantRecord Service::as_stored(const store::ParticipantRecord& p, const Position& next,
                                            bool written) {
  if (!written) {  // another server process stored this answer first: what the store holds
    auto now = store_.participant(p.id);
    return now ? *now : p;
  }
  store::ParticipantRecord q = p;
  q.progress = progress_of(next);
  q.updated_at = utc_now();
  return q;
}

// ---- enrolment and state --------------------------------------------------------------------------------

Json Service::enroll(const std::string& study, const EnrollInput& input) {
  if (study != study_.name) throw ServiceError(Problem::not_found, "study '" + study + "': not served here (this server runs '" + study_.name + "')");
  if (enroll_limiter_) {
    if (const int wait = enroll_limiter_->take(input.client); wait > 0) {
      throw ServiceError(Problem::too_many,
                         "enrolment: more than " + format_value(options_.enroll_per_minute) +
                             " enrolments per minute from your address (bursts of " + std::to_string(options_.enroll_burst) +
                             "); try again in " + std::to_string(wait) + " s",
                         wait);
    }
  }
  const auto recruitment = canonical_recruitment(input.recruitment);
  store::NewParticipant np;
  np.study = study_.name;
  np.token = random_token();
  if (input.pilot_code) np.credential = pilot_link_of(*input.pilot_code);
  np.pilot = np.credential.has_value() || study_.testbed.pilot;
  np.progress = progress_of(kEnrolled);
  np.free_steps = free_steps();
  Json stored = Json::object();
  for (const auto& [k, v] : recruitment) stored[k] = v;
  np.recruitment = stored.dump();
  np.recruitment_key = recruitment_key(recruitment);
  const int cap = study_.testbed.max_participants;
  const auto choose = [&](const std::vector<int>& counts) {
    // The cap counts what the Latin square counts: participants of the main data that neither declined nor
    // were excluded (excluding a fake participant frees its place).
    if (!np.pilot) {
      long taken = 0;
      for (int c : counts) taken += c;
      if (taken >= cap) {
        throw ServiceError(Problem::full, "study '" + study_.name + "': is full (" + std::to_string(cap) +
                                              " participants, its max_participants); no new participants are taken");
      }
    }
    return least_filled_row(counts);
  };
  const auto result = store_.enroll(np, static_cast<int>(study_.latin_square.size()), choose);
  const auto& p = result.participant;
  if (!result.created) {
    if (position_of(p).step == Step::done) {
      throw ServiceError(Problem::already_completed, "recruitment id " + *np.recruitment_key + ": has already completed this study");
    }
    // Resumed only by the browser that holds the participant's token, or with the platform session id of the
    // first enrolment (the same submission reopened); never by the recruitment id alone.
    const bool by_token = !input.token.empty() && tokens_equal(input.token, p.token);
    std::map<std::string, std::string> first;
    const Json stored_ids = parse_or_empty(p.recruitment);
    for (const auto& [k, v] : stored_ids.items()) {
      if (v.is_string()) first[k] = v.get<std::string>();
    }
    const std::string session = platform_session(recruitment), first_session = platform_session(first);
    const bool by_session = !session.empty() && !first_session.empty() &&
                            recruitment_platform(recruitment) == recruitment_platform(first) &&
                            tokens_equal(session, first_session);
    if (!by_token && !by_session) {
      throw ServiceError(Problem::already_enrolled,
                         "recruitment id " + *np.recruitment_key +
                             ": is already taking part in this study; please continue in the browser where you "
                             "started (the same study link of the recruitment platform resumes it there)");
    }
  }
  index_token(p.token, p.id);
  if (result.created) publish(p);
  return {{"token", p.token}, {"participant", p.id}, {"state", p.progress.step}, {"resumed", !result.created}};
}

Json Service::state(const std::string& token) {
  Held h = hold(token);
  const auto& p = h.p;
  const auto& tb = study_.testbed;
  Json missions = Json::array();
  for (int m = 1; m <= study_.missions(); ++m) {
    missions.push_back({{"position", m}, {"sites", study_.sites}, {"layout_seed", study_.layout_seeds[m - 1]}});
  }
  Json comprehension = Json::array();
  for (const auto& q : tb.comprehension) comprehension.push_back({{"id", q.id}, {"question", q.question}, {"options", q.options}});
  Json tlx = Json::array();
  for (const auto& d : tlx_dimensions()) tlx.push_back(d);
  Json config = {{"consent_text", tb.consent_text},
                 {"instructions_text", tb.instructions_text},
                 {"debrief_text", tb.debrief_text},
                 {"muir_items", tb.muir_items},
                 {"reliance_items", tb.reliance_items},
                 {"tlx_items", tlx},
                 {"comprehension", comprehension},
                 {"sites", study_.sites},
                 {"missions", study_.missions()},
                 {"start_health", study_.costs.start_health},
                 {"health_loss", study_.costs.health_loss},
                 {"search_time_s", {{"alone", study_.costs.search_time_s},
                                    {"armored", study_.costs.search_time_s + study_.costs.deploy_time_s}}},
                 {"trust_slider_step", study_.population.slider_step},
                 {"has_completion_url", !tb.completion_url.empty()}};
  Json current = Json::object();
  const Position& pr = h.at;
  if (pr.step == Step::site) {
    Live& live = live_mission(h, pr.mission);
    const double scan = layouts_[pr.mission - 1].after_scan[pr.site - 1];
    current = prompt_json(p, pr.mission, pr.site, live.session->prompt(scan), h.trials);
  } else if (pr.step == Step::trust) {
    const auto& trials = h.trials;
    for (const auto& t : trials) {
      if (t.mission == pr.mission && t.site == pr.site) {
        current = outcome_json(t, trials);
        current["site"] = t.site;
        current["after_scan"] = t.after_scan;
        current["recommendation"] = t.recommendation;
        current["action"] = t.action;
      }
    }
  } else if (pr.step == Step::done) {
    current = {{"redirect_url", tb.completion_url.empty() ? Json(nullptr) : Json(tb.completion_url)}};
  }
  if (pr.step == Step::site || pr.step == Step::trust) {
    // Where the trust slider starts: the mission's last report (its initial report before the first site), so
    // a participant resuming on another device sees the slider where they left it.
    std::optional<double> last;
    for (const auto& m : h.missions) {
      if (m.position == pr.mission) last = m.initial_trust;
    }
    for (const auto& t : h.trials) {  // by site
      if (t.mission == pr.mission && t.trust_report) last = *t.trust_report;
    }
    if (last) current["last_trust_report"] = *last;
  }
  return {{"participant", p.id}, {"study", study_.name}, {"step", to_string(pr.step)}, {"mission", pr.mission},
          {"site", pr.site}, {"pilot", p.pilot}, {"missions", missions}, {"config", config}, {"current", current},
          {"steps", steps_json()}};
}

// ---- the steps before the missions ------------------------------------------------------------------------

Json Service::consent(const std::string& token, bool accept) {
  Held h = hold(token);
  const auto& p = h.p;
  const Answer answer = accept ? Answer::accept_consent : Answer::decline_consent;
  if (auto stored = store_.answer(p.id, answer_kind(answer))) {
    const bool accepted = Json::parse(*stored).at("accept").get<bool>();
    const Answer given = accepted ? Answer::accept_consent : Answer::decline_consent;
    return {{"accept", accepted}, {"step", to_string(transition(given).to)}, {"repeated", true}};
  }
  const Position next = next_of(h, answer);
  const bool written = store_.put_answer(p.id, answer_kind(answer), Json{{"accept", accept}}.dump(), {}, progress_of(next));
  publish(as_stored(p, next, written));
  return {{"accept", accept}, {"step", to_string(next.step)}};
}

Json Service::demographics(const std::string& token, const DemographicsInput& in) {
  Held h = hold(token);
  const auto& p = h.p;
  const std::string kind = answer_kind(Answer::demographics);
  if (store_.answer(p.id, kind)) return {{"step", p.progress.step}, {"repeated", true}};
  const Position next = next_of(h, Answer::demographics);
  const Json doc = {{"age", in.age}, {"gender", in.gender}, {"department", in.department},
                    {"video_game_frequency", in.video_game_frequency}, {"video_game_skill", in.video_game_skill},
                    {"ai_familiarity", in.ai_familiarity}};
  std::vector<store::QuestionnaireItem> items;
  for (const auto& [key, value] : doc.items()) {
    items.push_back({p.id, 0, "demographics", key, value.is_string() ? value.get<std::string>() : value.dump()});
  }
  const bool written = store_.put_answer(p.id, kind, doc.dump(), items, progress_of(next));
  publish(as_stored(p, next, written));
  return {{"step", to_string(next.step)}};
}

Json Service::instructions(const std::string& token, const std::map<std::string, std::string>& answers) {
  Held h = hold(token);
  const auto& p = h.p;
  const std::string kind = answer_kind(Answer::instructions);
  if (store_.answer(p.id, kind)) {
    return {{"correct", true}, {"wrong", Json::array()}, {"step", p.progress.step}, {"repeated", true}};
  }
  const Position next = next_of(h, Answer::instructions);
  for (const auto& [id, answer] : answers) {
    const auto& qs = study_.testbed.comprehension;
    if (std::none_of(qs.begin(), qs.end(), [&, &key = id](const auto& q) { return q.id == key; })) {
      throw InvalidInput("comprehension." + id + ": not a question of this study");
    }
  }
  Json wrong = Json::array();
  for (const auto& q : study_.testbed.comprehension) {
    const auto it = answers.find(q.id);
    if (it == answers.end() || it->second != q.answer) wrong.push_back(q.id);
  }
  if (!wrong.empty()) return {{"correct", false}, {"wrong", wrong}, {"step", p.progress.step}};
  const bool written = store_.put_answer(p.id, kind, Json{{"comprehension", answers}}.dump(), {}, progress_of(next));
  publish(as_stored(p, next, written));
  return {{"correct", true}, {"wrong", wrong}, {"step", to_string(next.step)}, {"mission", next.mission}};
}

// ---- missions ---------------------------------------------------------------------------------------------

Json Service::start_mission(const std::string& token, int mission, const MissionStartInput& in) {
  Held h = hold(token);
  const auto& p = h.p;
  if (mission < 1 || mission > study_.missions()) {
    throw ServiceError(Problem::not_found, "mission " + std::to_string(mission) + ": outside [1, " + std::to_string(study_.missions()) + "]");
  }
  for (const auto& m : h.missions) {
    if (m.position == mission) {
      return {{"mission", mission}, {"sites", study_.sites}, {"preference_health", m.preference_health},
              {"initial_trust", m.initial_trust}, {"step", p.progress.step}, {"repeated", true}};
    }
  }
  const Position next = next_of(h, Answer::start_mission, mission);
  const Strategy strategy = strategy_of(p, mission);
  // Build the agent first: its construction validates the values (θ fit to the initial report).
  auto live = std::make_unique<Live>();
  live->mission = mission;
  SessionConfig config = mission_config(strategy, in.preference_health);
  config.prior_threats = layouts_[static_cast<std::size_t>(mission - 1)].prior_threat;
  live->session = std::make_unique<Session>(std::move(config), in.initial_trust);
  store::MissionRecord record{p.id, mission, std::string(to_string(strategy)), study_.layout_seeds[mission - 1],
                              in.preference_health, in.initial_trust, ""};
  const std::vector<store::QuestionnaireItem> items{
      {p.id, mission, "preference", "health", number_text(in.preference_health)}};
  const bool written = store_.start_mission(record, items, progress_of(next));
  h.slot->live = std::move(live);
  publish(as_stored(p, next, written));
  return {{"mission", mission}, {"sites", study_.sites}, {"preference_health", in.preference_health},
          {"initial_trust", in.initial_trust}, {"step", to_string(next.step)}, {"site", next.site}};
}

Json Service::prompt_json(const store::ParticipantRecord& p, int mission, int site, const Prompt& prompt,
                          const std::vector<store::TrialRecord>& trials) const {
  (void)p;
  double health = study_.costs.start_health, time = 0.0;
  const int h = scenario_->objective_index("health"), t = scenario_->objective_index("time");
  for (const auto& tr : trials) {
    if (tr.mission != mission || tr.site >= site) continue;
    health -= scenario_->objectives()[h].world_cost[tr.threat][tr.action];
    time += scenario_->objectives()[t].world_cost[tr.threat][tr.action];
  }
  return {{"mission", mission},
          {"site", site},
          {"sites", study_.sites},
          {"after_scan", prompt.after_scan},
          {"recommendation", prompt.recommendation},
          {"search_time_s", {{"alone", study_.costs.search_time_s},
                             {"armored", study_.costs.search_time_s + study_.costs.deploy_time_s}}},
          {"health", health},
          {"time_s", time},
          {"map", route_map(study_.sites, site)}};
}

Json Service::outcome_json(const store::TrialRecord& trial, const std::vector<store::TrialRecord>& trials) const {
  double health = study_.costs.start_health, time = 0.0;
  const int h = scenario_->objective_index("health"), t = scenario_->objective_index("time");
  for (const auto& tr : trials) {
    if (tr.mission != trial.mission || tr.site > trial.site) continue;
    health -= scenario_->objectives()[h].world_cost[tr.threat][tr.action];
    time += scenario_->objectives()[t].world_cost[tr.threat][tr.action];
  }
  return {{"threat", trial.threat},
          {"health", health},
          {"time_s", time},
          {"health_lost", scenario_->objectives()[h].world_cost[trial.threat][trial.action]},
          {"time_taken_s", scenario_->objectives()[t].world_cost[trial.threat][trial.action]}};
}

Json Service::site(const std::string& token, int mission, int site) {
  Held h = hold(token);
  const auto& p = h.p;
  const Position& pr = h.at;
  if (!((pr.step == Step::site || pr.step == Step::trust) && pr.mission == mission && pr.site == site)) {
    out_of_order(p, "site " + std::to_string(site) + " of mission " + std::to_string(mission));
  }
  Live& live = live_mission(h, mission);
  const double scan = layouts_[mission - 1].after_scan[site - 1];
  return prompt_json(p, mission, site, live.session->prompt(scan), h.trials);
}

Json Service::choice(const std::string& token, int mission, int site, const ChoiceInput& in) {
  Held h = hold(token);
  const auto& p = h.p;
  for (const auto& t : h.trials) {
    if (t.mission == mission && t.site == site) {
      Json out = outcome_json(t, h.trials);
      out["action"] = t.action;
      out["repeated"] = true;
      return out;
    }
  }
  const Position next = next_of(h, Answer::choice, mission, site);
  Live& live = live_mission(h, mission);
  const MissionLayout& layout = layouts_[mission - 1];
  const Prompt& prompt = live.session->prompt(layout.after_scan[site - 1]);
  store::TrialRecord trial{p.id, mission, site, prompt.after_scan, prompt.recommendation, in.action,
                           layout.threat[site - 1], in.decision_ms, std::nullopt, ""};
  const bool written = store_.put_choice(trial, progress_of(next));
  h.trials.push_back(trial);
  publish(as_stored(p, next, written));
  Json out = outcome_json(trial, h.trials);
  out["action"] = in.action;
  out["step"] = to_string(next.step);
  return out;
}

Json Service::trust(const std::string& token, int mission, int site, double trust_report) {
  Held h = hold(token);
  const auto& p = h.p;
  const auto& trials = h.trials;
  const auto it = std::find_if(trials.begin(), trials.end(), [&](const auto& t) { return t.mission == mission && t.site == site; });
  const bool last = site == study_.sites;
  const Answer answer = last ? Answer::last_trust_report : Answer::trust_report;
  const std::string_view after = to_string(transition(answer).to);
  if (it != trials.end() && it->trust_report) {
    return {{"next", after}, {"trust_report", *it->trust_report}, {"step", p.progress.step}, {"repeated", true}};
  }
  if (it == trials.end()) out_of_order(p, answer_text(answer, mission, site));
  const Position next = next_of(h, answer, mission, site);
  Live& live = live_mission(h, mission);
  live.session->prompt(it->after_scan);
  const SiteRecord record = live.session->submit({it->action, it->threat, trust_report});
  std::optional<std::string> measures;
  if (last) {
    auto records = live.records;
    records.push_back(record);
    study::MissionRow row;
    row.preference_health = h.missions[static_cast<std::size_t>(mission - 1)].preference_health;
    study::fill_measures(row, *scenario_, records);
    measures = measures_json(row).dump();
  }
  const Json rec = record_json(*scenario_, record);
  bool written = false;
  try {
    written = store_.put_trust_report(p.id, mission, site, trust_report, rec.dump(), measures, progress_of(next));
  } catch (...) {
    h.slot->live.reset();  // the agent moved on but the store did not: rebuild from the store next time
    throw;
  }
  live.records.push_back(record);
  publish(as_stored(p, next, written), {{"mission", mission}, {"site", site}, {"strategy", std::string(to_string(strategy_of(p, mission)))},
                 {"trust_report", trust_report}, {"trust_estimate", record.trust_estimate}});
  return {{"next", after}, {"trust_report", trust_report}, {"step", to_string(next.step)}};
}

Json Service::questionnaire(const std::string& token, int mission, const QuestionnaireInput& in) {
  Held h = hold(token);
  const auto& p = h.p;
  const bool last = mission == study_.missions();
  const Answer answer = last ? Answer::last_questionnaire : Answer::questionnaire;
  const std::string kind = answer_kind(answer, mission);
  if (store_.answer(p.id, kind)) {
    return {{"next", to_string(transition(answer).to)}, {"step", p.progress.step}, {"repeated", true}};
  }
  const Position next = next_of(h, answer, mission);
  std::vector<store::QuestionnaireItem> items;
  std::vector<double> muir, reliance, tlx;
  for (std::size_t i = 0; i < in.muir.size(); ++i) {
    items.push_back({p.id, mission, "muir", "muir_" + std::to_string(i + 1), number_text(in.muir[i])});
    muir.push_back(in.muir[i]);
  }
  for (std::size_t i = 0; i < in.reliance.size(); ++i) {
    items.push_back({p.id, mission, "reliance", "reliance_" + std::to_string(i + 1), std::to_string(in.reliance[i])});
    reliance.push_back(in.reliance[i]);
  }
  for (const auto& d : tlx_dimensions()) {
    const double v = in.tlx.at(d);
    items.push_back({p.id, mission, "tlx", d, number_text(v)});
    tlx.push_back(d == "performance" ? 100.0 - v : v);
  }
  Json measures = parse_or_empty(h.missions[static_cast<std::size_t>(mission - 1)].measures);
  measures["muir_trust"] = mean(muir);
  measures["reliance_intentions"] = mean(reliance);
  measures["workload"] = mean(tlx);
  const bool written = store_.put_questionnaire(p.id, kind, mission, items, measures.dump(), progress_of(next));
  h.slot->live.reset();
  publish(as_stored(p, next, written));
  return {{"next", to_string(next.step)}, {"step", to_string(next.step)}};
}

Json Service::complete(const std::string& token) {
  Held h = hold(token);
  const auto& p = h.p;
  const auto& url = study_.testbed.completion_url;
  const Json redirect = url.empty() ? Json(nullptr) : Json(url);
  const std::string kind = answer_kind(Answer::complete);
  const std::string_view after = to_string(transition(Answer::complete).to);
  if (store_.answer(p.id, kind)) return {{"redirect_url", redirect}, {"step", after}, {"repeated", true}};
  const Position next = next_of(h, Answer::complete);
  const bool written = store_.put_answer(p.id, kind, "{}", {}, progress_of(next));
  publish(as_stored(p, next, written));
  return {{"redirect_url", redirect}, {"step", to_string(next.step)}};
}

// ---- admin ------------------------------------------------------------------------------------------------

void Service::require_admin(const std::string& token) const {
  if (token.empty()) throw ServiceError(Problem::unauthorized, "Authorization: the admin token (Bearer or ?token=) is required");
  if (!tokens_equal(token, admin_token_)) throw ServiceError(Problem::unauthorized, "Authorization: not the admin token");
}

std::map<std::string, double> Service::answer_gaps() {
  std::map<std::string, double> out;
  const auto times = store_.trial_times(study_.name);
  for (std::size_t i = 0; i < times.size();) {
    std::size_t j = i;
    while (j < times.size() && times[j].participant == times[i].participant) ++j;
    const std::vector<store::TrialTimes> one(times.begin() + static_cast<std::ptrdiff_t>(i), times.begin() + static_cast<std::ptrdiff_t>(j));
    if (const auto gap = median_answer_gap_ms(one)) out[times[i].participant] = *gap;
    i = j;
  }
  return out;
}

Json Service::admin_participants(const std::string& token) {
  require_admin(token);
  const auto gaps = answer_gaps();
  const int threshold = study_.testbed.fast_answer_ms;
  Json list = Json::array();
  for (const auto& p : store_.participants(study_.name)) {
    Json j = participant_summary(p);
    const auto gap = gaps.find(p.id);
    j["median_answer_gap_ms"] = gap == gaps.end() ? Json(nullptr) : Json(gap->second);
    j["flag_fast"] = gap != gaps.end() && gap->second < threshold;
    list.push_back(std::move(j));
  }
  return {{"study", study_.name}, {"sites", study_.sites}, {"fast_answer_ms", threshold}, {"participants", list},
          {"steps", steps_json()}};
}

Json Service::admin_trust(const std::string& token, const std::string& participant) {
  require_admin(token);
  const auto p = store_.participant(participant);
  if (!p || p->study != study_.name) throw ServiceError(Problem::not_found, "participant '" + participant + "': unknown");
  const auto trials = store_.trials(p->id);
  Json missions = Json::array();
  for (const auto& m : store_.missions(p->id)) {
    Json sites = Json::array();
    for (const auto& t : trials) {
      if (t.mission != m.position || !t.trust_report) continue;
      const Json rec = parse_or_empty(t.record);
      sites.push_back({{"site", t.site}, {"trust_report", *t.trust_report}, {"trust_estimate", rec.value("trust_estimate", 0.0)},
                       {"health_weight_estimate", rec.value("health_weight_estimate", 0.0)}});
    }
    missions.push_back({{"mission", m.position}, {"strategy", m.strategy}, {"initial_trust", m.initial_trust}, {"sites", sites}});
  }
  return {{"participant", p->id}, {"missions", missions}};
}

Json Service::admin_exclude(const std::string& token, const std::string& participant, bool excluded) {
  require_admin(token);
  const auto p = store_.participant(participant);
  if (!p || p->study != study_.name) throw ServiceError(Problem::not_found, "participant '" + participant + "': unknown");
  store_.set_excluded(p->id, excluded);
  const auto now = store_.participant(p->id);
  publish(*now);
  return participant_summary(*now);
}

// participants.csv of data.md ("files added by the study instrument"), with the columns the server measures
// so far; every participant of the group, excluded ones too (excluded = 1).
std::string Service::participants_csv(bool pilot) {
  std::string out = "study,participant,source,recruitment_platform,pilot,excluded,started_at,completed_at,flag_fast\n";
  const auto gaps = answer_gaps();
  const auto completed = store_.answer_times(study_.name, answer_kind(Answer::complete));
  for (const auto& p : store_.participants(study_.name)) {
    if (p.pilot != pilot) continue;
    std::map<std::string, std::string> recruitment;
    const Json ids = parse_or_empty(p.recruitment);
    for (const auto& [k, v] : ids.items()) {
      if (v.is_string()) recruitment[k] = v.get<std::string>();
    }
    const auto gap = gaps.find(p.id);
    const auto done = completed.find(p.id);
    const bool fast = gap != gaps.end() && gap->second < study_.testbed.fast_answer_ms;
    study::append_field(out, study_.name), out += ',';
    study::append_field(out, p.id), out += ",human,";
    study::append_field(out, recruitment_platform(recruitment)), out += ',';
    out += p.pilot ? "1," : "0,";
    out += p.excluded ? "1," : "0,";
    study::append_field(out, p.created_at), out += ',';
    if (done != completed.end()) study::append_field(out, done->second);
    out += fast ? ",1\n" : ",0\n";
  }
  return out;
}

std::string Service::export_locked(const std::string& file, bool pilot) {
  if (file == "participants.csv") return participants_csv(pilot);
  std::string out;
  if (file == "missions.csv") out = study::missions_header();
  else if (file == "trials.csv") out = study::trials_header();
  else if (file == "questionnaires.csv") out = "study,participant,mission,strategy,instrument,item,response\n";
  else throw ServiceError(Problem::not_found, "export '" + file + "': not one of missions.csv, trials.csv, questionnaires.csv, participants.csv");
  for (const auto& p : store_.participants(study_.name)) {
    if (p.excluded || p.pilot != pilot) continue;
    const auto missions = store_.missions(p.id);
    const auto strategy = [&](int mission) -> std::string {
      for (const auto& m : missions) {
        if (m.position == mission) return m.strategy;
      }
      return "";
    };
    if (file == "missions.csv") {
      for (const auto& m : missions) {
        if (m.measures.empty()) continue;  // the mission's last site is not reported yet
        const Json j = Json::parse(m.measures);
        study::MissionRow row;
        row.study = study_.name, row.participant = p.id, row.source = "human", row.mission = m.position;
        row.strategy = m.strategy;
        row.prior = m.strategy == "aligned" ? "stated-preference" : prior_name_;
        row.layout_seed = m.layout_seed;
        row.sites = j.at("sites").get<int>();
        row.preference_health = m.preference_health, row.initial_trust = m.initial_trust;
        row.average_trust = j.at("average_trust"), row.end_trust = j.at("end_trust");
        row.agreements = j.at("agreements"), row.end_health = j.at("end_health");
        row.time_used_s = j.at("time_used_s"), row.performance = j.at("performance");
        if (j.contains("muir_trust")) row.muir_trust = j.at("muir_trust").get<double>();
        if (j.contains("reliance_intentions")) row.reliance_intentions = j.at("reliance_intentions").get<double>();
        if (j.contains("workload")) row.workload = j.at("workload").get<double>();
        row.estimated_health_weight = j.at("estimated_health_weight");
        study::append_csv(out, row);
      }
    } else if (file == "trials.csv") {
      for (const auto& t : store_.trials(p.id)) {
        if (!t.trust_report) continue;
        const Json j = Json::parse(t.record);
        study::TrialRow row;
        row.study = study_.name, row.participant = p.id, row.source = "human", row.mission = t.mission;
        row.strategy = strategy(t.mission), row.site = t.site;
        row.prior_threat = j.at("prior_threat"), row.after_scan = t.after_scan, row.threat = t.threat;
        row.recommendation = t.recommendation, row.action = t.action, row.agreed = j.at("agreed");
        row.success = j.at("success"), row.trust_report = *t.trust_report;
        row.trust_estimate = j.at("trust_estimate"), row.health_weight_estimate = j.at("health_weight_estimate");
        row.alpha0 = j.at("alpha0"), row.beta0 = j.at("beta0"), row.v_s = j.at("v_s"), row.v_f = j.at("v_f");
        row.health = j.at("health"), row.time_s = j.at("time_s"), row.decision_ms = t.decision_ms;
        row.trust_fit_converged = j.at("trust_fit_converged");
        study::append_csv(out, row);
      }
    } else {
      for (const auto& q : store_.questionnaire_items(p.id)) {
        study::append_field(out, study_.name), out += ',';
        study::append_field(out, p.id), out += ',';
        if (q.mission > 0) out += std::to_string(q.mission);
        out += ',';
        study::append_field(out, q.mission > 0 ? strategy(q.mission) : ""), out += ',';
        study::append_field(out, q.instrument), out += ',';
        study::append_field(out, q.item), out += ',';
        study::append_field(out, q.response), out += '\n';
      }
    }
  }
  return out;
}

std::string Service::admin_export(const std::string& token, const std::string& file, bool pilot) {
  require_admin(token);
  return export_locked(file, pilot);
}

std::string Service::admin_report(const std::string& token, bool pilot) {
  require_admin(token);
  if (!options_.report) throw ServiceError(Problem::unavailable, "report: not available in this server");
  const std::string missions = export_locked("missions.csv", pilot), trials = export_locked("trials.csv", pilot),
                    questionnaires = export_locked("questionnaires.csv", pilot);
  try {
    report::Tables tables = report::tables_from_csv(missions, trials, questionnaires);
    tables.source = "study " + study_.name + (pilot ? ", pilot participants" : "") + ", exported by tava serve";
    return options_.report(tables);
  } catch (const InvalidInput& e) {
    throw ServiceError(Problem::unavailable, std::string("report: the data collected so far do not allow it (") + e.what() + ")");
  }
}

// ---- agent API --------------------------------------------------------------------------------------------

// ---- agent keys and pilot links ---------------------------------------------------------------------------

Json Service::credential_json(const store::CredentialRecord& c) const {
  Json j = {{"id", c.id}, {"label", c.label}, {"origin", c.origin}, {"created", c.created_at},
            {"revoked", c.revoked_at ? Json(*c.revoked_at) : Json(nullptr)}};
  if (c.kind == "agent_key") {
    j["agents"] = c.uses;
    j["max_agents"] = c.max_agents.value_or(options_.agent_max_agents);
    j["max_sites"] = c.max_sites.value_or(study_.sites);
  } else {
    j["participants"] = c.uses;
  }
  return j;
}

// The stored credential of a secret: every credential of the kind is compared (constant time, on the SHA-256),
// so no database query takes the secret or its hash.
std::optional<store::CredentialRecord> Service::find_credential(const std::string& kind, const std::string& secret) {
  const std::string hash = sha256_hex(secret);
  std::optional<store::CredentialRecord> found;
  for (auto& c : store_.credentials(study_.name, kind)) {
    if (tokens_equal(c.hash, hash)) found = std::move(c);
  }
  return found;
}

Json Service::create_credential(const std::string& kind, const CredentialInput& in, std::string& secret) {
  store::CredentialRecord c;
  const bool agent = kind == "agent_key";
  secret = agent ? "ak_" + random_token() : random_token();
  c.id = (agent ? "k-" : "l-") + random_token().substr(0, 12);
  c.kind = kind, c.study = study_.name, c.hash = sha256_hex(secret), c.origin = "admin", c.label = in.label;
  if (agent) {
    c.max_agents = in.max_agents.value_or(options_.agent_max_agents);
    c.max_sites = in.max_sites;
  }
  return credential_json(store_.put_credential(c));
}

Json Service::admin_agent_keys(const std::string& token) {
  require_admin(token);
  Json keys = Json::array();
  for (const auto& c : store_.credentials(study_.name, "agent_key")) {
    Json j = credential_json(c);
    if (c.origin == "command_line" &&
        std::find(command_line_key_hashes_.begin(), command_line_key_hashes_.end(), c.hash) == command_line_key_hashes_.end()) {
      j["active"] = false;  // given to another start of tava serve, not to this one
    } else {
      j["active"] = !c.revoked_at;
    }
    keys.push_back(std::move(j));
  }
  return {{"study", study_.name}, {"keys", keys}};
}

Json Service::admin_create_agent_key(const std::string& token, const CredentialInput& in) {
  require_admin(token);
  std::string key;
  Json j = create_credential("agent_key", in, key);
  j["key"] = key;
  j["active"] = true;
  return j;
}

Json Service::admin_revoke_agent_key(const std::string& token, const std::string& id) {
  require_admin(token);
  Json j = revoke_credential("agent_key", id, "agent key");
  j["active"] = false;
  return j;
}

// Revokes the study's credential `id` of `kind`; the credential as stored afterwards. 404 when there is none.
Json Service::revoke_credential(const std::string& kind, const std::string& id, const std::string& what) {
  const auto find = [&]() -> std::optional<store::CredentialRecord> {
    for (auto& c : store_.credentials(study_.name, kind)) {
      if (c.id == id) return std::move(c);
    }
    return std::nullopt;
  };
  if (!find() || !store_.revoke_credential(study_.name, id)) throw ServiceError(Problem::not_found, what + " '" + id + "': unknown");
  return credential_json(*find());
}

Json Service::admin_pilot_links(const std::string& token) {
  require_admin(token);
  Json links = Json::array();
  for (const auto& c : store_.credentials(study_.name, "pilot_link")) links.push_back(credential_json(c));
  return {{"study", study_.name}, {"links", links}};
}

Json Service::admin_create_pilot_link(const std::string& token, const CredentialInput& in) {
  require_admin(token);
  std::string code;
  Json j = create_credential("pilot_link", in, code);
  j["code"] = code;
  j["link"] = "/s/" + study_.name + "?pilot=" + code;
  return j;
}

Json Service::admin_revoke_pilot_link(const std::string& token, const std::string& id) {
  require_admin(token);
  return revoke_credential("pilot_link", id, "pilot link");
}

std::string Service::pilot_link_of(const std::string& code) {
  const auto c = find_credential("pilot_link", code);
  if (!c) {
    throw ServiceError(Problem::forbidden, "pilot: not a pilot link of this study; ask the researcher for the link the admin page made");
  }
  if (c->revoked_at) throw ServiceError(Problem::forbidden, "pilot: this pilot link was revoked; ask the researcher for a new one");
  return c->id;
}

// ---- agent API --------------------------------------------------------------------------------------------

AgentKey Service::authorize_agent_key(const std::string& key) {
  if (key.empty()) {
    throw ServiceError(Problem::unauthorized,
                       "Authorization: an agent key (Bearer) is required to create agents; the researcher makes one "
                       "on the admin page or with tava serve --agent-key");
  }
  const auto c = find_credential("agent_key", key);
  const bool configured =
      c && (c->origin != "command_line" ||
            std::find(command_line_key_hashes_.begin(), command_line_key_hashes_.end(), c->hash) != command_line_key_hashes_.end());
  if (!configured) throw ServiceError(Problem::unauthorized, "Authorization: not an agent key of this study");
  if (c->revoked_at) throw ServiceError(Problem::unauthorized, "Authorization: this agent key was revoked (" + *c->revoked_at + ")");
  return {c->id, c->label, c->max_agents.value_or(options_.agent_max_agents), c->max_sites.value_or(study_.sites)};
}

Json Service::create_agent(const AgentKey& key, const AgentCreateInput& in) {
  if (in.study != study_.name) throw ServiceError(Problem::not_found, "study '" + in.study + "': not served here (this server runs '" + study_.name + "')");
  const auto strategy = strategy_from_string(in.strategy);
  if (!strategy) throw InvalidInput("strategy: '" + in.strategy + "' is not one of non-learner, non-adaptive-learner, adaptive-learner, aligned");
  const int sites = in.prior_threats ? static_cast<int>(in.prior_threats->size()) : in.sites.value_or(study_.sites);
  if (in.sites && in.prior_threats && *in.sites != sites) {
    throw InvalidInput("sites: " + std::to_string(*in.sites) + " differs from the " + std::to_string(sites) + " prior_threats");
  }
  if (sites > key.max_sites) {
    throw InvalidInput((in.prior_threats ? "prior_threats: " + std::to_string(sites) + " sites are"
                                         : "sites: " + std::to_string(sites) + " is") +
                       " above the cap of agent key '" + key.label + "' (" + key.id + "): 1 to " +
                       std::to_string(key.max_sites) + " sites per agent");
  }
  Json config = {{"sites", sites},
                 {"prior_threats", in.prior_threats.value_or(std::vector<double>(static_cast<std::size_t>(sites), study_.layout.prior_threat))}};
  if (in.robot_health_weight) config["robot_health_weight"] = *in.robot_health_weight;
  if (*strategy == Strategy::aligned && !in.robot_health_weight) {
    throw InvalidInput("robot_health_weight: required for the aligned strategy (the health weight in [0, 1] to align with)");
  }
  store::AgentRecord record{"a-" + random_token().substr(0, 16), random_token(), study_.name, in.participant,
                            std::string(to_string(*strategy)), in.initial_trust, config.dump(), key.id};
  auto live = std::make_unique<LiveAgent>();
  {
    // Validates everything (and fits θ) before anything is stored.
    SessionConfig sc = mission_config(*strategy, in.robot_health_weight.value_or(0.5));
    if (in.robot_health_weight) sc.robot_weights = Weights{*in.robot_health_weight, 1.0 - *in.robot_health_weight};
    sc.prior_threats = config["prior_threats"].get<std::vector<double>>();
    live->session = std::make_unique<Session>(std::move(sc), in.initial_trust);
  }
  switch (store_.create_agent(record, key.max_agents)) {
    case store::AgentCreation::created: break;
    case store::AgentCreation::revoked:
      throw ServiceError(Problem::unauthorized, "Authorization: this agent key was revoked");
    case store::AgentCreation::at_cap:
      throw ServiceError(Problem::limit_reached, "agent key '" + key.label + "' (" + key.id + "): has made its " +
                                                     std::to_string(key.max_agents) +
                                                     " agents (its max_agents); ask the researcher for another key");
  }
  {
    const auto held = slot("agent:" + record.id);
    std::lock_guard lock(held->mutex);
    held->agent = std::move(live);
  }
  return {{"agent_id", record.id}, {"token", record.token}, {"sites", sites}, {"strategy", record.strategy},
          {"study", study_.name}};
}

// As hold() for participants: the agent's calls run one at a time, its sites read after the lock is taken.
Service::HeldAgent Service::hold_agent(const std::string& agent, const std::string& token) {
  if (token.empty()) throw ServiceError(Problem::unauthorized, "Authorization: the agent's token (Bearer) is required");
  auto a = store_.agent(agent);
  if (!a) throw ServiceError(Problem::not_found, "agent '" + agent + "': unknown");
  if (!tokens_equal(a->token, token)) throw ServiceError(Problem::forbidden, "Authorization: the token is not this agent's");
  HeldAgent h;
  h.slot = slot("agent:" + a->id);
  h.lock = std::unique_lock(h.slot->mutex);
  h.a = std::move(*a);
  h.sites = store_.agent_sites(h.a.id);
  return h;
}

Service::LiveAgent& Service::live_agent(HeldAgent& h) {
  auto& slot = h.slot->agent;
  const auto& a = h.a;
  const auto& sites = h.sites;  // as above: another process may have stored outcomes since
  const auto outcomes = static_cast<std::size_t>(
      std::count_if(sites.begin(), sites.end(), [](const auto& site) { return !site.record.empty(); }));
  if (slot && slot->records.size() == outcomes) return *slot;
  const Json config = Json::parse(a.config);
  const Strategy strategy = *strategy_from_string(a.strategy);
  SessionConfig sc = mission_config(strategy, config.value("robot_health_weight", 0.5));
  if (config.contains("robot_health_weight")) {
    const double w = config["robot_health_weight"];
    sc.robot_weights = Weights{w, 1.0 - w};
  }
  sc.prior_threats = config["prior_threats"].get<std::vector<double>>();
  auto live = std::make_unique<LiveAgent>();
  live->session = std::make_unique<Session>(std::move(sc), a.initial_trust);
  for (const auto& site : sites) {
    live->session->prompt(site.after_scan);
    if (!site.record.empty()) live->records.push_back(live->session->submit({*site.action, *site.threat, *site.trust_report}));
  }
  slot = std::move(live);
  return *slot;
}

namespace {
Json agent_prompt_json(const Prompt& p, int sites) {
  return {{"site", p.site + 1}, {"sites", sites}, {"after_scan", p.after_scan}, {"recommendation", p.recommendation},
          {"q", p.q}, {"trust_estimate", p.trust_estimate}};
}
}  // namespace

Json Service::recommend(const std::string& agent, const std::string& token, const RecommendInput& in) {
  HeldAgent h = hold_agent(agent, token);
  const auto& a = h.a;
  LiveAgent& live = live_agent(h);
  Session& s = *live.session;
  const int current = s.site() + 1;
  if (in.site < current) {
    for (const auto& stored : h.sites) {
      if (stored.site != in.site) continue;
      if (stored.after_scan != in.after_scan) {
        throw ServiceError(Problem::out_of_order, "site " + std::to_string(in.site) + ": already recommended for after_scan " +
                                                      format_value(stored.after_scan) + "; the site is complete");
      }
      Json out = Json::parse(stored.record).at("prompt");
      out["repeated"] = true;
      return out;
    }
  }
  if (s.finished() || in.site != current) {
    throw ServiceError(Problem::out_of_order, "site " + std::to_string(in.site) + ": the agent's current site is " +
                                                  (s.finished() ? std::string("none (all ") + std::to_string(s.sites()) + " done)" : std::to_string(current)));
  }
  if (s.phase() == Session::Phase::awaiting_response) {
    for (const auto& stored : h.sites) {
      if (stored.site == in.site && stored.after_scan != in.after_scan) {
        throw ServiceError(Problem::out_of_order, "site " + std::to_string(in.site) + ": already recommended for after_scan " +
                                                      format_value(stored.after_scan) + "; report its outcome first");
      }
    }
  }
  const Prompt& p = s.prompt(in.after_scan);
  store_.put_agent_scan(a.id, in.site, in.after_scan);
  return agent_prompt_json(p, s.sites());
}

Json Service::outcome(const std::string& agent, const std::string& token, const OutcomeInput& in) {
  HeldAgent h = hold_agent(agent, token);
  const auto& a = h.a;
  LiveAgent& live = live_agent(h);
  Session& s = *live.session;
  for (const auto& stored : h.sites) {
    if (stored.site == in.site && !stored.record.empty()) {
      Json out = Json::parse(stored.record);
      out.erase("prompt");
      out["repeated"] = true;
      return out;
    }
  }
  if (s.finished() || in.site != s.site() + 1 || s.phase() != Session::Phase::awaiting_response) {
    throw ServiceError(Problem::out_of_order, "outcome of site " + std::to_string(in.site) + ": call recommend for site " +
                                                  std::to_string(s.site() + 1) + " first");
  }
  double scan = 0.0;
  for (const auto& stored : h.sites) {
    if (stored.site == in.site) scan = stored.after_scan;
  }
  const Json prompt = agent_prompt_json(s.prompt(scan), s.sites());
  const SiteRecord record = s.submit({in.action, in.threat, in.trust_report});
  Json out = record_json(*live.session->config().scenario, record);
  out["site"] = in.site;
  out["after_scan"] = record.after_scan;
  out["recommendation"] = record.recommendation;
  out["action"] = record.action;
  out["threat"] = record.threat;
  out["trust_report"] = record.trust_report;
  out["finished"] = s.finished();
  Json stored = out;
  stored["prompt"] = prompt;
  try {
    store_.put_agent_outcome(a.id, in.site, in.action, in.threat, in.trust_report, stored.dump());
  } catch (...) {
    h.slot->agent.reset();  // rebuild from the store next time
    throw;
  }
  live.records.push_back(record);
  return out;
}

Json Service::agent_state(const std::string& agent, const std::string& token) {
  HeldAgent h = hold_agent(agent, token);
  const auto& a = h.a;
  LiveAgent& live = live_agent(h);
  Json records = Json::array();
  for (const auto& stored : h.sites) {
    if (!stored.record.empty()) records.push_back(Json::parse(stored.record));
  }
  return {{"agent_id", a.id}, {"study", a.study}, {"participant", a.participant}, {"strategy", a.strategy},
          {"initial_trust", a.initial_trust}, {"sites", live.session->sites()},
          {"site", live.session->finished() ? Json(nullptr) : Json(live.session->site() + 1)},
          {"finished", live.session->finished()}, {"records", records}};
}

}  // namespace tava::server
