// libs/store on both backends: migrations, once-only writes, Latin-square counts, durability across
// connections. The contract tests (Store/…) run on SQLite files always and on PostgreSQL schemas when
// TAVA_TEST_POSTGRES_URL is set (test_database.hpp); SqliteStore.* and PostgresStore.* check what is specific.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <random>
#include <set>
#include <thread>

#include "latin_square.hpp"
#include "migrations.hpp"
#include "tava/store/open_store.hpp"
#include "tava/store/trial_store.hpp"
#include "temp_dir.hpp"
#include "test_database.hpp"

namespace tava::store::detail {
const std::vector<Migration>& postgres_migrations();
}

namespace fs = std::filesystem;
using namespace tava::store;

namespace {

NewParticipant person(const std::string& token, std::optional<std::string> key = std::nullopt, bool pilot = false) {
  NewParticipant p;
  p.study = "s";
  p.token = token;
  p.recruitment_key = std::move(key);
  p.pilot = pilot;
  p.progress = {"consent", 0, 0};
  p.free_steps = {"declined"};  // what the server's protocol says (the store knows no step names)
  return p;
}

using tava::test::Backend;
using tava::test::least_filled_row;
using tava::test::TempDb;

// The contract of TrialStore, on each backend.
class Store : public ::testing::TestWithParam<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::postgres && !tava::test::postgres_test_url()) {
      GTEST_SKIP() << "TAVA_TEST_POSTGRES_URL is not set (.ci/run starts a PostgreSQL and sets it)";
    }
    db_ = std::make_unique<tava::test::TestDatabase>(GetParam(), dir_.dir());
  }
  [[nodiscard]] std::string location() const { return db_->location(); }
  std::unique_ptr<TrialStore> open() const { return open_store(location()); }

  TempDb dir_;
  std::unique_ptr<tava::test::TestDatabase> db_;
};

std::string backend_param_name(const ::testing::TestParamInfo<Backend>& info) {
  return tava::test::backend_name(info.param);
}

}  // namespace

INSTANTIATE_TEST_SUITE_P(Backends, Store, ::testing::Values(Backend::sqlite, Backend::postgres), backend_param_name);

TEST(StoreFactory, MigrationsHaveTheSameNumbersInBothDialects) {
  const auto& sqlite = detail::migrations();
  const auto& postgres = detail::postgres_migrations();
  ASSERT_EQ(sqlite.size(), postgres.size()) << "every migration needs sql/NNN_x.sql and sql/postgres/NNN_x.sql";
  for (std::size_t i = 0; i < sqlite.size(); ++i) EXPECT_EQ(sqlite[i].name, postgres[i].name);
  EXPECT_EQ(std::atoi(postgres.back().name.c_str()), schema_version());
}

TEST(StoreFactory, OpenStoreChoosesTheBackendFromTheDbString) {
  EXPECT_TRUE(is_postgres_url("postgresql://tava@127.0.0.1:5432/tava"));
  EXPECT_TRUE(is_postgres_url("postgres://tava@localhost/tava"));
  EXPECT_FALSE(is_postgres_url("out/tava.db"));
  EXPECT_FALSE(is_postgres_url("postgresql.db"));
  EXPECT_EQ(redacted("postgresql://tava:s3cret@db:5432/tava"), "postgresql://tava:***@db:5432/tava");
  EXPECT_EQ(redacted("postgresql://tava@db:5432/tava"), "postgresql://tava@db:5432/tava");
  // Nothing listens on port 1: a StoreError naming the URL without its password.
  try {
    open_store("postgresql://tava:s3cret@127.0.0.1:1/tava?connect_timeout=2");
    ADD_FAILURE() << "expected a StoreError";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("postgresql://tava:***@127.0.0.1:1/tava"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("s3cret"), std::string::npos) << e.what();
    EXPECT_EQ(e.exit_code(), 74);
  }
}

TEST(SqliteStore, AppliesMigrationsOnceAndReopens) {
  TempDb db;
  {
    auto store = open_sqlite_store(db.path());
    store->register_study("s", "definition");
  }
  auto store = open_sqlite_store(db.path());  // a second open applies nothing and keeps the data
  EXPECT_NO_THROW(store->register_study("s", "definition"));
  EXPECT_EQ(schema_version(), 10);
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.path().c_str(), &raw), SQLITE_OK);
  sqlite3_stmt* q = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(raw, "SELECT COUNT(*), MAX(version) FROM schema_migrations", -1, &q, nullptr),
            SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(q, 0), static_cast<int>(detail::migrations().size()));  // one row each
  EXPECT_EQ(sqlite3_column_int(q, 1), schema_version());
  sqlite3_finalize(q);
  ASSERT_EQ(sqlite3_prepare_v2(raw, "PRAGMA journal_mode", -1, &q, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(q), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(q, 0)), "wal");
  sqlite3_finalize(q);
  sqlite3_close(raw);
}

TEST(SqliteStore, MigratesADatabaseOfSchema1KeepingEveryRow) {
  TempDb db;
  {  // a database as the first release wrote it: schema 001 and a participant in the middle of a mission
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(db.path().c_str(), &raw), SQLITE_OK);
    const std::string v1 = detail::migrations().front().sql;
    const std::string rows =
        "CREATE TABLE schema_migrations (version INTEGER PRIMARY KEY, name TEXT NOT NULL, applied_at TEXT NOT NULL);"
        "INSERT INTO schema_migrations VALUES (1, '001_initial.sql', 'then');"
        "INSERT INTO studies VALUES ('s', 'definition', 'then');"
        "INSERT INTO participants (seq, id, study, token, recruitment, pilot, latin_row, step, mission, site, "
        "created_at, updated_at) VALUES (1, 'p00001', 's', 'tok', '{}', 0, 2, 'trust', 1, 2, 'then', 'then');"
        "INSERT INTO answers VALUES ('p00001', 'consent', '{\"accept\":true}', 'then');"
        "INSERT INTO missions VALUES ('p00001', 1, 'adaptive-learner', 7, 0.8, 0.6, NULL, 'then');"
        "INSERT INTO trials VALUES ('p00001', 1, 1, 0.25, 1, 0, 1, 812.5, 'then', 0.62, '{\"k\":1}', 'then');"
        "INSERT INTO trials VALUES ('p00001', 1, 2, 0.75, 0, 1, 0, NULL, 'then', NULL, NULL, NULL);"
        "INSERT INTO agents VALUES ('a1', 'atok', 's', 'x', 'non-learner', 0.5, '{}', 'then');"
        "INSERT INTO agent_sites VALUES ('a1', 1, 0.5, 1, 0, 0.7, '{}');";
    ASSERT_EQ(sqlite3_exec(raw, (v1 + rows).c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(raw);
    sqlite3_close(raw);
  }
  auto store = open_sqlite_store(db.path());
  const auto snap = store->snapshot("p00001");
  ASSERT_TRUE(snap.has_value());
  EXPECT_EQ(snap->participant.progress, (Progress{"trust", 1, 2}));
  ASSERT_EQ(snap->missions.size(), 1u);
  EXPECT_EQ(snap->missions[0].strategy, "adaptive-learner");
  ASSERT_EQ(snap->trials.size(), 2u);
  EXPECT_EQ(snap->trials[0].decision_ms, 812.5);
  EXPECT_EQ(snap->trials[0].trust_report, 0.62);
  EXPECT_EQ(snap->trials[0].record, "");  // not part of a snapshot
  EXPECT_EQ(store->trials("p00001")[0].record, "{\"k\":1}");
  EXPECT_EQ(snap->trials[1].after_scan, 0.75);
  EXPECT_FALSE(snap->trials[1].trust_report.has_value());
  EXPECT_EQ(store->answer("p00001", "consent"), "{\"accept\":true}");
  ASSERT_EQ(store->agent_sites("a1").size(), 1u);
  EXPECT_EQ(store->agent_sites("a1")[0].trust_report, 0.7);
  // the constraints came along: a second row for a site is refused, the stored one stays
  EXPECT_FALSE(store->put_choice({"p00001", 1, 2, 0.1, 1, 1, 1, std::nullopt, std::nullopt, ""}, {"trust", 1, 2}));
  EXPECT_EQ(store->trials("p00001")[1].after_scan, 0.75);
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.path().c_str(), &raw), SQLITE_OK);
  for (const char* table : {"trials", "answers", "agent_sites"}) {  // stored in primary-key order
    sqlite3_stmt* q = nullptr;
    EXPECT_NE(sqlite3_prepare_v2(raw, (std::string("SELECT rowid FROM ") + table).c_str(), -1, &q, nullptr), SQLITE_OK)
        << table << " still has a rowid";
    sqlite3_finalize(q);
  }
  sqlite3_close(raw);
}

