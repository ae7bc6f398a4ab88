#include "tava/loadtest/loadtest.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <random>
#include <thread>

#include "tava/core/error.hpp"
#include "tava/core/mdp.hpp"
#include "tava/core/rng.hpp"
#include "tava/loadtest/http_client.hpp"
#include "tava/protocol/protocol.hpp"
#include "tava/sim/participant.hpp"
#include "tava/sim/study_runner.hpp"
#include "tava/store/open_store.hpp"

namespace tava::server::load {

using namespace tava::protocol;

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

int Ledger::questionnaire_items() const {
  int n = 0;
  for (const auto& kind : answers) {
    if (const auto it = items.find(kind); it != items.end()) n += it->second;
  }
  for (const auto& [m, start] : missions) {
    if (const auto it = items.find("start-" + std::to_string(m)); it != items.end()) n += it->second;
  }
  return n;
}

namespace {

const std::vector<std::string> kKinds{"enroll", "state",  "consent", "demographics",  "instructions", "mission_start",
                                      "prompt", "choice", "trust",   "questionnaire", "complete"};

struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Shared {
  Shared(const study::Study& st, const Options& o)
      : study(st), options(o), sampler(st), scenario(st.scenario()), timed(o.duration_s > 0.0) {}
  const study::Study& study;
  const Options& options;
  sim::PopulationSampler sampler;
  Scenario scenario;
  Clock::time_point deadline;
  bool timed = false;
  std::atomic<int> next_index{0};
  std::atomic<int> started{0}, done{0};
  std::mutex mutex;
  std::vector<std::string> errors;
  bool stopping() const {
    if (options.stop != nullptr && options.stop->load()) return true;
    return timed && Clock::now() >= deadline;
  }
};

struct ThreadResult {
  std::map<std::string, std::vector<float>> latency;
  long requests = 0, errors = 0, transport_failures = 0, resume_checks = 0;
  std::vector<Ledger> ledgers;
};

struct Stop {};  // the run ended between two requests

class Worker {
 public:
  Worker(Shared& s, ThreadResult& out, int thread)
      : s_(s),
        out_(out),
        http_(s.options.url, 60.0),
        think_(Rng::derive(s.options.seed, {999, static_cast<std::uint64_t>(thread)})) {}

  void run() {
    for (;;) {
      if (s_.stopping()) return;
      const int index = s_.next_index++;
      if (!s_.timed && index >= s_.options.participants) return;
      Ledger ledger;
      ledger.pid = s_.options.run_id + "-" + std::to_string(index + 1);
      s_.started++;
      try {
        play(index, ledger);
        s_.done++;
      } catch (const Stop&) {
      } catch (const Failure& e) {
        out_.errors++;
        std::lock_guard lock(s_.mutex);
        if (s_.errors.size() < 20) s_.errors.push_back(ledger.pid + ": " + e.what());
      }
      out_.ledgers.push_back(std::move(ledger));
    }
  }

