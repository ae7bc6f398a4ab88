// The server on a study file's own task (issue 13; docs/api.md): examples/studies/drone-battery.toml — three
// objectives (health, time, battery) and three actions (alone, drone, armored_robot) — over real HTTP, with the
// paper's task beside it for the keys that stay.
#include <gtest/gtest.h>

#include <map>
#include <sstream>

#include "harness.hpp"

using namespace harness;

namespace {

// drone-battery.toml with 3 sites per mission (its 3 missions), served as "drone-battery".
tava::study::Study drone_battery(int sites = 3) {
  auto s = tava::study::load_study(std::string(TAVA_EXAMPLES_DIR) + "/drone-battery.toml");
  s.sites = sites;
  s.layout.sites = sites;
  return s;
}
// The same without real waits (a test that plays sites and is not about the waits).
tava::study::Study drone_battery_no_waits(int sites = 3) {
  auto s = drone_battery(sites);
  for (auto& a : s.task_tables->actions) a.wait_s = 0.0;
  return s;
}

std::string enroll_in(const Server& s, const std::string& study) {
  const Reply r = s.post("/api/studies/" + study + "/enroll", "", {{"recruitment", Json::object()}});
  EXPECT_EQ(r.status, 200) << r.text;
  return r.json.value("token", "");
}

}  // namespace

TEST(ServerTask, StateNamesTheStudysObjectivesAndActionsInItsOrder) {
  TempDir dir;
  Server s(dir, drone_battery());
  const std::string token = enroll_in(s, "drone-battery");
  const Reply st = s.get("/api/state", token);
  ASSERT_EQ(st.status, 200) << st.text;
  const Json& task = st.json["config"]["task"];
  ASSERT_EQ(task["objectives"].size(), 3u);
  EXPECT_EQ(task["objectives"][0], Json({{"id", "health"},
                                         {"label", "Health"},
                                         {"unit", "points"},
                                         {"budget", 100.0},
                                         {"floored", true},
                                         {"display", "bar"}}));
  EXPECT_EQ(task["objectives"][1], Json({{"id", "time"},
                                         {"label", "Time"},
                                         {"unit", "s"},
                                         {"budget", 1500.0},
                                         {"floored", false},
                                         {"display", "clock"}}));
  EXPECT_EQ(task["objectives"][2]["id"], "battery");
  EXPECT_EQ(task["objectives"][2]["unit"], "%");
  ASSERT_EQ(task["actions"].size(), 3u);
  EXPECT_EQ(task["actions"][1], Json({{"id", "drone"},
                                      {"label", "Send the drone in first"},
                                      {"description", "The drone goes in first, then the search"},
                                      {"wait_ms", 4000}}));
  EXPECT_EQ(task["actions"][0]["wait_ms"], 1000);
  EXPECT_EQ(task["actions"][2]["id"], "armored_robot");
  EXPECT_EQ(task["actions"][2]["wait_ms"], 8000);
}

TEST(ServerTask, ThePapersTaskIsNamedTooAndItsKeysStay) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll_token(s);
  const Reply st = s.get("/api/state", token);
  ASSERT_EQ(st.status, 200) << st.text;
  const Json& config = st.json["config"];
  EXPECT_EQ(config["start_health"], 100.0);
  EXPECT_EQ(config["search_time_s"]["armored"], 35.0);
  const Json& task = config["task"];
  ASSERT_EQ(task["objectives"].size(), 2u);
  EXPECT_EQ(task["objectives"][0]["id"], "health");
  EXPECT_EQ(task["objectives"][0]["display"], "bar");
  EXPECT_EQ(task["objectives"][1]["id"], "time");
  EXPECT_EQ(task["objectives"][1]["display"], "clock");
  ASSERT_EQ(task["actions"].size(), 2u);
  EXPECT_EQ(task["actions"][0]["id"], "alone");
  EXPECT_EQ(task["actions"][1]["id"], "armored_robot");
  EXPECT_EQ(task["actions"][1]["wait_ms"].get<long>(),
            config["timing"]["robot_ms"].get<long>() + config["timing"]["search_ms"].get<long>());
  EXPECT_EQ(task["actions"][0]["wait_ms"], config["timing"]["search_ms"]);
}