// 007 (issue 23): a database of schema 6 in the middle of a site keeps every row; the participant has no tab
// and no tab conflicts yet, the stored site no wait; afterwards tabs, conflicts and waits are stored.
TEST(SqliteStore, Migration7KeepsTheRowsAndAddsTabsAndWaits) {
  TempDb db;
  {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(db.path().c_str(), &raw), SQLITE_OK);
    std::string sql =
        "CREATE TABLE schema_migrations (version INTEGER PRIMARY KEY, name TEXT NOT NULL, applied_at TEXT NOT NULL);";
    for (int i = 0; i < 6; ++i) {
      sql += detail::migrations()[static_cast<std::size_t>(i)].sql;
      sql += "INSERT INTO schema_migrations VALUES (" + std::to_string(i + 1) + ", 'm', 'then');";
    }
    sql +=
        "INSERT INTO studies VALUES ('s', 'definition', 'then');"
        "INSERT INTO participants (seq, id, study, token, recruitment, pilot, latin_row, step, mission, site, "
        "created_at, updated_at) VALUES (1, 'p00001', 's', 'tok', '{}', 0, 2, 'trust', 1, 1, 'then', 'then');"
        "INSERT INTO missions (participant, position, strategy, layout_seed, preference_health, initial_trust, "
        "started_at) VALUES ('p00001', 1, 'adaptive-learner', 7, 0.8, 0.6, 'then');"
        "INSERT INTO trials (participant, mission, site, after_scan, recommendation, action, threat, decision_ms, "
        "chosen_at) VALUES ('p00001', 1, 1, 0.25, 1, 1, 1, 812.5, 'then');";
    ASSERT_EQ(sqlite3_exec(raw, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(raw);
    sqlite3_close(raw);
  }
  auto store = open_sqlite_store(db.path());
  const auto snap = store->snapshot("p00001");
  ASSERT_TRUE(snap.has_value());
  EXPECT_EQ(snap->participant.progress, (Progress{"trust", 1, 1}));
  EXPECT_EQ(snap->participant.tab, "");
  EXPECT_EQ(snap->participant.tab_conflicts, 0);
  ASSERT_EQ(snap->trials.size(), 1u);
  EXPECT_EQ(snap->trials[0].decision_ms, 812.5);
  EXPECT_FALSE(snap->trials[0].wait_ends_ms.has_value()) << "a site stored before 007 has no wait";
  EXPECT_TRUE(store->set_tab("p00001", "t1"));
  EXPECT_FALSE(store->set_tab("p09999", "t1"));
  store->add_tab_conflict("p00001");
  EXPECT_EQ(store->participant("p00001")->tab, "t1");
  EXPECT_EQ(store->participant("p00001")->tab_conflicts, 1);
}

// 003 rewrites the recruitment keys of schema 2 ("prolific:<id>", "mturk:<id>") to the case-folded id; where
// two fold to the same id the first enrolled one gets it and the later ones keep their old key.
TEST(SqliteStore, Migration3FoldsRecruitmentKeysAndKeepsDuplicatesApart) {
  TempDb db;
  {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(db.path().c_str(), &raw), SQLITE_OK);
    std::string sql =
        "CREATE TABLE schema_migrations (version INTEGER PRIMARY KEY, name TEXT NOT NULL, applied_at TEXT NOT NULL);";
    for (int i = 0; i < 2; ++i) {
      sql += detail::migrations()[static_cast<std::size_t>(i)].sql;
      sql += "INSERT INTO schema_migrations VALUES (" + std::to_string(i + 1) + ", 'm', 'then');";
    }
    sql += "INSERT INTO studies VALUES ('s', 'definition', 'then');";
    int seq = 0;
    for (const char* key :
         {"'prolific:5F1E'", "'mturk:5f1e'", "'prolific: x '", "NULL", "'prolific:5f1e '", "'mturk:W9'"}) {
      ++seq;
      sql +=
          "INSERT INTO participants (seq, id, study, token, recruitment_key, recruitment, pilot, latin_row, step, "
          "created_at, updated_at) VALUES (" +
          std::to_string(seq) + ", 'p0000" + std::to_string(seq) + "', 's', 't" + std::to_string(seq) + "', " + key +
          ", '{}', 0, 0, 'consent', 'then', 'then');";
    }
    sql += "INSERT INTO agents VALUES ('a1', 'atok', 's', 'x', 'non-learner', 0.5, '{}', 'then');";
    ASSERT_EQ(sqlite3_exec(raw, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(raw);
    sqlite3_close(raw);
  }
  auto store = open_sqlite_store(db.path());
  const auto key = [&](const char* id) { return store->participant(id)->recruitment_key; };
  EXPECT_EQ(key("p00001"), "5f1e");
  EXPECT_EQ(key("p00002"), "mturk:5f1e");
  EXPECT_EQ(key("p00003"), "x");
  EXPECT_EQ(key("p00004"), std::nullopt);
  EXPECT_EQ(key("p00005"), "prolific:5f1e ");
  EXPECT_EQ(key("p00006"), "w9");
  EXPECT_FALSE(store->agent("a1")->credential.has_value());
  // The folded key is what the service looks up now: the first participant is found again.
  NewParticipant back = person("new", std::string("5f1e"));
  const auto found = store->enroll(back, 3, least_filled_row);
  EXPECT_FALSE(found.created);
  EXPECT_EQ(found.participant.id, "p00001");
}

TEST(SqliteStore, RefusesANewerSchema) {
  TempDb db;
  open_sqlite_store(db.path())->register_study("s", "definition");
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.path().c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "INSERT INTO schema_migrations VALUES (99, '099_future.sql', 'now')", nullptr, nullptr,
                         nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  EXPECT_THROW(open_sqlite_store(db.path()), StoreError);
}

TEST_P(Store, KeepsEachStudysVersionsStateAndOrigin) {
  auto store = open();
  const StoredStudy first = store->register_study("s", "v1");
  EXPECT_EQ(first.version, 1);
  EXPECT_EQ(first.state, "live");
  EXPECT_EQ(first.origin, "command_line");
  EXPECT_EQ(store->register_study("s", "v1").version, 1);  // the same definition: no new version
  const StoredStudy second = store->register_study("s", "v2", "admin", "draft");
  EXPECT_EQ(second.version, 2);
  EXPECT_EQ(second.definition, "v2");
  EXPECT_EQ(second.state, "live");  // origin and state are the first registration's
  EXPECT_EQ(second.origin, "command_line");
  EXPECT_EQ(store->register_study("t", "t1", "admin", "draft").state, "draft");
  EXPECT_TRUE(store->set_study_state("s", "paused"));
  EXPECT_FALSE(store->set_study_state("nope", "paused"));
  EXPECT_THROW(store->set_study_state("s", "sleeping"), StoreError);  // the CHECK of migration 008

  auto again = open();  // what a restart reads
  const auto versions = again->study_versions("s");
  ASSERT_EQ(versions.size(), 2u);
  EXPECT_EQ(versions[0].version, 1);
  EXPECT_EQ(versions[0].definition, "v1");
  EXPECT_EQ(versions[1].definition, "v2");
  EXPECT_TRUE(again->study_versions("nope").empty());
  const auto all = again->studies();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].id, "s");
  EXPECT_EQ(all[0].state, "paused");
  EXPECT_EQ(all[0].version, 2);
  EXPECT_EQ(all[1].id, "t");
  EXPECT_EQ(all[1].origin, "admin");

  NewParticipant p = person("tok-v");
  p.study_version = 2;
  EXPECT_EQ(again->enroll(p, 3, least_filled_row).participant.study_version, 2);
  EXPECT_EQ(store->participant_by_token("tok-v")->study_version, 2);
}