 private:
  // A call of the participant API (protocol.hpp's kEndpoints), timed under the endpoint's name.
  Json call(Endpoint endpoint, const std::string& token, const Json& body, Ledger& ledger, int mission = 0,
            int site = 0) {
    const EndpointInfo& e = info(endpoint);
    return call(std::string(e.name), e.method == "POST", path(endpoint, mission, site, s_.study.name), token, body,
                ledger);
  }
  Json call(const std::string& kind, bool post, const std::string& path, const std::string& token, const Json& body,
            Ledger& ledger) {
    if (s_.stopping()) throw Stop{};
    if (s_.options.think_ms > 0) {
      const double ms = think_.uniform() * 2.0 * s_.options.think_ms;
      std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(ms * 1000.0)));
    }
    const auto give_up = Clock::now() + std::chrono::milliseconds(static_cast<long>(s_.options.retry_s * 1000.0));
    bool retried = false;
    const std::string text = body.is_null() ? "" : body.dump();
    for (;;) {
      const auto t0 = Clock::now();
      HttpReply r = post ? http_.post(path, token, text, tab_) : http_.get(path, token, tab_);
      const auto t1 = Clock::now();
      out_.requests++;
      if (r.status == 0) {
        out_.transport_failures++;
        if (Clock::now() < give_up) {
          retried = true;
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
          continue;
        }
        throw Failure(kind + " " + path + ": no answer from the server (" + r.error + ")");
      }
      out_.latency[kind].push_back(std::chrono::duration<float, std::milli>(t1 - t0).count());
      if (r.status == info(ErrorCode::too_early).status) {
        // The real wait of the site's action is not over (e.g. a restart lost the reply that said so): its rest.
        const Json refused = Json::parse(r.body, nullptr, false);
        if (refused.is_object() && refused.value("code", "") == to_string(ErrorCode::too_early)) {
          wait_ms(refused.value("ms_left", 100L));
          continue;
        }
      }
      if (r.status != 200) {
        const std::string hint =
            r.status == 429 ? " (the server's enrolment rate limit: start it with --enroll-rate 0 for a load test)"
            : r.status == 503 && r.body.find("study_full") != std::string::npos
                ? " (raise [testbed] max_participants, or use a fresh --db, for a load test)"
                : "";
        throw Failure(kind + " " + path + ": HTTP " + std::to_string(r.status) + " " + r.body.substr(0, 300) + hint);
      }
      Json doc;
      try {
        doc = Json::parse(r.body);
      } catch (const std::exception&) {
        throw Failure(kind + " " + path + ": reply is not JSON");
      }
      if (retried) pending_resume_check_ = true;
      if (s_.options.acknowledged != nullptr) ++*s_.options.acknowledged;
      (void)ledger;
      return doc;
    }
  }

  // Sleeps through a real wait of the server (ms), in steps that notice the end of the run.
  void wait_ms(long ms) {
    const auto until = Clock::now() + std::chrono::milliseconds(ms);
    while (Clock::now() < until) {
      if (s_.stopping()) throw Stop{};
      std::this_thread::sleep_for(std::min<Clock::duration>(until - Clock::now(), std::chrono::milliseconds(100)));
    }
  }

  // After an answer that needed retries (the server was down): the server must have the participant exactly
  // where its acknowledged answers put it.
  void resume_check(Ledger& l) {
    if (!pending_resume_check_) return;
    pending_resume_check_ = false;
    const Json st = call(Endpoint::state, l.token, Json(), l);
    out_.resume_checks++;
    if (st.value("step", "") != l.step || st.value("mission", -1) != l.mission || st.value("site", -1) != l.site) {
      throw Failure("after the restart the server has the participant at " + st.value("step", "?") + " " +
                    std::to_string(st.value("mission", -1)) + "/" + std::to_string(st.value("site", -1)) +
                    ", its acknowledged answers at " + l.step + " " + std::to_string(l.mission) + "/" +
                    std::to_string(l.site));
    }
  }

  // An acknowledged answer: the participant is where the protocol's transition table moves them (and the
  // reply must say so); a once-only answer is then stored under its kind.
  void advance(Ledger& l, const Json& reply, Answer answer, int items = 0) {
    const Position at{step_from_string(l.step).value_or(kEnrolled.step), l.mission, l.site};
    if (!allowed(at, answer, l.mission, l.site)) {
      throw Failure("the participant at " + l.step + " cannot give the answer '" +
                    std::string(transition(answer).name) + "'");
    }
    const Position to = next(at, answer);
    l.step = std::string(to_string(to.step)), l.mission = to.mission, l.site = to.site;
    if (const std::string kind = answer_kind(answer, at.mission); !kind.empty()) {
      l.answers.insert(kind);
      l.items[kind] = items;
    }
    if (reply.contains("step") && reply["step"] != l.step) {
      throw Failure("the reply says step " + reply["step"].dump() + ", expected " + l.step);
    }
    resume_check(l);
  }

