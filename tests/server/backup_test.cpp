// `tava backup` while a study runs: a backup taken in the middle of a load holds every answer that was stored
// before it started (and so every answer acknowledged by then: answers are stored before they are
// acknowledged), passes PRAGMA integrity_check, and a server starts from it.
#include "tava/store/backup.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "harness.hpp"
#include "tava/loadtest/loadtest.hpp"

using namespace harness;

TEST(Backup, TakenDuringALoadHoldsEveryAnswerStoredBeforeItStarted) {
  TempDir dir;
  const auto study = short_study(10);
  Server s(dir, study);
  std::atomic<bool> stop{false};
  std::atomic<long> acknowledged{0};
  tava::server::load::Options o;
  o.url = s.url();
  o.participants = 12;
  o.duration_s = 30;
  o.stop = &stop;
  o.acknowledged = &acknowledged;
  tava::server::load::Report report;
  std::thread load([&] { report = tava::server::load::run(study, o); });
  while (acknowledged < 300) std::this_thread::sleep_for(std::chrono::milliseconds(5));

  // Everything stored now (a superset of what was acknowledged now), read through the store.
  std::map<std::tuple<std::string, int, int>, std::pair<int, std::optional<double>>> before;
  const auto participants = s.store->participants(study.name);
  for (const auto& p : participants) {
    for (const auto& t : s.store->trials(p.id)) before[{p.id, t.mission, t.site}] = {t.action, t.trust_report};
  }
  const auto out = dir.path / "backup.db";
  const tava::store::BackupResult r = tava::store::backup(dir.db(), out.string());
  stop = true;
  load.join();

  EXPECT_EQ(r.integrity, "ok");
  EXPECT_EQ(report.errors, 0);
  EXPECT_FALSE(fs::exists(dir.path / "backup.db.partial"));
  EXPECT_FALSE(fs::exists(dir.path / "backup.db-wal")) << "the copy is one self-contained file";
  ASSERT_GT(before.size(), 20u);
  // The copy opens as a store (what tava serve --db does) and holds every stored row with its values.
  auto copy = tava::store::open_store(out.string());
  std::size_t found = 0;
  for (const auto& p : participants) {
    ASSERT_TRUE(copy->participant(p.id).has_value()) << p.id;
    std::map<std::pair<int, int>, tava::store::TrialRecord> rows;
    for (const auto& t : copy->trials(p.id)) rows[{t.mission, t.site}] = t;
    for (const auto& [key, value] : before) {
      if (std::get<0>(key) != p.id) continue;
      const auto it = rows.find({std::get<1>(key), std::get<2>(key)});
      ASSERT_NE(it, rows.end()) << p.id << " mission " << std::get<1>(key) << " site " << std::get<2>(key);
      EXPECT_EQ(it->second.action, value.first);
      if (value.second) {
        EXPECT_EQ(it->second.trust_report, value.second);
      }
      ++found;
    }
  }
  EXPECT_EQ(found, before.size());
  EXPECT_GE(r.trials, static_cast<std::int64_t>(before.size()));
  EXPECT_GE(r.participants, static_cast<std::int64_t>(participants.size()));
  // A second backup to the same file is refused; the first is untouched.
  EXPECT_THROW(tava::store::backup(dir.db(), out.string()), tava::InvalidInput);
}