TEST_P(Store, EnrollsOnceByRecruitmentKeyAndBalancesRows) {
  auto store = open();
  store->register_study("s", "d");
  std::vector<int> rows;
  for (const char* token : {"t0", "t1", "t2", "t3", "t4", "t5"}) {
    rows.push_back(store->enroll(person(token), 3, least_filled_row).participant.latin_row);
  }
  EXPECT_EQ(rows, (std::vector<int>{0, 1, 2, 0, 1, 2}));
  const auto first = store->enroll(person("k1", "a"), 3, least_filled_row);
  EXPECT_TRUE(first.created);
  EXPECT_EQ(first.participant.id, "p00007");
  const auto again = store->enroll(person("k2", "a"), 3, least_filled_row);
  EXPECT_FALSE(again.created);
  EXPECT_EQ(again.participant.token, "k1");
  // Excluded and declined participants free their rows; pilots are balanced on their own.
  ASSERT_TRUE(store->set_excluded("p00002", true));                                   // row 1
  EXPECT_TRUE(store->put_answer("p00003", "consent", "{}", {}, {"declined", 0, 0}));  // row 2
  EXPECT_EQ(store->enroll(person("t8"), 3, least_filled_row).participant.latin_row, 1);
  EXPECT_EQ(store->enroll(person("t9"), 3, least_filled_row).participant.latin_row, 2);
  EXPECT_EQ(store->enroll(person("pilot", std::nullopt, true), 3, least_filled_row).participant.latin_row, 0);
  EXPECT_FALSE(store->set_excluded("nobody", true));
}

TEST_P(Store, TheStepsThatFreeARowAreTheCallersNotTheStores) {
  auto store = open();
  store->register_study("s", "d");
  const auto enroll = [&](const std::string& token, std::vector<std::string> free_steps) {
    NewParticipant p = person(token);
    p.free_steps = std::move(free_steps);
    return store->enroll(p, 2, least_filled_row).participant;
  };
  const auto a = enroll("t0", {});  // row 0
  ASSERT_TRUE(store->put_answer(a.id, "consent", "{}", {}, {"declined", 0, 0}));
  // No free steps: a participant at "declined" keeps the row like any other.
  EXPECT_EQ(enroll("t1", {}).latin_row, 1);
  const auto c = enroll("t2", {"withdrawn"});  // rows 0 and 1 taken once each: row 0
  EXPECT_EQ(c.latin_row, 0);
  ASSERT_TRUE(store->put_answer(c.id, "withdrawal", "{}", {}, {"withdrawn", 0, 0}));
  // "withdrawn" frees, "declined" does not: row 0 holds one, row 1 one → row 0.
  EXPECT_EQ(enroll("t3", {"withdrawn"}).latin_row, 0);
  // Both free: row 0 holds t3 only, row 1 holds t1 → row 0 again (the lowest among ties).
  EXPECT_EQ(enroll("t4", {"withdrawn", "declined"}).latin_row, 0);
  // Now row 0 holds t3 and t4, row 1 t1 → row 1.
  EXPECT_EQ(enroll("t5", {"withdrawn", "declined"}).latin_row, 1);
}

TEST_P(Store, ListsParticipantsEnrolledAfterASequenceNumberAndReadsASnapshot) {
  auto store = open();
  store->register_study("s", "d");
  store->register_study("other", "d");
  for (const char* token : {"t1", "t2", "t3"}) store->enroll(person(token), 3, least_filled_row);
  auto elsewhere = person("o1");
  elsewhere.study = "other";
  store->enroll(elsewhere, 3, least_filled_row);  // seq 4, another study
  store->enroll(person("t5"), 3, least_filled_row);
  const auto all = store->participants("s");
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[0].seq, 1);
  EXPECT_EQ(all[3].seq, 5);
  EXPECT_EQ(all[3].id, "p00005");
  const auto after = store->participants("s", 2);
  ASSERT_EQ(after.size(), 2u);
  EXPECT_EQ(after[0].token, "t3");
  EXPECT_EQ(after[1].token, "t5");
  EXPECT_TRUE(store->participants("s", 5).empty());

  // snapshot: the participant with their missions and trials, as the three single reads give them
  const auto p = all[0];
  ASSERT_TRUE(store->start_mission({p.id, 1, "non-learner", 9, 0.7, 0.4, "", {}}, {}, {"site", 1, 1}));
  ASSERT_TRUE(store->put_choice({p.id, 1, 1, 0.3, 1, 0, 1, 500.0, std::nullopt, ""}, {"trust", 1, 1}));
  ASSERT_TRUE(store->put_trust_report(p.id, 1, 1, 0.66, "{}", std::nullopt, {"site", 1, 2}));
  ASSERT_TRUE(store->put_choice({p.id, 1, 2, 0.8, 0, 1, 0, std::nullopt, std::nullopt, ""}, {"trust", 1, 2}));
  const auto snap = store->snapshot(p.id);
  ASSERT_TRUE(snap.has_value());
  EXPECT_EQ(snap->participant.progress, (Progress{"trust", 1, 2}));
  EXPECT_EQ(snap->participant.token, "t1");
  ASSERT_EQ(snap->missions.size(), 1u);
  EXPECT_EQ(snap->missions[0].layout_seed, 9u);
  ASSERT_EQ(snap->trials.size(), 2u);
  EXPECT_EQ(snap->trials[0].trust_report, 0.66);
  EXPECT_EQ(snap->trials[1].after_scan, 0.8);
  EXPECT_FALSE(snap->trials[1].trust_report.has_value());
  EXPECT_EQ(snap->trials.size(), store->trials(p.id).size());
  EXPECT_FALSE(store->snapshot("p09999").has_value());
}