  void play(int index, Ledger& l) {
    const study::Study& study = s_.study;
    Rng person_rng = Rng::derive(s_.options.seed, {static_cast<std::uint64_t>(index), 1});
    const sim::Participant person = s_.sampler.sample(person_rng);
    Rng rng = Rng::derive(s_.options.seed, {static_cast<std::uint64_t>(index), 2});

    const auto key = [](RecruitmentKey k) { return std::string(to_string(k)); };
    Json enrolment = {{"recruitment",
                       {{key(RecruitmentKey::prolific_pid), l.pid},
                        {key(RecruitmentKey::study_id), "loadtest"},
                        {key(RecruitmentKey::session_id), s_.options.run_id}}}};
    if (!s_.options.admin_token.empty()) enrolment["source"] = "loadtest";
    const Json e = call(Endpoint::enroll, s_.options.admin_token, enrolment, l);
    l.id = e.at("participant"), l.token = e.at("token"), l.enrolled = true;
    tab_ = e.value("tab", "");  // this participant's page load: its answers carry it (Tava-Tab)
    l.step = e.at("state");
    resume_check(l);
    if (l.step != to_string(kEnrolled.step)) throw Failure("a new participant starts at " + l.step);
    advance(l, call(Endpoint::consent, l.token, {{"accept", true}}, l), Answer::accept_consent);
    // The study's questionnaires of one placement, answered with valid values: the body and its item count.
    const auto answer_all = [&](study::Placement placement) {
      std::pair<Json, int> out{Json::object(), 0};
      for (const auto* q : study.questionnaires_at(placement)) {
        out.first[q->id] = study::sample_answers(*q, rng);
        out.second += static_cast<int>(q->items.size());
      }
      return out;
    };
    const auto [survey, survey_items] = answer_all(study::Placement::pre_experiment);
    advance(l, call(Endpoint::demographics, l.token, survey, l), Answer::demographics, survey_items);
    Json comprehension = Json::object();
    for (const auto& q : study.testbed.comprehension) comprehension[q.id] = q.answer;
    const Json ins = call(Endpoint::instructions, l.token, {{"comprehension", comprehension}}, l);
    if (!ins.value("correct", false)) throw Failure("the comprehension answers were not accepted");
    advance(l, ins, Answer::instructions);

    const int objectives = s_.scenario.num_objectives();
    for (int m = 1; m <= study.missions(); ++m) {
      const Weights preference = sim::stated_preference(person, rng);
      Json stated = Json::object();  // {objective id: weight} (docs/api.md)
      for (int k = 0; k < objectives; ++k) stated[s_.scenario.objectives()[k].name] = preference[k];
      int successes = 0, failures = 0;
      double trust = sim::draw_trust(person, 0, 0, rng);
      const double initial = sim::slider_report(person, trust);
      const auto [before, before_items] = answer_all(study::Placement::pre_mission);
      advance(l,
              call(Endpoint::mission_start, l.token,
                   {{"preference", stated}, {"initial_trust", initial}, {"questionnaires", before}}, l, m),
              Answer::start_mission);
      // the preference (one item for two objectives, else one per objective), the questionnaires
      l.items["start-" + std::to_string(m)] = (objectives == 2 ? 1 : objectives) + before_items;
      l.missions[m] = {preference, initial};
      for (int i = 1; i <= study.sites; ++i) {
        const std::string site = path(Endpoint::site, m, i);
        const Json prompt = call(Endpoint::site, l.token, Json(), l, m, i);
        resume_check(l);
        const int rec = prompt.at("recommendation");
        const double scan = prompt.at("after_scan");
        const int action = sim::choose_action(s_.scenario, person, rec, trust, scan, rng);
        const Json outcome =
            call(Endpoint::choice, l.token, {{"action", action}, {"decision_ms", 500 + rng.below(3000)}}, l, m, i);
        if (outcome.at("action") != action) throw Failure(site + ": the stored action differs from the one sent");
        advance(l, outcome, Answer::choice);
        wait_ms(outcome.value("wait_ms_left", 0L));  // the action's real wait, as a participant waits it
        l.trials[{m, i}].action = action;
        const int threat = outcome.at("threat");
        (recommendation_succeeded(s_.scenario, person.weights, threat, rec) ? successes : failures) += 1;
        trust = sim::draw_trust(person, successes, failures, rng);
        const double report = sim::slider_report(person, trust);
        const Json t = call(Endpoint::trust, l.token, {{"trust_report", report}}, l, m, i);
        if (std::abs(t.at("trust_report").get<double>() - report) > 1e-12)
          throw Failure(site + ": the stored trust report differs");
        const bool last = i == study.sites;
        advance(l, t, last ? Answer::last_trust_report : Answer::trust_report);
        l.trials[{m, i}].trust_report = report;
      }
      const auto [after, after_items] = answer_all(study::Placement::post_mission);
      const bool last = m == study.missions();
      advance(l, call(Endpoint::questionnaire, l.token, after, l, m),
              last ? Answer::last_questionnaire : Answer::questionnaire, after_items);
    }
    const auto [end, end_items] = answer_all(study::Placement::end);
    advance(l, call(Endpoint::complete, l.token, end, l), Answer::complete, end_items);
  }