namespace {

// A CSV export as rows of cells by column name (the exports quote no cell of these tables but text with commas).
std::vector<std::map<std::string, std::string>> csv_rows(const std::string& text) {
  const auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') {
        quoted = !quoted;
      } else if (ch == ',' && !quoted) {
        cells.push_back(cell), cell.clear();
      } else {
        cell += ch;
      }
    }
    cells.push_back(cell);
    return cells;
  };
  std::vector<std::map<std::string, std::string>> rows;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  const auto header = split(line);
  while (std::getline(in, line)) {
    const auto cells = split(line);
    EXPECT_EQ(cells.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

double cell(const std::map<std::string, std::string>& row, const std::string& column) {
  const auto it = row.find(column);
  EXPECT_NE(it, row.end()) << "no column " << column;
  return it == row.end() ? -1.0 : std::stod(it->second);
}

Json comprehension_of(const tava::study::Study& study) {
  Json a = Json::object();
  for (const auto& q : study.testbed.comprehension) a[q.id] = q.answer;
  return a;
}

Json post_mission_answers() {
  return {{"muir", {50, 60, 70, 80, 90, 40, 30, 20, 10}},
          {"reliance", {1, 2, 3, 4, 5, 6}},
          {"tlx", {{"mental", 40}, {"temporal", 30}, {"performance", 80}, {"effort", 50}, {"frustration", 20}}}};
}

const Json kPreference = {{"health", 0.5}, {"time", 0.3}, {"battery", 0.2}};

// drone-battery's world costs [outcome][action]: health, time, battery.
double health_cost(int threat, int action) {
  return threat == 1 ? std::vector<double>{5.0, 2.0, 0.0}[static_cast<std::size_t>(action)] : 0.0;
}
double time_cost(int action) {
  return std::vector<double>{20.0, 26.0, 35.0}[static_cast<std::size_t>(action)];
}
double battery_cost(int action) {
  return std::vector<double>{0.0, 2.0, 3.0}[static_cast<std::size_t>(action)];
}

// A bad body: 400 invalid_input whose message names `key`.
void expect_refused(const Reply& r, const std::string& key) {
  EXPECT_EQ(r.status, 400) << r.text;
  EXPECT_EQ(r.json.value("code", ""), "invalid_input") << r.text;
  EXPECT_NE(r.json.value("error", "").find(key), std::string::npos) << r.text;
}

}  // namespace

// On both stores; the PostgreSQL variant skips without TAVA_TEST_POSTGRES_URL.
class ServerTaskStores : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
  }
};

INSTANTIATE_TEST_SUITE_P(Backends, ServerTaskStores, ::testing::Values(Backend::sqlite, Backend::postgres),
                         [](const ::testing::TestParamInfo<Backend>& param) {
                           return tava::test::backend_name(param.param);
                         });