// Migration 007: the newest tab of a participant, the answers refused from older ones, a site's wait end.
TEST_P(Store, KeepsTabsConflictsAndWaits) {
  auto store = open();
  store->register_study("s", "d");
  const auto p = store->enroll(person("tok"), 3, least_filled_row).participant;
  EXPECT_EQ(p.tab, "");
  ASSERT_TRUE(store->set_tab(p.id, "tab-a"));
  ASSERT_TRUE(store->set_tab(p.id, "tab-b"));  // the newest replaces the older
  store->add_tab_conflict(p.id);
  store->add_tab_conflict(p.id);
  const auto again = store->participant_by_token("tok");
  EXPECT_EQ(again->tab, "tab-b");
  EXPECT_EQ(again->tab_conflicts, 2);
  EXPECT_EQ(store->participants("s").at(0).tab_conflicts, 2);
  ASSERT_TRUE(store->start_mission({p.id, 1, "aligned", 7, 0.5, 0.6, "", {}}, {}, {"site", 1, 1}));
  TrialRecord t{p.id, 1, 1, 0.3, 1, 1, 1, 500.0, std::nullopt, ""};
  t.wait_ends_ms = 1'766'000'000'123;  // ms since the epoch, beyond 32 bits
  ASSERT_TRUE(store->put_choice(t, {"trust", 1, 1}));
  ASSERT_TRUE(store->put_choice({p.id, 1, 2, 0.3, 1, 0, 1, 20.0, std::nullopt, ""}, {"trust", 1, 2}));
  EXPECT_EQ(store->snapshot(p.id)->trials.at(0).wait_ends_ms, 1'766'000'000'123);
  EXPECT_EQ(store->trials(p.id).at(0).wait_ends_ms, 1'766'000'000'123);
  EXPECT_FALSE(store->trials(p.id).at(1).wait_ends_ms.has_value());
  const auto times = store->trial_times("s");
  ASSERT_EQ(times.size(), 2u);
  EXPECT_EQ(times[0].decision_ms, 500.0);
  EXPECT_EQ(times[1].decision_ms, 20.0);
}

// Migration 009: a time-out frees the participant's row (at the next enrolment, in its transaction), is stored,
// and only a participant at one of the rule's steps, not excluded, silent before its bound is timed out; restore
// keeps the row; the source is stored.
TEST_P(Store, TimesOutSilentParticipantsAndRestoresThem) {
  auto store = open();
  store->register_study("s", "d");
  const std::int64_t t0 = 1'800'000'000'000;
  const TimeOutRule none{{"consent", "demographics"}, t0, t0 - 1};
  auto a = person("tok-a");
  a.active_ms = t0, a.source = "loadtest";
  const auto first = store->enroll(a, 3, least_filled_row).participant;
  EXPECT_EQ(first.latin_row, 0);
  EXPECT_EQ(first.active_ms, t0);
  EXPECT_EQ(first.source, "loadtest");
  auto b = person("tok-b");
  b.active_ms = t0 + 10, b.time_out = none;
  EXPECT_EQ(store->enroll(b, 3, least_filled_row).participant.latin_row, 1) << "nobody silent yet";
  EXPECT_EQ(store->participant(first.id)->source, "loadtest");
  EXPECT_EQ(store->participant_by_token("tok-b")->source, "human");

  // A rule whose steps do not hold the participant, or whose bound is before their activity: nobody.
  EXPECT_EQ(store->time_out("s", {{"site"}, t0 + 100, t0 + 50}), 0);
  EXPECT_EQ(store->time_out("s", {{"consent"}, t0 + 100, t0}), 0);
  EXPECT_EQ(store->time_out("other-study", {{"consent"}, t0 + 100, t0 + 50}), 0);
  ASSERT_TRUE(store->set_active(first.id, t0 + 20));
  auto c = person("tok-c");
  c.active_ms = t0 + 100, c.time_out = TimeOutRule{{"consent"}, t0 + 100, t0 + 15};  // b silent since t0 + 10
  const auto third = store->enroll(c, 3, least_filled_row).participant;
  EXPECT_EQ(third.latin_row, 1) << "b's freed row";
  const auto b_now = store->participant_by_token("tok-b");
  EXPECT_EQ(b_now->timed_out_ms, t0 + 100);
  EXPECT_FALSE(store->participant(first.id)->timed_out_ms.has_value()) << "active since t0 + 20";

  EXPECT_FALSE(store->restore(first.id, t0 + 200)) << "not timed out";
  ASSERT_TRUE(store->restore(b_now->id, t0 + 200));
  const auto restored = store->participant(b_now->id);
  EXPECT_FALSE(restored->timed_out_ms.has_value());
  EXPECT_EQ(restored->active_ms, t0 + 200);
  EXPECT_EQ(restored->latin_row, 1) << "the row kept";
  auto d = person("tok-d");
  d.active_ms = t0 + 300;
  EXPECT_EQ(store->enroll(d, 3, least_filled_row).participant.latin_row, 2) << "rows 0 and 1 are held (b and c)";
  // An excluded participant is never timed out; one participant alone.
  ASSERT_TRUE(store->set_excluded(first.id, true));
  EXPECT_EQ(store->time_out("s", {{"consent"}, t0 + 400, t0 + 400}, first.id), 0);
  EXPECT_EQ(store->time_out("s", {{"consent"}, t0 + 400, t0 + 400}, third.id), 1);
  EXPECT_EQ(store->participant(third.id)->timed_out_ms, t0 + 400);
  EXPECT_FALSE(store->participant(restored->id)->timed_out_ms.has_value()) << "only the one named";
}