  Shared& s_;
  ThreadResult& out_;
  HttpClient http_;
  Rng think_;
  bool pending_resume_check_ = false;
  std::string tab_;  // the current participant's tab id
};

LatencyStats stats_of(const std::string& kind, std::vector<float> v) {
  LatencyStats s;
  s.kind = kind;
  s.count = static_cast<long>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const auto rank = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    return static_cast<double>(v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)]);
  };
  s.p50_ms = rank(0.50), s.p95_ms = rank(0.95), s.p99_ms = rank(0.99), s.max_ms = v.back();
  double sum = 0;
  for (float x : v) sum += x;
  s.mean_ms = sum / static_cast<double>(v.size());
  return s;
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string random_run_id() {
  std::random_device rd;
  char buf[16];
  std::snprintf(buf, sizeof buf, "lt%08x", rd());
  return buf;
}

}  // namespace

Report run(const study::Study& study, const Options& options_in) {
  Options options = options_in;
  if (options.run_id.empty()) options.run_id = random_run_id();
  if (options.participants < 1) throw InvalidInput("--participants: must be at least 1");
  {
    HttpClient probe(options.url, 10.0);
    const HttpReply h = probe.get(path(Endpoint::health));
    if (h.status != 200)
      throw Error("loadtest: " + options.url + path(Endpoint::health) + ": " +
                      (h.status == 0 ? h.error : "HTTP " + std::to_string(h.status)),
                  ExitCode::unavailable);
    const Json doc = Json::parse(h.body, nullptr, false);
    if (!doc.is_object() || doc.value("study", "") != study.name) {
      throw InvalidInput("--study: the server runs '" + (doc.is_object() ? doc.value("study", "?") : std::string("?")) +
                         "', not '" + study.name + "' (pass the study the server was started with)");
    }
  }
  Shared shared(study, options);
  const auto start = Clock::now();
  shared.deadline = start + std::chrono::milliseconds(static_cast<long>(options.duration_s * 1000.0));
  std::vector<ThreadResult> results(static_cast<std::size_t>(options.participants));
  std::vector<std::thread> threads;
  for (int t = 0; t < options.participants; ++t) {
    threads.emplace_back([&, t] {
      try {
        Worker(shared, results[static_cast<std::size_t>(t)], t).run();
      } catch (const std::exception& e) {
        results[static_cast<std::size_t>(t)].errors++;
        std::lock_guard lock(shared.mutex);
        shared.errors.push_back(std::string("worker: ") + e.what());
      }
    });
  }
  for (auto& t : threads) t.join();
  Report report;
  report.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  std::map<std::string, std::vector<float>> all;
  for (auto& r : results) {
    report.requests += r.requests, report.errors += r.errors;
    report.transport_failures += r.transport_failures, report.resume_checks += r.resume_checks;
    for (auto& [k, v] : r.latency) {
      auto& dst = all[k];
      dst.insert(dst.end(), v.begin(), v.end());
    }
    for (auto& l : r.ledgers) report.ledgers.push_back(std::move(l));
  }
  std::sort(report.ledgers.begin(), report.ledgers.end(), [](const Ledger& a, const Ledger& b) { return a.id < b.id; });
  std::vector<float> answers, every;
  for (const auto& k : kKinds) {
    if (!all.count(k)) continue;
    report.latency.push_back(stats_of(k, all[k]));
    every.insert(every.end(), all[k].begin(), all[k].end());
    if (k != "prompt" && k != "state") answers.insert(answers.end(), all[k].begin(), all[k].end());
  }
  report.latency.push_back(stats_of("answers", answers));
  report.latency.push_back(stats_of("all", every));
  report.participants_started = shared.started, report.participants_done = shared.done;
  report.error_samples = shared.errors;
  return report;
}