TEST_P(ServerTaskStores, ThreeObjectivesAndThreeActionsFromStartToExport) {
  TempDir dir(GetParam());
  const auto study = drone_battery_no_waits();
  std::string token, missions, trials, questionnaires;
  std::vector<int> threats;
  {
    Server s(dir, study);
    token = enroll_in(s, "drone-battery");
    ASSERT_EQ(s.post("/api/consent", token, {{"accept", true}}).status, 200);
    ASSERT_EQ(s.post("/api/demographics", token, demographics()).status, 200);
    ASSERT_EQ(s.post("/api/instructions", token, {{"comprehension", comprehension_of(study)}}).status, 200);
    // Bad preferences: 400 naming the key, nothing stored (still at the mission's start).
    const auto start = [&](const Json& preference) {
      return s.post("/api/missions/1/start", token, {{"preference", preference}, {"initial_trust", 0.6}});
    };
    expect_refused(start({{"health", 0.5}, {"time", 0.5}}), "preference.battery");
    expect_refused(start({{"health", 0.5}, {"time", 0.3}, {"battery", 0.1}}), "sum");
    expect_refused(start({{"health", 0.5}, {"time", 0.3}, {"battery", 0.2}, {"fuel", 0.0}}), "preference.fuel");
    expect_refused(start({{"health", 1.2}, {"time", -0.4}, {"battery", 0.2}}), "preference.health");
    expect_refused(start(Json::array({0.5, 0.3, 0.2})), "preference");
    expect_refused(s.post("/api/missions/1/start", token, {{"preference_health", 0.5}, {"initial_trust", 0.6}}),
                   "preference_health");
    expect_refused(s.post("/api/missions/1/start", token, {{"initial_trust", 0.6}}), "preference");
    EXPECT_EQ(s.get("/api/state", token).json["step"], "mission_start");
    EXPECT_TRUE(s.store->missions(s.store->participants("drone-battery").at(0).id).empty());

    for (int m = 1; m <= 3; ++m) {
      const std::string base = "/api/missions/" + std::to_string(m);
      const Reply started = s.post(base + "/start", token, {{"preference", kPreference}, {"initial_trust", 0.6}});
      ASSERT_EQ(started.status, 200) << started.text;
      EXPECT_EQ(started.json["preference"], kPreference);
      EXPECT_FALSE(started.json.contains("preference_health")) << "only for 2 objectives";
      double health = 100.0, time = 0.0, battery = 100.0;
      for (int i = 1; i <= 3; ++i) {
        const std::string site = base + "/sites/" + std::to_string(i);
        const Reply prompt = s.get(site, token);
        ASSERT_EQ(prompt.status, 200) << prompt.text;
        EXPECT_EQ(prompt.json["world"], Json({{"health", health}, {"time", time}, {"battery", battery}}));
        EXPECT_EQ(prompt.json["health"], health);
        EXPECT_EQ(prompt.json["time_s"], time);
        const int rec = prompt.json["recommendation"];
        EXPECT_TRUE(rec >= 0 && rec <= 2) << rec;
        if (m == 1 && i == 1) {
          expect_refused(s.post(site + "/choice", token, {{"action", 3}}), "action");
          expect_refused(s.post(site + "/choice", token, {{"action", "tank"}}), "action");
          EXPECT_EQ(s.get("/api/state", token).json["step"], "site");
          // On resume: the stored preference.
          const Reply st = s.get("/api/state?resume=1", token);
          EXPECT_EQ(st.json["current"]["preference"], kPreference);
          EXPECT_EQ(st.json["current"]["world"]["battery"], 100.0);
        }
        const int action = (m + i) % 3;  // every action in every mission
        const Reply chose = s.post(site + "/choice", token, {{"action", action}, {"decision_ms", 900}});
        ASSERT_EQ(chose.status, 200) << chose.text;
        EXPECT_EQ(chose.json["step"], "trust") << chose.text;
        const int threat = chose.json["threat"];
        threats.push_back(threat);
        const double dh = std::min(health, health_cost(threat, action));
        health -= dh, time += time_cost(action), battery -= battery_cost(action);
        EXPECT_EQ(chose.json["world"], Json({{"health", health}, {"time", time}, {"battery", battery}}));
        EXPECT_EQ(chose.json["cost"],
                  Json({{"health", dh}, {"time", time_cost(action)}, {"battery", battery_cost(action)}}));
        EXPECT_EQ(chose.json["health"], health);
        EXPECT_EQ(chose.json["time_taken_s"], time_cost(action));
        EXPECT_EQ(chose.json["action"], action);
        const Reply trusted = s.post(site + "/trust", token, {{"trust_report", 0.5 + 0.05 * i}});
        ASSERT_EQ(trusted.status, 200) << m << " " << i << " " << trusted.text;
      }
      ASSERT_EQ(s.post(base + "/questionnaire", token, post_mission_answers()).status, 200);
    }
    ASSERT_EQ(s.post("/api/complete", token, Json::object()).status, 200);
    missions = s.csv("missions.csv"), trials = s.csv("trials.csv"), questionnaires = s.csv("questionnaires.csv");
    // The trust history: the m weight estimates, no health_weight_estimate (not the paper's task).
    const std::string id = s.store->participants("drone-battery").at(0).id;
    const Reply history = s.get("/api/admin/participants/" + id + "/trust", kAdmin);
    ASSERT_EQ(history.status, 200) << history.text;
    const Json& site = history.json["missions"][0]["sites"][0];
    EXPECT_EQ(site["weight_estimates"].size(), 3u);
    EXPECT_FALSE(site.contains("health_weight_estimate"));
  }
  const auto mrows = csv_rows(missions);
  ASSERT_EQ(mrows.size(), 3u) << missions;
  for (int m = 1; m <= 3; ++m) {
    const auto& row = mrows[static_cast<std::size_t>(m - 1)];
    EXPECT_EQ(cell(row, "preference_health"), 0.5);
    EXPECT_EQ(cell(row, "preference_time"), 0.3);
    EXPECT_EQ(cell(row, "preference_battery"), 0.2);
    double health = 100.0, time = 0.0, battery = 100.0;
    for (int i = 1; i <= 3; ++i) {
      const int action = (m + i) % 3, threat = threats[static_cast<std::size_t>((m - 1) * 3 + i - 1)];
      health -= health_cost(threat, action), time += time_cost(action), battery -= battery_cost(action);
    }
    EXPECT_DOUBLE_EQ(cell(row, "end_battery"), 95.0) << "100 − (0 + 2 + 3): each action once";
    EXPECT_DOUBLE_EQ(cell(row, "end_battery"), battery);
    EXPECT_DOUBLE_EQ(cell(row, "end_health"), health);
    EXPECT_DOUBLE_EQ(cell(row, "end_time"), 1500.0 - time);
    // performance: the preference-weighted sum of the percentages left (model.md §7; data.md).
    EXPECT_NEAR(cell(row, "performance"), 0.5 * health + 0.3 * 100.0 * (1500.0 - time) / 1500.0 + 0.2 * battery, 1e-9)
        << missions;
  }
  const auto trows = csv_rows(trials);
  ASSERT_EQ(trows.size(), 9u) << trials;
  for (const auto& row : trows) {
    EXPECT_TRUE(row.count("battery") && row.count("battery_weight_estimate")) << trials.substr(0, trials.find('\n'));
    const int action = static_cast<int>(cell(row, "action"));
    EXPECT_TRUE(action >= 0 && action <= 2);
  }
  EXPECT_DOUBLE_EQ(cell(trows[2], "battery"), 95.0);
  // The stated preference, one questionnaires.csv item per objective.
  std::size_t preference_items = 0;
  for (const auto& row : csv_rows(questionnaires)) {
    if (row.at("instrument") != "preference") continue;
    ++preference_items;
    EXPECT_EQ(std::stod(row.at("response")), kPreference.at(row.at("item")).get<double>()) << row.at("item");
  }
  EXPECT_EQ(preference_items, 9u);
  // A restart (a new Service on the same database) exports the same bytes.
  Server again(dir, study);
  EXPECT_EQ(again.csv("missions.csv"), missions);
  EXPECT_EQ(again.csv("trials.csv"), trials);
  EXPECT_EQ(again.csv("questionnaires.csv"), questionnaires);
}