// Migration 006: the m stated weights of a mission (NULL for the paper's [w, 1 − w]) and actions beyond 0/1.
TEST_P(Store, KeepsTheStatedWeightsAndActionsOfAnyTask) {
  auto store = open();
  store->register_study("s", "d");
  const auto p = store->enroll(person("tok"), 3, least_filled_row).participant;
  ASSERT_TRUE(store->start_mission({p.id, 1, "aligned", 7, 0.5, 0.6, "", {0.5, 0.3, 0.2}}, {}, {"site", 1, 1}));
  ASSERT_TRUE(store->put_choice({p.id, 1, 1, 0.3, 2, 2, 1, 500.0, std::nullopt, ""}, {"trust", 1, 1}));
  ASSERT_TRUE(store->start_mission({p.id, 2, "aligned", 8, 0.7, 0.6, "", {0.7, 1.0 - 0.7}}, {}, {"site", 2, 1}));
  ASSERT_TRUE(store->start_mission({p.id, 3, "aligned", 9, 0.1, 0.6, "", {}}, {}, {"site", 3, 1}));
  const auto missions = store->missions(p.id);
  ASSERT_EQ(missions.size(), 3u);
  EXPECT_EQ(missions[0].preference_weights, (std::vector<double>{0.5, 0.3, 0.2}));
  EXPECT_EQ(missions[1].preference_weights, (std::vector<double>{0.7, 1.0 - 0.7}));
  EXPECT_EQ(missions[2].preference_weights, (std::vector<double>{0.1, 1.0 - 0.1})) << "none given: the paper's";
  const auto trials = store->trials(p.id);
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_EQ(trials[0].action, 2);
  EXPECT_EQ(trials[0].recommendation, 2);
  EXPECT_EQ(store->snapshot(p.id)->missions[0].preference_weights, missions[0].preference_weights);
}

TEST_P(Store, WritesOnceAndIsVisibleToAnotherConnection) {
  auto store = open();
  store->register_study("s", "d");
  const auto p = store->enroll(person("tok"), 3, least_filled_row).participant;
  EXPECT_TRUE(store->put_answer(p.id, "consent", R"({"accept":true})", {}, {"demographics", 0, 0}));
  EXPECT_FALSE(store->put_answer(p.id, "consent", R"({"accept":false})", {}, {"declined", 0, 0}));
  EXPECT_EQ(*store->answer(p.id, "consent"), R"({"accept":true})");
  EXPECT_EQ(store->participant(p.id)->progress, (Progress{"demographics", 0, 0}));

  EXPECT_TRUE(store->start_mission({p.id, 1, "non-learner", 101, 0.7, 0.6, "", {}},
                                   {{p.id, 1, "preference", "health", "0.7"}, {p.id, 1, "mood", "calm", "4", 2}},
                                   {"site", 1, 1}));
  EXPECT_FALSE(store->start_mission({p.id, 1, "non-learner", 101, 0.2, 0.2, "", {}}, {}, {"site", 1, 1}));
  TrialRecord t{p.id, 1, 1, 0.3, 1, 0, 1, 812.0, std::nullopt, ""};
  EXPECT_TRUE(store->put_choice(t, {"trust", 1, 1}));
  t.action = 1;
  EXPECT_FALSE(store->put_choice(t, {"trust", 1, 1}));
  EXPECT_TRUE(store->put_trust_report(p.id, 1, 1, 0.62, R"({"x":1})", std::nullopt, {"site", 1, 2}));
  EXPECT_FALSE(store->put_trust_report(p.id, 1, 1, 0.10, R"({"x":2})", std::nullopt, {"site", 1, 2}));
  EXPECT_FALSE(store->put_trust_report(p.id, 1, 2, 0.10, "{}", std::nullopt, {"site", 1, 3}));  // no choice yet

  auto other = open();  // a second connection sees every committed write
  const auto trials = other->trials(p.id);
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_EQ(trials[0].action, 0);
  EXPECT_EQ(*trials[0].trust_report, 0.62);
  EXPECT_EQ(*trials[0].decision_ms, 812.0);
  EXPECT_EQ(trials[0].record, R"({"x":1})");
  EXPECT_EQ(other->missions(p.id).at(0).preference_health, 0.7);
  const auto items = other->questionnaire_items(p.id);
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].position, 0);  // not recorded
  EXPECT_EQ(items[1].item, "calm");
  EXPECT_EQ(items[1].response, "4");
  EXPECT_EQ(items[1].position, 2);  // the place it was shown at
  EXPECT_EQ(other->participant_by_token("tok")->progress, (Progress{"site", 1, 2}));
}

TEST_P(Store, AgentSitesAreWrittenOnce) {
  auto store = open();
  store->register_study("s", "d");
  EXPECT_EQ(store->create_agent({"a1", "secret", "s", "unity-7", "adaptive-learner", 0.7, "{}", std::nullopt}, 0),
            AgentCreation::created);
  EXPECT_TRUE(store->put_agent_scan("a1", 1, 0.25));
  EXPECT_FALSE(store->put_agent_scan("a1", 1, 0.9));
  EXPECT_TRUE(store->put_agent_outcome("a1", 1, 1, 0, 0.8, "{}"));
  EXPECT_FALSE(store->put_agent_outcome("a1", 1, 0, 1, 0.1, "{}"));
  const auto sites = store->agent_sites("a1");
  ASSERT_EQ(sites.size(), 1u);
  EXPECT_EQ(sites[0].after_scan, 0.25);
  EXPECT_EQ(*sites[0].action, 1);
  EXPECT_EQ(store->agent("a1")->participant, "unity-7");
  EXPECT_FALSE(store->agent("a2").has_value());
}

// 010: accounts (a name once), sessions (ended with their account's password change or removal, expired ones
// deleted when the next is added; kept across a reopen) and the audit log (in order, paged).
TEST_P(Store, AccountsSessionsAndTheAuditLogAreStored) {
  auto store = open();
  AccountRecord a;
  a.name = "olga", a.role = "owner", a.password_hash = "$argon2id$x", a.must_change = true;
  EXPECT_TRUE(store->add_account(a));
  a.role = "viewer";
  EXPECT_FALSE(store->add_account(a)) << "a name once";
  EXPECT_EQ(store->account("olga")->role, "owner");
  AccountRecord b = a;
  b.name = "ben", b.role = "researcher";
  EXPECT_TRUE(store->add_account(b));
  ASSERT_EQ(store->accounts().size(), 2u);
  EXPECT_EQ(store->accounts()[0].name, "ben") << "by name";
  EXPECT_FALSE(store->accounts()[0].created_at.empty());

  store->add_admin_session({"h1", "olga", 5000, ""}, 1000);
  store->add_admin_session({"h2", "olga", 5000, ""}, 1000);
  store->add_admin_session({"h3", std::nullopt, 900, ""}, 800);
  store->add_admin_session({"h4", "ben", 9000, ""}, 1000);  // h3 has expired at 1000: deleted
  EXPECT_FALSE(store->admin_session("h3").has_value());
  ASSERT_TRUE(store->admin_session("h1").has_value());
  EXPECT_EQ(store->admin_session("h1")->account, "olga");
  EXPECT_EQ(store->admin_session("h1")->expires_ms, 5000);
  EXPECT_TRUE(store->set_password("olga", "$argon2id$y", false));
  EXPECT_FALSE(store->set_password("nobody", "$argon2id$y", false));
  EXPECT_FALSE(store->admin_session("h1").has_value()) << "a new password ends the sessions";
  EXPECT_FALSE(store->admin_session("h2").has_value());
  EXPECT_FALSE(store->account("olga")->must_change);
  EXPECT_EQ(store->account("olga")->password_hash, "$argon2id$y");
  store->append_audit({0, "", "olga", "127.0.0.2", "POST /api/admin/x", "{}", 200});
  store->append_audit({0, "", "ben", "127.0.0.3", "POST /api/admin/y", "", 403});
  store.reset();

  store = open();
  EXPECT_TRUE(store->admin_session("h4").has_value()) << "sessions survive a restart";
  EXPECT_TRUE(store->remove_account("ben"));
  EXPECT_FALSE(store->remove_account("ben"));
  EXPECT_FALSE(store->admin_session("h4").has_value()) << "a removal ends the sessions";
  const auto log = store->audit(0, 10);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0].actor, "olga");
  EXPECT_EQ(log[1].status, 403);
  EXPECT_GT(log[1].seq, log[0].seq);
  EXPECT_FALSE(log[0].at.empty());
  EXPECT_EQ(store->audit(log[0].seq, 10).size(), 1u);
  ASSERT_EQ(store->audit(0, 1).size(), 1u);
  EXPECT_EQ(store->audit(0, 1)[0].actor, "ben") << "the newest within the limit";
}