Json Report::to_json() const {
  Json lat = Json::object();
  for (const auto& s : latency) {
    lat[s.kind] = {{"count", s.count},   {"p50_ms", s.p50_ms}, {"p95_ms", s.p95_ms},
                   {"p99_ms", s.p99_ms}, {"max_ms", s.max_ms}, {"mean_ms", s.mean_ms}};
  }
  return {{"wall_s", wall_s},
          {"requests", requests},
          {"requests_per_s", wall_s > 0 ? static_cast<double>(requests) / wall_s : 0.0},
          {"errors", errors},
          {"transport_failures", transport_failures},
          {"resume_checks", resume_checks},
          {"participants_started", participants_started},
          {"participants_done", participants_done},
          {"latency", lat},
          {"error_samples", error_samples}};
}

Json Check::to_json() const {
  return {{"source", source},   {"ok", ok()},           {"participants", participants}, {"trials", trials},
          {"reports", reports}, {"missions", missions}, {"questionnaire_items", items}, {"problems", problems}};
}

// ---- checks -----------------------------------------------------------------------------------------------

namespace {

bool same(double a, double b) {
  return std::abs(a - b) <= 1e-9;
}
bool same(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (!same(a[k], b[k])) return false;
  }
  return true;
}

// Minimal RFC 4180 reader: rows of fields.
std::vector<std::vector<std::string>> read_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"')
        field += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        field += c;
    } else if (c == '"') {
      quoted = true, any = true;
    } else if (c == ',') {
      row.push_back(field), field.clear(), any = true;
    } else if (c == '\n') {
      row.push_back(field), field.clear();
      rows.push_back(row), row.clear(), any = false;
    } else if (c != '\r') {
      field += c, any = true;
    }
  }
  if (any) row.push_back(field), rows.push_back(row);
  return rows;
}

// The kinds of once-only answers the protocol stores for a study of `missions` missions.
std::set<std::string> answer_kinds(int missions) {
  std::set<std::string> kinds;
  for (const auto& s : kSteps) {
    const AnswerKindInfo& k = info(s.kind);
    if (k.kind == AnswerKind::none) continue;
    if (!k.per_mission) kinds.insert(std::string(k.name));
    for (int m = 1; k.per_mission && m <= missions; ++m) kinds.insert(std::string(k.name) + std::to_string(m));
  }
  return kinds;
}

}  // namespace

