#include "tava/server/service.hpp"

#include <algorithm>
#include <chrono>

#include "tava/server/protect.hpp"
#include "tava/study/json_input.hpp"
#include "tava/study/versions.hpp"

namespace tava::server {

int least_filled_row(const std::vector<int>& counts) {
  return static_cast<int>(std::min_element(counts.begin(), counts.end()) - counts.begin());
}

std::int64_t ServiceOptions::now_ms() const {
  if (clock_ms) return clock_ms();
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void ServiceOptions::validate() const {
  // At least 128 bits when it is random hex (openssl rand -hex 16): 32 characters.
  if (!admin_token.empty() && (admin_token.size() < 32 || admin_token.size() > 200)) {
    throw InvalidInput("--admin-token: has " + std::to_string(admin_token.size()) +
                       " characters, needs 32 to 200 (at least 128 bits, e.g. openssl rand -hex 16)");
  }
  for (unsigned char c : admin_token) {
    if (c <= 0x20 || c >= 0x7f) throw InvalidInput("--admin-token: must be printable ASCII without spaces");
  }
  if (enroll_per_minute < 0 || enroll_per_minute > 1e6) {
    throw InvalidInput("enrolment rate: " + format_value(enroll_per_minute) +
                       " per minute is outside [0, 1000000] (0: no limit)");
  }
  if (enroll_burst < 1 || enroll_burst > 1000000) {
    throw InvalidInput("enrolment burst: " + std::to_string(enroll_burst) + " is outside [1, 1000000]");
  }
  if (agent_max_agents < 1 || agent_max_agents > 1000000) {
    throw InvalidInput("agent key cap: " + std::to_string(agent_max_agents) + " agents is outside [1, 1000000]");
  }
  if (agent_max_sites && (*agent_max_sites < 1 || *agent_max_sites > 10000)) {
    throw InvalidInput("agent key cap: " + std::to_string(*agent_max_sites) + " sites per agent is outside [1, 10000]");
  }
  for (std::size_t i = 0; i < agent_keys.size(); ++i) {
    const std::string& key = agent_keys[i];
    if (key.size() < 16 || key.size() > 200) {
      throw InvalidInput("agent key " + std::to_string(i + 1) + ": has " + std::to_string(key.size()) +
                         " characters, needs 16 to 200 (e.g. 32 random hex digits: openssl rand -hex 16)");
    }
    for (unsigned char c : key) {
      if (c <= 0x20 || c >= 0x7f)
        throw InvalidInput("agent key " + std::to_string(i + 1) + ": must be printable ASCII without spaces");
    }
  }
}

std::string_view to_string(Lifecycle state) {
  return kLifecycleNames[static_cast<std::size_t>(state)];
}

Lifecycle lifecycle_from_string(const std::string& field, const std::string& name) {
  std::string names;
  for (std::size_t i = 0; i < std::size(kLifecycleNames); ++i) {
    if (kLifecycleNames[i] == name) return static_cast<Lifecycle>(i);
    names += (i ? ", " : "") + std::string(kLifecycleNames[i]);
  }
  throw InvalidInput(field + ": '" + study::brief(name) + "' is not a study state (" + names + ")");
}

namespace {

ServiceOptions validated(ServiceOptions options) {
  options.validate();
  return options;
}

// The study registered in the store: the stored definition leaves out the operational keys (max_participants,
// fast_answer_ms, …): they change no participant's agent, so a running study may change them, and databases made
// before they existed match. A definition that differs from the newest stored one in its participant-facing
// texts only is the next version; one whose design differs is refused, naming the keys.
store::StoredStudy registered(store::TrialStore& store, const study::Study& study, Origin origin) {
  const std::string definition = study::to_toml(study, false);
  const auto versions = store.study_versions(study.name);
  if (!versions.empty() && versions.back().definition != definition) {
    const study::Study stored =
        study::parse_study(versions.back().definition, "the stored definition of study '" + study.name + "'");
    const auto differences = study::study_differences(stored, study);
    if (!differences.design.empty()) {
      std::string keys;
      for (const auto& k : differences.design) keys += (keys.empty() ? "" : ", ") + k;
      throw InvalidInput("study '" + study.name + "': its design differs from the one the database holds (version " +
                         std::to_string(versions.back().version) + ") in " + keys +
                         "; only participant-facing texts (consent, instructions, debrief, questionnaire wording) "
                         "may change: give the changed study a new name, or use another --db");
    }
  }
  return store.register_study(study.name, definition, origin == Origin::admin ? "admin" : "command_line",
                              origin == Origin::admin ? "draft" : "live");
}

}  // namespace

Service::Service(study::Study study, store::TrialStore& store, ServiceOptions options, Origin origin)
    : options_(validated(std::move(options))),
      experiment_(std::move(study)),
      store_(store),
      stored_(registered(store, experiment_.study(), origin)),
      credentials_(store_, experiment_.study().name, experiment_.study().sites, options_),
      participants_(experiment_, store_, options_, events_, credentials_, stored_.version),
      admin_(experiment_, store_, options_, events_, credentials_,
             options_.admin_token.empty() ? random_token() : options_.admin_token),
      agents_(experiment_, store_),
      state_(lifecycle_from_string("the stored state", stored_.state)),
      state_read_(std::chrono::steady_clock::now()) {}

Service::~Service() {
  events_.close();
}

Lifecycle Service::state() {
  std::lock_guard lock(state_mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (now - state_read_ >= std::chrono::seconds(1)) {
    for (const auto& s : store_.studies()) {
      if (s.id == study_id()) state_ = lifecycle_from_string("the stored state", s.state);
    }
    state_read_ = now;
  }
  return state_;
}

void Service::set_state(Lifecycle state) {
  std::lock_guard lock(state_mutex_);
  store_.set_study_state(study_id(), std::string(to_string(state)));
  state_ = state;
  state_read_ = std::chrono::steady_clock::now();
}

EnrollResult Service::enroll(const std::string& study, const EnrollInput& input) {
  const std::string name = "study '" + study_id() + "'";
  switch (state()) {
    case Lifecycle::draft:
      throw ServiceError(ErrorCode::study_not_open, name + ": is a draft, not open to participants yet");
    case Lifecycle::pilot:
      if (!input.pilot_code)
        throw ServiceError(ErrorCode::study_not_open, name + ": is in its pilot; only pilot links enrol");
      break;
    case Lifecycle::paused: {
      // Only a running participant's page enrolling again (their token and their recruitment id: the store gives
      // back that participant, creating none).
      const auto key = recruitment_key(canonical_recruitment(input.recruitment));
      const auto p = key && participants_.holds(input.token) ? store_.participant_by_token(input.token) : std::nullopt;
      if (!p || p->study != study_id() || p->recruitment_key != key)
        throw ServiceError(ErrorCode::study_paused, name + ": is paused; no new participants are taken now");
      break;
    }
    case Lifecycle::closed:
      throw ServiceError(ErrorCode::study_closed, name + ": is closed; nothing more is stored");
    case Lifecycle::live:
      break;
  }
  return participants_.enroll(study, input);
}

void Service::require_writable() {
  if (state() == Lifecycle::closed)
    throw ServiceError(ErrorCode::study_closed, "study '" + study_id() + "': is closed; nothing more is stored");
}

Studies::Studies(store::TrialStore& store, ServiceOptions options)
    : store_(store), options_(std::move(options)), accounts_(store_) {
  options_.validate();
  if (options_.admin_token.empty()) options_.admin_token = random_token();
}

Studies::~Studies() = default;

Service& Studies::add(study::Study study, Origin origin, bool* added) {
  std::unique_lock lock(mutex_);
  const auto it = served_.find(study.name);
  if (added != nullptr) *added = it == served_.end();
  if (it != served_.end() && study::to_toml(it->second->experiment().study(), true) == study::to_toml(study, true))
    return *it->second;
  auto service = std::make_unique<Service>(std::move(study), store_, options_, origin);
  Service* s = service.get();
  owned_.push_back(std::move(service));
  if (it == served_.end()) order_.push_back(s->study_id());
  served_[s->study_id()] = s;
  return *s;
}

std::vector<std::string> Studies::add_stored() {
  std::vector<std::string> names;
  for (const auto& stored : store_.studies()) {
    if (stored.origin != "admin" || find(stored.id) != nullptr) continue;
    add(study::parse_study(stored.definition, "the stored definition of study '" + stored.id + "'"), Origin::admin);
    names.push_back(stored.id);
  }
  return names;
}

std::vector<Service*> Studies::all() const {
  std::shared_lock lock(mutex_);
  std::vector<Service*> out;
  for (const auto& name : order_) out.push_back(served_.at(name));
  return out;
}

Service* Studies::find(const std::string& name) const {
  std::shared_lock lock(mutex_);
  const auto it = served_.find(name);
  return it == served_.end() ? nullptr : it->second;
}

Service& Studies::first() const {
  std::shared_lock lock(mutex_);
  if (order_.empty()) throw InvalidInput("studies: none is served");
  return *served_.at(order_.front());
}

namespace {
std::string names_of(const std::vector<Service*>& all) {
  std::string names;
  for (const auto* s : all) names += (names.empty() ? "" : ", ") + s->study_id();
  return names;
}
}  // namespace

Service& Studies::choose(const std::optional<std::string>& name) const {
  const auto list = all();
  if (name) {
    if (Service* s = find(*name)) return *s;
    throw ServiceError(ErrorCode::not_found,
                       "study: '" + study::brief(*name) + "' is not served here (" + names_of(list) + ")");
  }
  if (list.size() == 1) return *list.front();
  throw InvalidInput("study: required (?study=<name>): this server serves " + std::to_string(list.size()) +
                     " studies (" + names_of(list) + ")");
}

Service& Studies::by_participant_token(const std::string& token) const {
  const auto list = all();
  if (list.size() > 1 && !token.empty()) {
    for (Service* s : list) {
      if (s->participants().holds(token, false)) return *s;
    }
    for (Service* s : list) {
      if (s->participants().holds(token, true)) return *s;
    }
  }
  return first();
}

Service& Studies::by_agent(const std::string& agent) const {
  const auto list = all();
  if (list.size() > 1) {
    if (const auto a = store_.agent(agent)) {
      if (Service* s = find(a->study)) return *s;
    }
  }
  return first();
}

}  // namespace tava::server