TEST_P(Store, CredentialsAreStoredOnceAndCapTheAgentsTheyMake) {
  auto store = open();
  store->register_study("s", "d");
  CredentialRecord key;
  key.id = "k-1", key.kind = "agent_key", key.study = "s", key.hash = std::string(64, 'a'), key.origin = "command_line";
  key.label = "first", key.max_agents = 2;
  const auto stored = store->put_credential(key);
  EXPECT_EQ(stored.id, "k-1");
  EXPECT_FALSE(stored.created_at.empty());
  // The same hash again (the next start of a server): label and caps updated, id and revocation kept.
  CredentialRecord again = key;
  again.id = "k-other", again.label = "renamed", again.max_agents = 3, again.max_sites = 7;
  EXPECT_EQ(store->put_credential(again).id, "k-1");
  CredentialRecord link;
  link.id = "l-1", link.kind = "pilot_link", link.study = "s", link.hash = std::string(64, 'b'), link.origin = "admin";
  link.label = "lab";
  store->put_credential(link);
  auto keys = store->credentials("s", "agent_key");
  ASSERT_EQ(keys.size(), 1u);
  EXPECT_EQ(keys[0].label, "renamed");
  EXPECT_EQ(keys[0].max_agents, 3);
  EXPECT_EQ(keys[0].max_sites, 7);
  EXPECT_EQ(keys[0].uses, 0);
  EXPECT_FALSE(keys[0].revoked_at.has_value());

  const auto agent = [](const std::string& id) {
    return AgentRecord{id, "tok-" + id, "s", "x", "non-learner", 0.5, "{}", std::string("k-1")};
  };
  EXPECT_EQ(store->create_agent(agent("a1"), 2), AgentCreation::created);
  EXPECT_EQ(store->create_agent(agent("a2"), 2), AgentCreation::created);
  EXPECT_EQ(store->create_agent(agent("a3"), 2), AgentCreation::at_cap);
  EXPECT_FALSE(store->agent("a3").has_value());
  EXPECT_EQ(store->agent("a1")->credential, "k-1");
  EXPECT_EQ(store->credentials("s", "agent_key")[0].uses, 2);
  EXPECT_TRUE(store->revoke_credential("s", "k-1"));
  EXPECT_EQ(store->create_agent(agent("a4"), 10), AgentCreation::revoked);
  EXPECT_EQ(store->put_credential(again).revoked_at.has_value(), true) << "a restart does not un-revoke";
  EXPECT_FALSE(store->revoke_credential("other-study", "k-1"));
  EXPECT_FALSE(store->revoke_credential("s", "k-none"));
  AgentRecord unknown = agent("a5");
  unknown.credential = "k-none";
  EXPECT_EQ(store->create_agent(unknown, 10), AgentCreation::revoked);

  // A pilot participant records its link.
  NewParticipant pilot = person("pt", std::nullopt, true);
  pilot.credential = "l-1";
  store->enroll(pilot, 3, least_filled_row);
  EXPECT_EQ(store->credentials("s", "pilot_link")[0].uses, 1);
}

TEST_P(Store, ReadsTheTimesOfAnswersAndCompletions) {
  auto store = open();
  store->register_study("s", "d");
  const auto p = store->enroll(person("tok"), 3, least_filled_row).participant;
  ASSERT_TRUE(store->start_mission({p.id, 1, "non-learner", 7, 0.5, 0.5, "", {}}, {}, {"site", 1, 1}));
  ASSERT_TRUE(store->put_choice({p.id, 1, 1, 0.2, 0, 0, 0, std::nullopt, std::nullopt, ""}, {"trust", 1, 1}));
  ASSERT_TRUE(store->put_trust_report(p.id, 1, 1, 0.5, "{}", std::nullopt, {"site", 1, 2}));
  ASSERT_TRUE(store->put_choice({p.id, 1, 2, 0.2, 0, 0, 0, std::nullopt, std::nullopt, ""}, {"trust", 1, 2}));
  const auto times = store->trial_times("s");
  ASSERT_EQ(times.size(), 2u);
  EXPECT_EQ(times[0].site, 1);
  EXPECT_EQ(times[0].chosen_at.size(), 24u) << times[0].chosen_at;  // 2026-12-13T07:40:12.345Z
  EXPECT_EQ(times[0].chosen_at.back(), 'Z');
  ASSERT_TRUE(times[0].reported_at.has_value());
  EXPECT_GE(*times[0].reported_at, times[0].chosen_at);
  EXPECT_FALSE(times[1].reported_at.has_value());
  EXPECT_TRUE(store->answer_times("s", "complete").empty());
  ASSERT_TRUE(store->put_answer(p.id, "complete", "{}", {}, {"done", 0, 0}));
  EXPECT_EQ(store->answer_times("s", "complete").count(p.id), 1u);
  EXPECT_TRUE(store->answer_times("s", "consent").empty());
  EXPECT_TRUE(store->trial_times("other").empty());
}