Check check_database(const std::string& db, const study::Study& study, const std::vector<Ledger>& ledgers) {
  Check check;
  check.source = "database " + store::redacted(db) + " (read-only)";
  const auto st = store::open_store(db, store::Access::read_only);
  for (const auto& problem : store::integrity_problems(db)) check.problems.push_back("PRAGMA quick_check: " + problem);
  std::map<std::string, std::vector<store::ParticipantRecord>> by_key;  // the recruitment key: the case-folded id
  for (auto& p : st->participants(study.name)) {
    if (p.recruitment_key) by_key[*p.recruitment_key].push_back(std::move(p));
  }
  std::map<std::string, std::set<std::string>> answers;  // participant → the kinds of their stored answers
  for (const auto& kind : answer_kinds(study.missions())) {
    for (const auto& [participant, at] : st->answer_times(study.name, kind)) answers[participant].insert(kind);
  }
  for (const auto& l : ledgers) {
    const auto& rows = by_key[lower(l.pid)];
    if (!l.enrolled) {
      if (rows.size() > 1) check.problems.push_back(l.pid + ": enrolled " + std::to_string(rows.size()) + " times");
      continue;  // the enrolment was not acknowledged: stored or not
    }
    const std::string who = l.pid + " (" + l.id + ")";
    if (rows.size() != 1 || rows[0].id != l.id) {
      check.problems.push_back(who + ": " + std::to_string(rows.size()) + " participant rows for its recruitment id");
      continue;
    }
    const auto snapshot = st->snapshot(l.id);
    if (!snapshot) {
      check.problems.push_back(who + ": participant LOST");
      continue;
    }
    check.participants++;
    const store::Progress& at = snapshot->participant.progress;
    if (at.step != l.step || at.mission != l.mission || at.site != l.site) {
      check.problems.push_back(who + ": stored at " + at.step + " " + std::to_string(at.mission) + "/" +
                               std::to_string(at.site) + ", acknowledged " + l.step + " " + std::to_string(l.mission) +
                               "/" + std::to_string(l.site));
    }
    std::map<std::pair<int, int>, Ledger::Site> trials;
    for (const auto& t : snapshot->trials) trials[{t.mission, t.site}] = {t.action, t.trust_report};
    check.trials += static_cast<long>(trials.size());
    for (const auto& [key, t] : trials) {
      const std::string where = who + " mission " + std::to_string(key.first) + " site " + std::to_string(key.second);
      const auto it = l.trials.find(key);
      if (it == l.trials.end()) {
        check.problems.push_back(where + ": stored but never acknowledged");
        continue;
      }
      if (t.action != it->second.action) check.problems.push_back(where + ": stored action differs");
      if (t.trust_report.has_value() != it->second.trust_report.has_value() ||
          (t.trust_report && !same(*t.trust_report, *it->second.trust_report))) {
        check.problems.push_back(where + ": stored trust report differs from the acknowledged one");
      }
      if (t.trust_report) check.reports++;
    }
    for (const auto& [key, t] : l.trials) {
      if (!trials.count(key))
        check.problems.push_back(who + " mission " + std::to_string(key.first) + " site " + std::to_string(key.second) +
                                 ": acknowledged but LOST");
    }
    std::map<int, std::pair<Weights, double>> missions;
    for (const auto& m : snapshot->missions) missions[m.position] = {m.preference_weights, m.initial_trust};
    check.missions += static_cast<long>(missions.size());
    if (missions.size() != l.missions.size())
      check.problems.push_back(who + ": " + std::to_string(missions.size()) + " missions stored, " +
                               std::to_string(l.missions.size()) + " acknowledged");
    for (const auto& [m, v] : l.missions) {
      const auto it = missions.find(m);
      if (it == missions.end() || !same(it->second.first, v.first) || !same(it->second.second, v.second)) {
        check.problems.push_back(who + ": mission " + std::to_string(m) + " start differs or is lost");
      }
    }
    if (answers[l.id] != l.answers)
      check.problems.push_back(who + ": stored answers differ from the acknowledged ones");
    const auto items = static_cast<long>(st->questionnaire_items(l.id).size());
    check.items += items;
    if (items != l.questionnaire_items()) {
      check.problems.push_back(who + ": " + std::to_string(items) + " questionnaire items stored, " +
                               std::to_string(l.questionnaire_items()) + " acknowledged");
    }
  }
  return check;
}