TEST(ServerTask, ThePapersPreferenceStaysOneWeightAndIsReturnedOnResume) {
  TempDir dir;
  Server s(dir);
  const std::string token = enroll_token(s);
  pass_intro(s, token);
  expect_refused(
      s.post("/api/missions/1/start", token,
             {{"preference", {{"health", 0.7}, {"time", 0.3}}}, {"preference_health", 0.7}, {"initial_trust", 0.6}}),
      "preference_health");
  const Reply started = s.post("/api/missions/1/start", token,
                               {{"preference", {{"health", 0.7}, {"time", 0.3}}}, {"initial_trust", 0.6}});
  ASSERT_EQ(started.status, 200) << started.text;
  EXPECT_EQ(started.json["preference_health"], 0.7);
  const Reply st = s.get("/api/state?resume=1", token);
  EXPECT_EQ(st.json["current"]["preference"], Json({{"health", 0.7}, {"time", 0.3}}));
  EXPECT_EQ(st.json["current"]["preference_health"], 0.7);
  // The paper's questionnaires.csv item: "health" only.
  const std::string q = s.csv("questionnaires.csv");
  EXPECT_EQ(q.find("preference,time"), std::string::npos) << q;
}

TEST(ServerTask, AgentsActOnTheStudysTask) {
  TempDir dir;
  Server s(dir, drone_battery());
  const auto create = [&](const Json& extra) {
    Json body = {{"study", "drone-battery"}, {"strategy", "aligned"}, {"initial_trust", 0.6}, {"participant", "u1"}};
    for (const auto& [k, v] : extra.items()) body[k] = v;
    return s.post("/api/agent/sessions", kAgentKey, body);
  };
  expect_refused(create({{"robot_health_weight", 0.5}}), "robot_health_weight");
  expect_refused(create({{"robot_weights", {0.5, 0.5}}}), "robot_weights");
  expect_refused(create({{"robot_weights", {0.5, 0.3, 0.3}}}), "robot_weights");
  expect_refused(create(Json::object()), "robot_weights");
  const Reply created = create({{"robot_weights", {0.2, 0.3, 0.5}}});
  ASSERT_EQ(created.status, 201) << created.text;
  const std::string base = "/api/agent/sessions/" + created.json["agent_id"].get<std::string>();
  const std::string token = created.json["token"];
  const std::vector<std::string> ids{"alone", "drone", "armored_robot"};
  const Reply prompt = s.post(base + "/recommend", token, {{"site", 1}, {"after_scan", 0.6}});
  ASSERT_EQ(prompt.status, 200) << prompt.text;
  EXPECT_EQ(prompt.json["q"].size(), 3u);
  EXPECT_EQ(prompt.json["recommendation_id"], ids.at(prompt.json["recommendation"].get<std::size_t>()));
  EXPECT_EQ(prompt.json["weight_estimates"].size(), 3u);
  expect_refused(
      s.post(base + "/outcome", token, {{"site", 1}, {"action", "tank"}, {"threat", 1}, {"trust_report", 0.7}}),
      "action");
  expect_refused(s.post(base + "/outcome", token, {{"site", 1}, {"action", 3}, {"threat", 1}, {"trust_report", 0.7}}),
                 "action");
  const Reply out =
      s.post(base + "/outcome", token, {{"site", 1}, {"action", "drone"}, {"threat", 1}, {"trust_report", 0.7}});
  ASSERT_EQ(out.status, 200) << out.text;
  EXPECT_EQ(out.json["action"], 1);
  EXPECT_EQ(out.json["recommendation_id"], prompt.json["recommendation_id"]);
  ASSERT_EQ(out.json["weight_estimates"].size(), 3u);
  EXPECT_EQ(out.json["battery_weight_estimate"], out.json["weight_estimates"][2]);
  // The stored site reads back the same (repeated), and after a restart.
  const Reply again =
      s.post(base + "/outcome", token, {{"site", 1}, {"action", 1}, {"threat", 1}, {"trust_report", 0.7}});
  EXPECT_EQ(again.json["repeated"], true);
  Json first = out.json, repeated = again.json;
  repeated.erase("repeated");
  EXPECT_EQ(repeated, first);
  const Reply state = s.get(base, token);
  EXPECT_EQ(state.json["records"][0]["recommendation_id"], prompt.json["recommendation_id"]);
  EXPECT_EQ(state.json["records"][0]["prompt"]["weight_estimates"], prompt.json["weight_estimates"]);
}