// The events stream: appended in order (seq 1, 2, … per participant), a batch all or nothing under the cap,
// a once-only event stored once, read per participant and for the whole study in enrolment order.
TEST_P(Store, AppendsEventsInOrderUnderTheCapAndOnce) {
  auto store = open();
  store->register_study("s", "d");
  store->register_study("t", "d");
  const auto p = store->enroll(person("tok1"), 3, least_filled_row).participant;
  const auto q = store->enroll(person("tok2"), 3, least_filled_row).participant;
  NewParticipant other = person("tok3");
  other.study = "t";
  const auto r = store->enroll(other, 3, least_filled_row).participant;
  const auto event = [](const std::string& who, const std::string& name, std::optional<double> client_ms, int m, int i,
                        const std::string& detail) {
    EventRecord e;
    e.participant = who, e.event = name, e.client_ms = client_ms, e.mission = m, e.site = i, e.detail = detail;
    return e;
  };
  ASSERT_TRUE(store->append_events(
      p.id, {event(p.id, "load", 1.7e12, 0, 0, R"({"device":"desktop"})"), event(p.id, "page", 1.7e12 + 5, 0, 0, "{}")},
      4));
  ASSERT_TRUE(store->append_events(q.id, {event(q.id, "hidden", 12.5, 1, 2, "{}")}));
  ASSERT_TRUE(store->append_event_once(event(p.id, "shown", std::nullopt, 1, 1, "{}")));
  EXPECT_FALSE(store->append_event_once(event(p.id, "shown", std::nullopt, 1, 1, R"({"again":1})")))
      << "the same event, mission and site is stored once";
  EXPECT_TRUE(store->append_event_once(event(p.id, "shown", std::nullopt, 1, 2, "{}"))) << "another site";
  EXPECT_FALSE(
      store->append_events(p.id, {event(p.id, "page", 1.0, 0, 0, "{}"), event(p.id, "page", 2.0, 0, 0, "{}")}, 5))
      << "4 stored + 2 > the cap of 5: nothing stored";
  EXPECT_TRUE(store->append_events(p.id, {event(p.id, "page", 3.0, 0, 0, "{}")}, 5)) << "4 + 1 = the cap";
  EXPECT_TRUE(store->append_events(p.id, {}, 5)) << "an empty batch at the cap stores nothing and is fine";
  EXPECT_THROW(store->append_events("p99999", {event("p99999", "page", 1.0, 0, 0, "{}")}), StoreError);

  const auto mine = store->events(p.id);
  ASSERT_EQ(mine.size(), 5u);
  for (std::size_t k = 0; k < mine.size(); ++k) {
    EXPECT_EQ(mine[k].seq, static_cast<std::int64_t>(k + 1));
    EXPECT_EQ(mine[k].participant, p.id);
    EXPECT_EQ(mine[k].at.size(), 24u) << mine[k].at;  // 2026-12-13T07:40:12.345Z
  }
  EXPECT_EQ(mine[0].event, "load");
  EXPECT_EQ(mine[0].detail, R"({"device":"desktop"})");
  EXPECT_EQ(mine[0].client_ms, 1.7e12);
  EXPECT_EQ(mine[1].client_ms, 1.7e12 + 5);
  EXPECT_EQ(mine[2].event, "shown");
  EXPECT_EQ(mine[2].detail, "{}");
  EXPECT_FALSE(mine[2].client_ms.has_value());
  EXPECT_EQ(mine[2].mission, 1);
  EXPECT_EQ(mine[2].site, 1);
  EXPECT_EQ(mine[3].site, 2);
  EXPECT_EQ(mine[4].client_ms, 3.0);
  EXPECT_GE(mine[4].at, mine[0].at);

  const auto all = store->study_events("s");
  ASSERT_EQ(all.size(), 6u);
  EXPECT_EQ(all[4], mine[4]);
  EXPECT_EQ(all[5].participant, q.id);
  EXPECT_EQ(all[5].seq, 1);
  EXPECT_EQ(all[5].event, "hidden");
  EXPECT_TRUE(store->study_events("t").empty()) << r.id << " has no events";
  EXPECT_TRUE(store->events(r.id).empty());
}

// ---- PostgreSQL only: migrations, and several connections (as several `tava serve` processes) at once ----

class PostgresStore : public Store {};
INSTANTIATE_TEST_SUITE_P(Backends, PostgresStore, ::testing::Values(Backend::postgres), backend_param_name);

TEST_P(PostgresStore, Migration3FoldsRecruitmentKeysAndKeepsDuplicatesApart) {
  db_->sql([](pqxx::work& tx) {  // a database at schema 2, as the earlier releases left it
    tx.exec(
        "CREATE TABLE schema_migrations (version INTEGER PRIMARY KEY, name TEXT NOT NULL, applied_at TEXT NOT NULL)");
    for (int i = 0; i < 2; ++i) {
      tx.exec(detail::postgres_migrations()[static_cast<std::size_t>(i)].sql);
      tx.exec("INSERT INTO schema_migrations VALUES (" + std::to_string(i + 1) + ", 'm', 'then')");
    }
    tx.exec("INSERT INTO studies VALUES ('s', 'definition', 'then')");
    int seq = 0;
    for (const char* key : {"'prolific:5F1E'", "'mturk:5f1e'", "'prolific: x '", "NULL", "'mturk:W9'"}) {
      ++seq;
      tx.exec(
          "INSERT INTO participants (seq, id, study, token, recruitment_key, recruitment, pilot, latin_row, step, "
          "created_at, updated_at) VALUES (" +
          std::to_string(seq) + ", 'p0000" + std::to_string(seq) + "', 's', 't" + std::to_string(seq) + "', " + key +
          ", '{}', 0, 0, 'consent', 'then', 'then')");
    }
  });
  auto store = open();
  const auto key = [&](const char* id) { return store->participant(id)->recruitment_key; };
  EXPECT_EQ(key("p00001"), "5f1e");
  EXPECT_EQ(key("p00002"), "mturk:5f1e");
  EXPECT_EQ(key("p00003"), "x");
  EXPECT_EQ(key("p00004"), std::nullopt);
  EXPECT_EQ(key("p00005"), "w9");
  EXPECT_EQ(store->enroll(person("new", std::string("5f1e")), 3, least_filled_row).participant.id, "p00001");
}

TEST_P(PostgresStore, AppliesMigrationsOnceAndRefusesANewerSchema) {
  {
    auto store = open();
    store->register_study("s", "definition");
  }
  auto again = open();  // a second open applies nothing and keeps the data
  EXPECT_EQ(again->register_study("s", "definition").version, 1);
  db_->sql([](pqxx::work& tx) {
    const auto r = tx.exec("SELECT COUNT(*), MAX(version), MIN(name) FROM schema_migrations");
    EXPECT_EQ(r[0][0].as<std::size_t>(), detail::postgres_migrations().size());  // one row each
    EXPECT_EQ(r[0][1].as<int>(), schema_version());
    EXPECT_EQ(r[0][2].as<std::string>(), "001_initial.sql");
    // Doubles are 8 bytes (PostgreSQL's REAL would be 4).
    EXPECT_EQ(tx.exec("SELECT data_type FROM information_schema.columns WHERE table_schema = current_schema() AND "
                      "table_name = 'trials' AND column_name = 'trust_report'")[0][0]
                  .as<std::string>(),
              "double precision");
    tx.exec("INSERT INTO schema_migrations VALUES (99, '099_future.sql', 'now')");
  });
  EXPECT_THROW(open(), StoreError);
}

TEST_P(PostgresStore, ServersStartingAtOnceMigrateOnce) {
  std::vector<std::thread> threads;
  std::atomic<int> failures{0};
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&] {
      try {
        open()->register_study("s", "d");
      } catch (const std::exception& e) {
        ADD_FAILURE() << e.what();
        ++failures;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);
  db_->sql([](pqxx::work& tx) {
    EXPECT_EQ(tx.exec("SELECT COUNT(*) FROM schema_migrations")[0][0].as<std::size_t>(),
              detail::postgres_migrations().size());
  });
}