Check check_exports(const std::string& url, const std::string& admin_token, const study::Study& study,
                    const std::vector<Ledger>& ledgers) {
  Check check;
  check.source = "admin exports of " + url;
  HttpClient http(url, 120.0);
  const auto fetch = [&](const std::string& path) {
    const HttpReply r = http.get(path, admin_token);
    if (r.status != 200)
      throw Error(
          "loadtest: " + path + ": " + (r.status == 0 ? r.error : "HTTP " + std::to_string(r.status) + " " + r.body),
          ExitCode::unavailable);
    return r.body;
  };
  std::map<std::string, const Ledger*> by_id;
  for (const auto& l : ledgers) {
    if (l.enrolled) by_id[l.id] = &l;
  }
  // Progress and duplicates: one row per recruitment id.
  const Json list = Json::parse(fetch("/api/admin/participants"));
  std::map<std::string, int> per_pid;
  for (const auto& p : list.at("participants")) {
    const std::string pid = lower(p.at("recruitment").value("PROLIFIC_PID", ""));  // stored lower case
    per_pid[pid]++;
    const auto it = by_id.find(p.at("id").get<std::string>());
    if (it == by_id.end()) continue;
    const Ledger& l = *it->second;
    check.participants++;
    if (p.at("step") != l.step || p.at("mission") != l.mission || p.at("site") != l.site) {
      check.problems.push_back(l.pid + " (" + l.id + "): stored at " + p.at("step").get<std::string>() +
                               ", acknowledged " + l.step);
    }
  }
  for (const auto& l : ledgers) {
    const int n = per_pid[lower(l.pid)];
    if (n > 1) check.problems.push_back(l.pid + ": enrolled " + std::to_string(n) + " times");
    if (l.enrolled && n == 0) check.problems.push_back(l.pid + " (" + l.id + "): participant LOST");
  }
  const auto column = [](const std::vector<std::string>& header, const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw Error("loadtest: export without a '" + name + "' column", ExitCode::software);
    return static_cast<std::size_t>(it - header.begin());
  };
  // trials.csv: one row per reported site.
  {
    const auto rows = read_csv(fetch("/api/admin/export/trials.csv?include=loadtest"));
    const auto& h = rows.at(0);
    const std::size_t cp = column(h, "participant"), cm = column(h, "mission"), cs = column(h, "site"),
                      ca = column(h, "action"), ct = column(h, "trust_report");
    std::map<std::string, std::map<std::pair<int, int>, int>> seen;
    for (std::size_t r = 1; r < rows.size(); ++r) {
      const auto& row = rows[r];
      const auto it = by_id.find(row.at(cp));
      if (it == by_id.end()) continue;
      const Ledger& l = *it->second;
      const std::pair<int, int> key{std::stoi(row.at(cm)), std::stoi(row.at(cs))};
      const std::string at = l.pid + " mission " + std::to_string(key.first) + " site " + std::to_string(key.second);
      if (++seen[l.id][key] > 1) check.problems.push_back(at + ": exported twice");
      check.trials++, check.reports++;
      const auto t = l.trials.find(key);
      if (t == l.trials.end() || !t->second.trust_report) {
        check.problems.push_back(at + ": exported but its trust report was never acknowledged");
        continue;
      }
      if (std::stoi(row.at(ca)) != t->second.action ||
          std::abs(std::stod(row.at(ct)) - *t->second.trust_report) > 1e-8) {
        check.problems.push_back(at + ": exported values differ from the acknowledged ones");
      }
    }
    for (const auto& [id, l] : by_id) {
      for (const auto& [key, t] : l->trials) {
        if (t.trust_report && !seen[id].count(key)) {
          check.problems.push_back(l->pid + " mission " + std::to_string(key.first) + " site " +
                                   std::to_string(key.second) + ": acknowledged but LOST");
        }
      }
    }
  }
  // missions.csv: one row per mission whose last site is reported.
  {
    const auto rows = read_csv(fetch("/api/admin/export/missions.csv?include=loadtest"));
    const std::size_t cp = column(rows.at(0), "participant");
    std::map<std::string, long> count;
    for (std::size_t r = 1; r < rows.size(); ++r) count[rows[r].at(cp)]++;
    for (const auto& [id, l] : by_id) {
      long expected = 0;
      for (const auto& [m, v] : l->missions) {
        const auto t = l->trials.find({m, study.sites});
        if (t != l->trials.end() && t->second.trust_report) expected++;
      }
      check.missions += count[id];
      if (count[id] != expected)
        check.problems.push_back(l->pid + ": " + std::to_string(count[id]) + " mission rows exported, " +
                                 std::to_string(expected) + " acknowledged");
    }
  }
  // questionnaires.csv: every item.
  {
    const auto rows = read_csv(fetch("/api/admin/export/questionnaires.csv?include=loadtest"));
    const std::size_t cp = column(rows.at(0), "participant");
    std::map<std::string, long> count;
    for (std::size_t r = 1; r < rows.size(); ++r) count[rows[r].at(cp)]++;
    for (const auto& [id, l] : by_id) {
      check.items += count[id];
      if (count[id] != l->questionnaire_items()) {
        check.problems.push_back(l->pid + ": " + std::to_string(count[id]) + " questionnaire items exported, " +
                                 std::to_string(l->questionnaire_items()) + " acknowledged");
      }
    }
  }
  return check;
}

}  // namespace tava::server::load
