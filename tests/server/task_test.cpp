// The server on a study file's own task (issue 13; docs/api.md): examples/studies/drone-battery.toml — three
// objectives (health, time, battery) and three actions (alone, drone, armored_robot) — over real HTTP, with the
// paper's task beside it for the keys that stay.
#include <gtest/gtest.h>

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
  EXPECT_EQ(task["objectives"][0],
            Json({{"id", "health"}, {"label", "Health"}, {"unit", "points"}, {"budget", 100.0}, {"floored", true},
                  {"display", "bar"}}));
  EXPECT_EQ(task["objectives"][1],
            Json({{"id", "time"}, {"label", "Time"}, {"unit", "s"}, {"budget", 1500.0}, {"floored", false},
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