TEST_P(PostgresStore, DoublesComeBackBitIdentical) {
  auto store = open();
  store->register_study("s", "d");
  const auto p = store->enroll(person("tok"), 3, least_filled_row).participant;
  const double scan = 0.1 + 0.2, report = 1.0 / 3.0, ms = 1e-300;
  ASSERT_TRUE(store->start_mission({p.id, 1, "non-learner", 0xFFFFFFFFFFFFFFF1ull, 2.0 / 7.0, 0.6, "", {}}, {},
                                   {"site", 1, 1}));
  ASSERT_TRUE(store->put_choice({p.id, 1, 1, scan, 1, 0, 1, ms, std::nullopt, ""}, {"trust", 1, 1}));
  ASSERT_TRUE(store->put_trust_report(p.id, 1, 1, report, "{}", std::nullopt, {"site", 1, 2}));
  const auto t = open()->trials(p.id).at(0);
  EXPECT_EQ(t.after_scan, scan);
  EXPECT_EQ(*t.trust_report, report);
  EXPECT_EQ(*t.decision_ms, ms);
  const auto m = store->missions(p.id).at(0);
  EXPECT_EQ(m.layout_seed, 0xFFFFFFFFFFFFFFF1ull);
  EXPECT_EQ(m.preference_health, 2.0 / 7.0);
  const auto snap = open()->snapshot(p.id);  // the same values through the JSON of the one-statement read
  ASSERT_TRUE(snap.has_value());
  EXPECT_EQ(snap->trials.at(0).after_scan, scan);
  EXPECT_EQ(*snap->trials.at(0).trust_report, report);
  EXPECT_EQ(*snap->trials.at(0).decision_ms, ms);
  EXPECT_EQ(snap->trials.at(0).record, "");  // not part of a snapshot
  EXPECT_EQ(snap->missions.at(0).layout_seed, 0xFFFFFFFFFFFFFFF1ull);
  EXPECT_EQ(snap->missions.at(0).preference_health, 2.0 / 7.0);
  EXPECT_EQ(snap->missions.at(0).measures, "");
}

// 8 connections enrol 15 participants each at the same moment: rows stay exactly balanced, every participant
// number is given once, and one recruitment id sent through every connection at once makes one participant.
TEST_P(PostgresStore, ConcurrentEnrolmentsFromManyConnectionsStayBalanced) {
  open()->register_study("s", "d");
  constexpr int kConnections = 8, kEach = 15;
  std::vector<std::unique_ptr<TrialStore>> stores;
  for (int i = 0; i < kConnections; ++i) stores.push_back(open());
  std::atomic<int> ready{0};
  std::vector<std::vector<std::string>> ids(kConnections);
  std::vector<std::string> same_key_ids(kConnections);
  std::vector<std::thread> threads;
  for (int c = 0; c < kConnections; ++c) {
    threads.emplace_back([&, c] {
      ++ready;
      while (ready.load() < kConnections) std::this_thread::yield();
      for (int i = 0; i < kEach; ++i) {
        std::string token = "t";
        token.append(std::to_string(c)).append("-").append(std::to_string(i));
        ids[c].push_back(stores[c]->enroll(person(token), 3, least_filled_row).participant.id);
      }
      std::string token = "k";
      token.append(std::to_string(c));
      same_key_ids[c] = stores[c]->enroll(person(token, "prolific:SAME"), 3, least_filled_row).participant.id;
    });
  }
  for (auto& t : threads) t.join();
  std::set<std::string> all;
  for (const auto& v : ids) all.insert(v.begin(), v.end());
  EXPECT_EQ(all.size(), static_cast<std::size_t>(kConnections * kEach)) << "a participant number was given twice";
  EXPECT_EQ(std::set<std::string>(same_key_ids.begin(), same_key_ids.end()).size(), 1u);
  std::vector<int> counts(3, 0);
  const auto list = open()->participants("s");
  EXPECT_EQ(list.size(), static_cast<std::size_t>(kConnections * kEach + 1));
  for (const auto& p : list) ++counts.at(static_cast<std::size_t>(p.latin_row));
  // 121 participants over 3 rows: 41, 40, 40.
  EXPECT_EQ(counts, (std::vector<int>{41, 40, 40}));
  for (std::size_t i = 0; i < list.size(); ++i) {
    char expected[32];
    std::snprintf(expected, sizeof expected, "p%05zu", i + 1);
    EXPECT_EQ(list[i].id, expected);
    // In enrolment order the rows cycle 0, 1, 2, …: each enrolment saw every earlier one.
    EXPECT_EQ(list[i].latin_row, static_cast<int>(i % 3)) << list[i].id;
  }
}

// The same answer sent through two connections at once: exactly one is stored, the other is told so.
TEST_P(PostgresStore, ConcurrentRepeatsOfOneAnswerStoreItOnce) {
  auto a = open(), b = open();
  a->register_study("s", "d");
  const auto p = a->enroll(person("tok"), 3, least_filled_row).participant;
  ASSERT_TRUE(a->start_mission({p.id, 1, "non-learner", 101, 0.7, 0.6, "", {}}, {}, {"site", 1, 1}));
  for (int site = 1; site <= 20; ++site) {
    std::atomic<int> inserted{0}, reported{0};
    std::thread ta([&] {
      inserted += a->put_choice({p.id, 1, site, 0.3, 1, 0, 1, 10.0, std::nullopt, ""}, {"trust", 1, site});
      reported += a->put_trust_report(p.id, 1, site, 0.25, "{\"by\":\"a\"}", std::nullopt, {"site", 1, site + 1});
    });
    std::thread tb([&] {
      inserted += b->put_choice({p.id, 1, site, 0.3, 1, 1, 1, 20.0, std::nullopt, ""}, {"trust", 1, site});
      reported += b->put_trust_report(p.id, 1, site, 0.75, "{\"by\":\"b\"}", std::nullopt, {"site", 1, site + 1});
    });
    ta.join();
    tb.join();
    EXPECT_EQ(inserted.load(), 1) << "site " << site;
    EXPECT_LE(reported.load(), 1) << "site " << site;
  }
  EXPECT_EQ(a->trials(p.id).size(), 20u);
}

// Two server processes appending one participant's events at once: every event stored, numbered 1..n without
// a gap or a repeat, and the cap holds exactly (the appends run one after another).
TEST_P(PostgresStore, ConcurrentAppendsOfOneParticipantAreNumberedInOrderAndCapped) {
  auto a = open(), b = open();
  a->register_study("s", "d");
  const auto p = a->enroll(person("tok"), 3, least_filled_row).participant;
  EventRecord e;
  e.participant = p.id, e.event = "page", e.client_ms = 1.0;
  const std::vector<EventRecord> three{e, e, e};
  std::atomic<int> stored{0};
  const auto run = [&](TrialStore& store) {
    for (int k = 0; k < 20; ++k) stored += store.append_events(p.id, three, 90);
  };
  std::thread ta([&] { run(*a); }), tb([&] { run(*b); });
  ta.join();
  tb.join();
  EXPECT_EQ(stored.load(), 30) << "30 batches of 3 fill the cap of 90; the other 10 are refused";
  const auto events = a->events(p.id);
  ASSERT_EQ(events.size(), 90u);
  for (std::size_t k = 0; k < events.size(); ++k) EXPECT_EQ(events[k].seq, static_cast<std::int64_t>(k + 1));
}
